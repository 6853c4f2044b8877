"""Chapter 8's exercises: the Wilson interval, the fewest unanimous runs, a flight's return."""

from __future__ import annotations

import math

import pytest

from uavirl_edu import lab
from uavirl_edu.evaluation import ExperimentConfig, discounted_return, setup_channel
from uavirl_edu.lab.experiment_file import replay_path


def _wilson(k: int, n: int) -> tuple[float, float]:
    z, p = 1.96, k / n
    centre = (p + z * z / (2 * n)) / (1 + z * z / n)
    half = z / (1 + z * z / n) * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n))
    return max(0.0, centre - half), min(1.0, centre + half)


def test_the_wilson_interval(capsys: pytest.CaptureFixture[str]) -> None:
    assert lab.check("08-wilson-interval", _wilson).solved
    assert lab.check("08-wilson-interval", lambda k, n: (k / n, k / n)).status == "not yet right"
    assert lab.check("08-wilson-interval", lambda k, n: k / n).status == "malformed"
    assert lab.check("08-wilson-interval", lambda k: k).status == "malformed"
    assert lab.check("08-wilson-interval", None).status == "not solved yet"
    assert "Traceback" not in capsys.readouterr().out


def _fewest_unanimous(level: float) -> int:
    return next(n for n in range(1, 10_000) if n / (n + 1.96 ** 2) > level)


def test_the_fewest_unanimous_runs() -> None:
    assert lab.check("08-unanimous-runs", _fewest_unanimous).solved
    # plausible wrong answers: >= for >, and the bare proportion n/n (always 1)
    assert lab.check("08-unanimous-runs", lambda level: _fewest_unanimous(level) + 1
                     ).status == "not yet right"
    assert lab.check("08-unanimous-runs", lambda level: 1).status == "not yet right"
    assert lab.check("08-unanimous-runs", 4).status == "malformed"
    assert lab.check("08-unanimous-runs", lambda level: float(_fewest_unanimous(level))
                     ).status == "malformed"
    assert lab.check("08-unanimous-runs", None).status == "not solved yet"


def test_the_unanimous_reference_refuses_a_level_it_cannot_reach() -> None:
    from uavirl_edu.lab.chapters.ch08_evaluation import _unanimous_runs
    assert _unanimous_runs(0.5) == 4
    with pytest.raises(ValueError, match="threshold"):
        _unanimous_runs(1.0)


def test_the_discounted_return_of_a_flown_path() -> None:
    setup = setup_channel(ExperimentConfig(n_runs=1), "probabilistic")

    def by_hand(cells, powers):
        values, w, gamma = setup.env.features.values, setup.scoring.weights, setup.scoring.gamma
        return sum(gamma ** (t - 1) * float(values[cells[t], t, powers[t]] @ w)
                   for t in range(1, len(cells)))

    assert lab.check("08-discounted-return", by_hand, setup=setup).solved
    flown = replay_path(setup.env, [0, 1, 2, 3, 9, 14, 19, 24], [0, 4, 3, 3, 2, 5, 3, 5])
    assert by_hand([0, 1, 2, 3, 9, 14, 19, 24], [0, 4, 3, 3, 2, 5, 3, 5]) == pytest.approx(
        discounted_return(setup.env, flown, setup.scoring.weights, setup.scoring.gamma))
    undiscounted = lab.check("08-discounted-return", lambda cells, powers: sum(
        float(setup.env.features.values[cells[t], t, powers[t]] @ setup.scoring.weights)
        for t in range(1, len(cells))), setup=setup)
    assert undiscounted.status == "not yet right"
    with pytest.raises(ValueError, match="missing setup"):
        lab.check("08-discounted-return", by_hand)
