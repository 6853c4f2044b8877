"""widgets/irl_families.py: the rewards of each IRL family and who flies them."""

import numpy as np
import pytest

from uavirl_edu import UAVEnv, rollout
from uavirl_edu.expert import OptimalExpert
from uavirl_edu.widgets.irl_families import (EXECUTORS, REWARD_FAMILIES, RewardFamilies,
                                             RewardFamiliesView)


@pytest.fixture(scope="module")
def families() -> RewardFamilies:
    return RewardFamilies(dqn_episodes=40, dqn_seeds=2, maxent_iterations=400)


def test_each_family_recovers_a_unit_reward_that_the_planner_flies_home(families):
    for family in REWARD_FAMILIES:
        w = families.weights(family)
        assert w.shape == (5,) and np.linalg.norm(w) == pytest.approx(1.0)
        assert families.arrivals(family, "exact planner") == (1, 1)
        # the planner on this reward is the exact optimum of it
        plan = OptimalExpert().fit(families.env, w)
        assert families.flights(family, "exact planner")[0] == rollout(families.env, plan)
    assert families.cosine("max-margin", "max-margin") == pytest.approx(1.0)


def test_maximum_entropy_recovers_the_expert_s_behaviour(families):
    # the expert's own flight is the only demonstration: its reward, planned, flies it
    expert_flight = rollout(families.env, families.expert)
    assert families.flights("maximum entropy", "exact planner")[0].cells == expert_flight.cells
    assert families.expert_regret("maximum entropy", "exact planner") == pytest.approx(0.0,
                                                                                       abs=1e-9)


def test_the_dqn_and_bc_give_one_flight_per_seed_and_are_cached(families):
    dqns = families.policies("projection", "DQN")
    assert len(dqns) == 2 and dqns is families.policies("projection", "DQN")
    np.testing.assert_array_equal(dqns[0].weights_, families.weights("projection"))
    bc = families.policies("max-margin", "behavioural cloning")
    assert bc is families.policies("maximum entropy", "behavioural cloning")  # no reward
    assert len(families.flights("max-margin", "behavioural cloning", start_cell=5)) == 2


def test_new_demonstrations_recover_the_rewards_again():
    env = UAVEnv()
    f = RewardFamilies(env, dqn_episodes=5, dqn_seeds=1, maxent_iterations=50)
    before = f.weights("maximum entropy").copy()
    detour = rollout(env, OptimalExpert(weights=(-0.1, -0.1, 0.5, 0.9, -0.1)).fit(env))
    f.set_demonstrations([detour])
    assert not np.allclose(f.weights("maximum entropy"), before)


@pytest.mark.parametrize("call, match", [
    (lambda f: f.weights("bayesian"), r"family = 'bayesian'.*\['max-margin', 'projection', "
                                       r"'maximum entropy'\]"),
    (lambda f: f.policies("max-margin", "human"), "executor = 'human' is invalid"),
    (lambda f: f.flights("max-margin", "exact planner", start_cell=25),
     r"start_cell = 25.*0\.\.24"),
    (lambda f: f.flights("max-margin", "exact planner", start_cell=True), "start_cell = True"),
    (lambda f: f.set_demonstrations([]), "demonstrations = \\[\\] is invalid"),
])
def test_bad_calls_name_the_parameter(families, call, match):
    with pytest.raises(ValueError, match=match):
        call(families)


@pytest.mark.parametrize("kwargs, match", [
    ({"dqn_episodes": 0}, "dqn_episodes = 0 is invalid"),
    ({"dqn_seeds": True}, "dqn_seeds = True is invalid"),
    ({"random_state": -1}, "random_state = -1 is invalid"),
])
def test_bad_parameters_name_themselves(kwargs, match):
    with pytest.raises(ValueError, match=match):
        RewardFamilies(**kwargs)


def test_the_view_redraws_when_a_menu_changes(families):
    view = RewardFamiliesView(families, start_cells=[0, 5])
    first = view.image.value
    assert view.text.value.startswith("<code>max-margin, exact planner, from cell 0")
    view.start.value = 5
    assert "from cell 5" in view.text.value and view.image.value != first
    view.executor.value = "behavioural cloning"
    assert "no reward" in view.text.value
    view.family.value = "maximum entropy"
    view.executor.value = "exact planner"
    assert "maximum entropy, exact planner, from cell 5" in view.text.value
    assert set(view.executor.options) == set(EXECUTORS)
