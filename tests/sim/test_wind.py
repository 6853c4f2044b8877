"""Wind as wrappers: random gusts for the windy demonstrations, one gust for section 4.6."""

from __future__ import annotations

import numpy as np
import pytest

from uavirl_edu import OptimalExpert, UAVEnv
from uavirl_edu.sim.policies import ScriptedPolicy
from uavirl_edu.sim.trajectories import rollout
from uavirl_edu.sim.wind import Gust, RandomWind
from uavirl_edu.sim.world import MOVES


def test_no_wind_is_the_plain_flight(expert: OptimalExpert) -> None:
    env = UAVEnv()
    calm = rollout(RandomWind(env, 0.0, np.random.default_rng(0)), expert)
    assert calm == rollout(env, expert) and calm.terminal


def test_a_gust_after_every_move_pushes_without_using_a_hop(expert: OptimalExpert) -> None:
    env = UAVEnv()
    windy = rollout(RandomWind(env, 1.0, np.random.default_rng(1)), expert)
    hops = [info["hops"] for info in windy.infos]
    assert hops == list(range(len(windy) + 1))  # one hop per move, none per push
    table = env.world.grid.neighbour_table
    for before, after, action in zip(windy.cells, windy.cells[1:], windy.acts):
        moved = env.world.grid.move(before, int(action) % 6)
        assert after in table[moved] or after == env.config.destination_cell
    same = rollout(RandomWind(env, 1.0, np.random.default_rng(1)), expert)
    assert same == windy  # the seed fixes every gust


def test_random_wind_records_each_gust_of_the_episode(expert: OptimalExpert) -> None:
    env = UAVEnv()
    wind = RandomWind(env, 1.0, np.random.default_rng(1))
    flight = rollout(wind, expert)
    moved = [int(env.world.grid.move(cell, int(action) % 6))
             for cell, action in zip(flight.cells, flight.acts)]
    # a gust after every move but the last (which ends the episode)
    assert [g[0] for g in wind.gusts] == list(range(1, len(flight)))
    assert [(g[1], g[2]) for g in wind.gusts] == list(zip(moved, flight.cells[1:]))[:-1]
    wind.reset()
    assert wind.gusts == []


def test_the_papers_gust_lands_in_cell_5_before_the_first_move(expert: OptimalExpert) -> None:
    env = UAVEnv()
    into_5 = next(name for name, m in MOVES.items() if env.world.grid.move(0, m) == 5)
    gusty = Gust(env, 0, into_5)
    flight = rollout(gusty, expert)
    assert (gusty.hit, gusty.landed) == (0, 5) and flight.cells[0] == 5
    assert flight == rollout(env, expert, start_cell=5)  # as if it started there
    off_map = next(name for name, m in MOVES.items() if env.world.grid.move(0, m) == 0)
    gusty = Gust(env, 0, off_map)
    assert rollout(gusty, expert) == rollout(env, expert) and gusty.hit == gusty.landed == 0


def test_a_late_gust_strikes_where_the_uav_is_and_none_after_the_end(
        expert: OptimalExpert) -> None:
    env = UAVEnv()
    plain = rollout(env, expert)
    gusty = Gust(env, 2, "N")
    flight = rollout(gusty, expert)
    assert gusty.hit == plain.cells[2] and flight.cells[2] == gusty.landed
    late = Gust(env, env.config.hop_limit, "N")
    rollout(late, ScriptedPolicy([0] * env.config.hop_limit))
    assert late.hit is None and late.landed is None


@pytest.mark.parametrize("make, match", [
    (lambda env: RandomWind(env, 1.5, np.random.default_rng()), r"probability = 1.5"),
    (lambda env: RandomWind(env, 0.1, 7), r"rng = 7 is invalid"),
    (lambda env: Gust(env, -1, "N"), r"step = -1.*0\.\.8"),
    (lambda env: Gust(env, True, "N"), r"step = True is invalid"),
    (lambda env: Gust(env, 1, "up"), r"direction = 'up'.*\['N'"),
])
def test_bad_wind_names_the_parameter(make, match: str) -> None:
    with pytest.raises(ValueError, match=match):
        make(UAVEnv())
