"""The policy and learner interfaces, and the simple policies."""

from __future__ import annotations

import numpy as np
import pytest

from uavirl_edu import UAVEnv, decode_action
from uavirl_edu.bc import BehavioralCloning
from uavirl_edu.expert import OptimalExpert
from uavirl_edu.learners import QLearningLFA
from uavirl_edu.sim.policies import (BatchLearner, HumanPolicy, Learner, Policy, RandomPolicy,
                                     ScriptedPolicy)
from uavirl_edu.sim.trajectories import rollout


def test_the_learners_meet_the_learner_protocols() -> None:
    assert isinstance(QLearningLFA(), BatchLearner) and isinstance(QLearningLFA(), Learner)
    assert isinstance(OptimalExpert(), Learner) and not isinstance(OptimalExpert(), BatchLearner)
    assert isinstance(BehavioralCloning(), Policy)
    assert not isinstance(object(), Policy)


def test_the_random_policy_only_picks_moves_that_stay_on_the_grid() -> None:
    env = UAVEnv()
    policy = RandomPolicy(env, random_state=0)
    table = env.world.grid.neighbour_table
    _, info = env.reset(seed=0)
    for _ in range(200):
        move, power = decode_action(policy.act(np.zeros(5, np.float32), info), env.config.n_powers)
        assert table[info["cell"]][move] >= 0 and 0 <= power < env.config.n_powers
    same = [RandomPolicy(env, random_state=3).act(np.zeros(5, np.float32), info) for _ in "ab"]
    assert same[0] == same[1]


def test_a_scripted_policy_replays_its_actions_by_hop() -> None:
    env = UAVEnv()
    script = [0, 1, 0, 1, 0, 1, 0, 1]
    flight = rollout(env, ScriptedPolicy(script))
    assert flight.acts.tolist() == script[:len(flight)]
    with pytest.raises(ValueError, match=r"info\['hops'\] = 3 is invalid: the script has 2"):
        ScriptedPolicy([0, 1]).act(np.zeros(5, np.float32), {"hops": 3})


def test_the_human_policy_flies_the_chosen_move_and_power() -> None:
    human = HumanPolicy(n_powers=6, move=2, power_index=4)
    assert (human.move, human.power_index) == (2, 4)
    human.set(5, 1)
    assert decode_action(human.act(np.zeros(5, np.float32), {}), 6) == (5, 1)
