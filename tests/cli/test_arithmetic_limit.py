"""arithmetic_limit: the FLOP count of one run's DQN update, and the rates the bench reports
(smoke tests of the measurements, not timing assertions)."""

import pytest

from uavirl_edu.cli.arithmetic_limit import bare_update_rate, peak_flops, update_flops


def test_update_flops_counts_each_multiply_add_twice():
    """Three forward passes of 5-30-30-36 (2,130 multiply-adds a row), the weights' gradients
    (2,130) and the inputs' but the first layer's (1,980), over 24 rows."""
    assert update_flops((5, 30, 30, 36), 24) == 2 * 24 * (3 * 2130 + 2130 + 1980)
    assert update_flops((2, 3), 1, n_forward=1) == 2 * (6 + 6)


def test_the_bare_rate_and_its_flops_follow_from_one_count():
    rate, flops = bare_update_rate(n_runs=3, batch_size=4, sizes=(5, 6, 7), seconds=0.06)
    assert rate > 0
    assert flops == pytest.approx(rate * update_flops((5, 6, 7), 4))
    assert peak_flops(size=64, repeats=2) > 0
