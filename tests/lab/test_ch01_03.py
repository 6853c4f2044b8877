"""The exercises of chapters 1-3: a right answer is correct, a wrong one gets a hint, a
malformed one says what was expected, and the references are the package's own results."""

from __future__ import annotations

import math

import numpy as np
import pytest

from uavirl_edu import OptimalExpert, UAVEnv, demonstrate, encode_action, lab
from uavirl_edu.lab.checker import CORRECT, MALFORMED, NOT_SOLVED, WRONG
from uavirl_edu.lab.chapters import ch01_simulator, ch02_channel, ch03_features_and_expert

MODULES = (ch01_simulator, ch02_channel, ch03_features_and_expert)


def _neighbour(cell: int, move: int) -> int:
    col, row = divmod(cell, 5)
    odd = col % 2
    d_col, d_row = {0: (0, 1), 1: (1, 0 if odd else 1), 2: (1, -1 if odd else 0),
                    3: (0, -1), 4: (-1, -1 if odd else 0), 5: (-1, 0 if odd else 1)}[move]
    col, row = col + d_col, row + d_row
    return 5 * col + row if 0 <= col < 5 and 0 <= row < 5 else -1


def _path_loss(h: float, d: float, f: float, c1: float, c2: float, e_los: float,
               e_nlos: float) -> float:
    free = 20 * math.log10(math.hypot(h, d)) + 20 * math.log10(f) - 147.55
    p = 1 / (1 + c1 * math.exp(-c2 * (math.degrees(math.atan2(h, d)) - c1)))
    return p * (free + e_los) + (1 - p) * (free + e_nlos)


def _throughput(p: float, g: float, n0: float, k: int, b: float) -> float:
    return k * b * math.log2(1 + (p / k) * g / 10 ** (n0 / 10))


def _phi(env: UAVEnv):
    def phi(cell: int, hops: int, power: int) -> np.ndarray:
        dist = env.world.hop_distance_to_destination
        t, i = env.world.tables.throughput_bps, env.world.tables.interference_mw
        return np.array([dist[cell] / dist.max(), hops / env.config.hop_limit,
                         float(cell == env.config.destination_cell),
                         (t[cell, power] - t.min()) / np.ptp(t),
                         (i[cell, power] - i.min()) / np.ptp(i)])
    return phi


def test_every_chapter_has_two_to_four_exercises() -> None:
    keys = lab.exercises()
    for chapter in ("01", "02", "03"):
        assert 2 <= sum(k.startswith(chapter + "-") for k in keys) <= 4


def test_chapter_1_right_wrong_and_malformed(env: UAVEnv) -> None:
    grid = env.world.grid
    assert lab.check("01-joint-action", lambda m, p: 6 * p + m).status == CORRECT
    assert lab.check("01-joint-action", lambda m, p: 6 * m + p).status == WRONG
    assert lab.check("01-joint-action", lambda m, p: 6.0 * p + m).status == MALFORMED
    assert lab.check("01-hex-neighbour", _neighbour, grid=grid).status == CORRECT
    assert lab.check("01-hex-neighbour", lambda c, m: c + 1, grid=grid).status == WRONG
    assert lab.check("01-always-north", (env.config.hop_limit, 4), env=env).status == CORRECT
    assert lab.check("01-always-north", (4, 4), env=env).status == WRONG
    assert lab.check("01-always-north", 8, env=env).status == MALFORMED
    assert lab.check("01-always-north", None, env=env).status == NOT_SOLVED


def test_always_north_leaves_the_chapters_env_alone(env: UAVEnv) -> None:
    env.reset(options={"start_cell": 12})
    env.step(encode_action(1, 2))
    before = env.state
    lab.check("01-always-north", (8, 4), env=env)
    assert env.state == before


def test_chapter_2_right_wrong_and_malformed(capsys: pytest.CaptureFixture[str]) -> None:
    assert lab.check("02-average-path-loss", _path_loss).status == CORRECT
    no_elevation = lambda h, d, f, c1, c2, a, b: _path_loss(h, 0.0, f, c1, c2, a, b)  # noqa: E731
    assert lab.check("02-average-path-loss", no_elevation).status == WRONG
    assert lab.check("02-average-path-loss", lambda *args: "loss").status == MALFORMED
    assert lab.check("02-throughput", _throughput).status == CORRECT
    unsplit = lambda p, g, n0, k, b: _throughput(p * k, g, n0, k, b)  # noqa: E731
    assert lab.check("02-throughput", unsplit).status == WRONG
    assert lab.check("02-throughput", lambda p, g: 1.0).status == MALFORMED
    printed = capsys.readouterr().out
    assert "Hint:" in printed and "Traceback" not in printed


def test_chapter_3_right_wrong_and_malformed(env: UAVEnv) -> None:
    assert lab.check("03-features", _phi(env), env=env).status == CORRECT
    assert lab.check("03-features", lambda c, h, p: _phi(env)(c, h, p)[:4],
                     env=env).status == MALFORMED
    demos = demonstrate(env, OptimalExpert().fit(env), 3, np.random.default_rng(1), wind=0.3)
    mu = np.mean([0.99 ** np.arange(len(d.obs)) @ d.obs for d in demos], axis=0)
    assert lab.check("03-feature-expectation", mu, trajectories=demos, gamma=0.99).solved
    for wrong in ([0.99 ** np.arange(len(d)) @ d.obs[1:] for d in demos],  # no phi(s_0)
                  [0.99 ** np.arange(len(d)) @ d.obs[:-1] for d in demos]):  # no last state
        assert lab.check("03-feature-expectation", np.mean(wrong, axis=0), trajectories=demos,
                         gamma=0.99).status == WRONG
    free = (-0.1, -0.1, 0.5, 0.2, 0.0)
    cells = [int(c) for c in OptimalExpert(free).fit(env).plan().cells]
    assert lab.check("03-expert-path", cells, env=env, weights=free).solved
    default_cells = [int(c) for c in OptimalExpert().fit(env).plan().cells]
    assert default_cells != cells  # the plausible guess: the default expert's path
    assert lab.check("03-expert-path", default_cells, env=env, weights=free).status == WRONG
    assert lab.check("03-expert-path", cells[1:], env=env, weights=free).status == WRONG
    assert lab.check("03-expert-path", len(cells) - 1, env=env, weights=free
                     ).status == MALFORMED
    assert lab.check("03-expert-path", [float(c) for c in cells], env=env, weights=free
                     ).status == MALFORMED


def test_the_free_expert_dawdles_where_the_default_one_does_not(env: UAVEnv) -> None:
    """The prediction of exercise 03-expert-path is interesting: more than the fewest moves."""
    fewest = int(env.world.hop_distance_to_destination[env.config.source_cell])
    assert len(OptimalExpert((-0.1, -0.1, 0.5, 0.2, 0.0)).fit(env).plan()) > fewest + 1
