"""Regret: exact V*, V_pi and V_rand agree with brute force over env.step, the expert's own
policy has zero regret, the q_values and act code paths agree, stochastic policies are scored
by their exact expectation and policies with memory by their flight, and bad input is
refused."""

from __future__ import annotations

import copy
import dataclasses
import json
import math

import numpy as np
import pytest
from sklearn.exceptions import NotFittedError

from uavirl_edu import DEFAULT_EXPERT_WEIGHTS, OptimalExpert, Regret, UAVEnv, rollout
from uavirl_edu.baselines import ShortestPathPolicy
from uavirl_edu.sim.policies import HumanPolicy, RandomPolicy, ScriptedPolicy
from uavirl_edu.policy_tables import (expected_policy_values, policy_actions,
                                      policy_probabilities, policy_values, random_policy_values)
from uavirl_edu.regret import flown_returns, regret
from tests.test_policy_tables import (RNG_WEIGHTS, TINY, ActOnly, Declared, EpisodeMixture,
                                     FixedAction, TableQ, Undeclared, flat_index,
                                     start_mid_episode, two_action_table)

GAMMA = 0.99


@pytest.fixture(scope="module")
def tiny() -> UAVEnv:
    return UAVEnv(TINY)


def episode_return(env: UAVEnv, start: int, actions, weights, gamma: float = GAMMA) -> float:
    """sum_t gamma^t r_{t+1} of the open-loop ``actions`` through env.step (extra actions
    after the episode's end are ignored)."""
    env.set_weights(weights)
    env.reset(options={"start_cell": start})
    total, discount = 0.0, 1.0
    for action in actions:
        _, reward, terminated, truncated, _ = env.step(int(action))
        total += discount * reward
        discount *= gamma
        if terminated or truncated:
            break
    return total


def tree_expectation(env: UAVEnv, policy, weights, gamma: float, cell: int, hops: int = 0,
                     power: int = 0) -> float:
    """E[sum_t gamma^t r_{t+1}] from (cell, hops, power) by walking, through env.step, every
    branch of the actions ``policy.action_probabilities`` gives a chance."""
    env.set_weights(weights)
    obs, info = start_mid_episode(env, cell, hops, power)
    probabilities = np.asarray(policy.action_probabilities(obs, info))
    total = 0.0
    for action in np.flatnonzero(probabilities):
        start_mid_episode(env, cell, hops, power)
        _, reward, terminated, truncated, reached = env.step(int(action))
        rest = 0.0 if terminated or truncated else tree_expectation(
            env, policy, weights, gamma, reached["cell"], reached["hops"],
            reached["power_index"])
        total += probabilities[action] * (reward + gamma * rest)
    return total


def flight_return(env: UAVEnv, trajectory, weights, gamma: float = GAMMA) -> float:
    """sum_t gamma^t w . phi(s_{t+1}) of a flown trajectory, phi read from the env's feature
    table at each state the infos name (the float32 obs agree with it)."""
    phi = np.array([env.features.values[i["cell"], i["hops"], i["power_index"]]
                    for i in trajectory.infos[1:]])
    np.testing.assert_allclose(trajectory.obs[1:], phi.astype(np.float32), rtol=0, atol=0)
    discounts = gamma ** np.arange(len(trajectory))
    by_obs = float(discounts @ (trajectory.obs[1:] @ np.asarray(weights)))
    exact = float(discounts @ (phi @ np.asarray(weights)))
    assert by_obs == pytest.approx(exact, abs=1e-6)  # obs are float32
    return exact


# -- brute force ------------------------------------------------------------------------------
def test_tiny_world_matches_enumeration_of_every_action_sequence(tiny):
    """V* = max and V_rand = mean of the return over all 12**3 open-loop action sequences
    (the environment is deterministic, and a uniformly random policy makes every sequence
    equally likely); V_pi of 'always action k' = its rollout through env.step."""
    w = np.array(DEFAULT_EXPERT_WEIGHTS)
    n_actions, steps = tiny.action_space.n, TINY.hop_limit
    sequences = np.stack(np.unravel_index(np.arange(n_actions ** steps),
                                          (n_actions,) * steps), axis=1)
    fixed = FixedAction(7)
    result = regret(fixed, tiny, weights=w)
    assert result.start_cells.tolist() == [0, 1, 2, 3, 4, 5, 6, 7]
    for i, start in enumerate(result.start_cells):
        returns = np.array([episode_return(tiny, int(start), seq, w) for seq in sequences])
        assert result.optimal[i] == pytest.approx(returns.max(), abs=1e-12)
        assert result.random[i] == pytest.approx(returns.mean(), abs=1e-12)
        assert result.policy[i] == pytest.approx(
            episode_return(tiny, int(start), [7] * steps, w), abs=1e-12)
    gap = result.optimal - result.policy
    assert result.source == pytest.approx(gap[0], abs=1e-15)
    assert result.mean == pytest.approx(gap.mean(), abs=1e-15)
    assert result.normalised_source == pytest.approx(
        gap[0] / (result.optimal[0] - result.random[0]))
    assert result.normalised_mean == pytest.approx(
        gap.mean() / (result.optimal - result.random).mean())


@pytest.mark.parametrize("action", [0, 3, 35])
def test_fixed_action_policy_on_default_world_matches_rollouts(env, action):
    w = np.array(DEFAULT_EXPERT_WEIGHTS)
    result = regret(FixedAction(action), env, weights=w)
    for start, value in zip(result.start_cells, result.policy):
        expected = episode_return(env, int(start), [action] * env.config.hop_limit, w)
        assert value == pytest.approx(expected, abs=1e-12)


# -- the expert -------------------------------------------------------------------------------
@pytest.mark.parametrize("weights", [DEFAULT_EXPERT_WEIGHTS, *RNG_WEIGHTS])
@pytest.mark.parametrize("gamma", [0.99, 1.0, 0.5])
def test_expert_has_zero_regret_and_its_value_is_v_star(env, weights, gamma):
    expert = OptimalExpert(gamma=gamma).fit(env, weights)
    result = regret(expert, env, gamma=gamma)  # weights: the expert's own weights_
    assert result.source == 0.0 and result.mean == 0.0
    assert result.normalised_source == 0.0 and result.normalised_mean == 0.0
    values = policy_values(env, weights, policy_actions(expert, env), gamma)
    grid = values.reshape(env.config.n_cells, env.config.hop_limit + 1, env.config.n_powers)
    np.testing.assert_allclose(grid, np.broadcast_to(expert.value_[:, :, None], grid.shape),
                               rtol=0, atol=1e-12)
    np.testing.assert_allclose(result.optimal, expert.value_[result.start_cells, 0], atol=0)


def test_regret_is_nonnegative_and_random_is_between(env):
    rng = np.random.default_rng(7)
    w = np.array(DEFAULT_EXPERT_WEIGHTS)
    n_states = env.config.n_cells * (env.config.hop_limit + 1) * env.config.n_powers
    table = TableQ(env, rng.normal(size=(n_states, env.action_space.n)))
    result = regret(table, env, weights=w)
    assert np.all(result.optimal - result.policy >= -1e-12)
    assert np.all(result.optimal - result.random >= -1e-12)
    assert result.normalised_mean > 0
    worst = OptimalExpert(weights=-w).fit(env)  # minimises w . phi
    low = policy_values(env, w, policy_actions(worst, env))
    starts = [flat_index(env, int(c), 0, 0) for c in result.start_cells]
    assert np.all(low[starts] <= result.random + 1e-12)


def test_zero_weights_are_degenerate_and_normalise_to_zero(env):
    result = regret(FixedAction(0), env, weights=np.zeros(5))
    assert result.source == 0.0 and result.mean == 0.0
    assert result.normalised_source == 0.0 and result.normalised_mean == 0.0
    hand = Regret(optimal=np.array([1.0, 2.0]), policy=np.array([0.5, 2.0]),
                  random=np.array([1.0, 2.0]), start_cells=np.array([0, 1]))
    assert math.isnan(hand.normalised_source) and math.isnan(hand.normalised_mean)


# -- the two code paths -----------------------------------------------------------------------
def test_q_values_and_act_paths_agree(env):
    rng = np.random.default_rng(11)
    n_states = env.config.n_cells * (env.config.hop_limit + 1) * env.config.n_powers
    table = rng.integers(0, 3, size=(n_states, env.action_space.n)).astype(float)  # many ties
    table[0] = 0.0  # an all-tie row: the first action
    both = TableQ(env, table)
    actions = policy_actions(both, env)
    np.testing.assert_array_equal(actions, policy_actions(ActOnly(both), env))
    done = np.zeros(n_states, dtype=bool)
    grid = done.reshape(env.config.n_cells, env.config.hop_limit + 1, env.config.n_powers)
    grid[env.config.destination_cell] = True
    grid[:, env.config.hop_limit] = True
    assert np.all(actions[done] == -1)
    np.testing.assert_array_equal(actions[~done], np.argmax(table[~done], axis=1))
    assert actions[0] == 0
    w = np.array(RNG_WEIGHTS[1])
    assert regret(both, env, w).to_dict() == regret(ActOnly(both), env, w).to_dict()
    flown = regret(Undeclared(both), env, w)  # flown: the same values to rounding
    np.testing.assert_allclose(flown.policy, regret(both, env, w).policy, rtol=0, atol=1e-12)


def test_shortest_path_policy_matches_its_rollouts(env):
    w = np.array(DEFAULT_EXPERT_WEIGHTS)
    result = regret(ShortestPathPolicy(env, power_index=2), env, weights=w)
    for start in (0, 5, 12):
        trajectory = rollout(env, ShortestPathPolicy(env, power_index=2), start_cell=start)
        i = result.start_cells.tolist().index(start)
        assert result.policy[i] == pytest.approx(
            episode_return(env, start, trajectory.acts, w), abs=1e-12)
    assert result.source > 0 and 0 < result.normalised_mean < 1


# -- how each kind of policy is scored --------------------------------------------------------
def test_shortest_path_policy_is_scored_by_its_flight_the_same_on_every_call(env):
    """Random powers and a remembered heading: two calls agree, and equal the return of then
    flying the policy itself from the source (and a copy of it from every other start)."""
    w = np.array(DEFAULT_EXPERT_WEIGHTS)
    policy = ShortestPathPolicy(env, random_state=0)
    pristine = copy.deepcopy(policy)
    first, second = regret(policy, env, weights=w), regret(policy, env, weights=w)
    assert first.to_dict() == second.to_dict()
    assert policy.rng.bit_generator.state == pristine.rng.bit_generator.state
    for i, start in enumerate(first.start_cells):
        trajectory = rollout(env, copy.deepcopy(pristine), start_cell=int(start))
        assert first.policy[i] == pytest.approx(flight_return(env, trajectory, w), abs=1e-12)
    flown = rollout(env, policy)
    assert first.policy[0] == pytest.approx(flight_return(env, flown, w), abs=1e-12)
    assert first.source == pytest.approx(first.optimal[0] - flight_return(env, flown, w),
                                         abs=1e-12)
    assert 0 < first.normalised_source < 1


def test_policies_with_memory_are_flown_exactly(tiny):
    """A script (the action at each hop count) and the human pilot's fixed action: the flown
    value is the return of the open-loop actions through env.step."""
    w = np.array(RNG_WEIGHTS[0])
    script = [3, 7, 1]
    result = regret(ScriptedPolicy(script), tiny, weights=w)
    human = regret(HumanPolicy(TINY.n_powers, move=2, power_index=1), tiny, weights=w)
    for i, start in enumerate(result.start_cells):
        assert result.policy[i] == pytest.approx(episode_return(tiny, int(start), script, w),
                                                 abs=1e-12)
        assert human.policy[i] == pytest.approx(episode_return(tiny, int(start), [8] * 3, w),
                                                abs=1e-12)


def test_a_markov_policy_flown_or_tabled_has_the_same_value(tiny):
    w = np.array(RNG_WEIGHTS[1])
    for action in (0, 5, 11):
        tabled, flown = FixedAction(action), FixedAction(action)
        tabled.markov, flown.markov = True, False
        np.testing.assert_allclose(regret(flown, tiny, w).policy, regret(tabled, tiny, w).policy,
                                   rtol=0, atol=1e-12)


def test_flights_leave_the_env_and_the_policy_as_they_were(tiny):
    policy = ShortestPathPolicy(tiny, random_state=5)
    policy.act(*tiny.reset(options={"start_cell": 2}))
    state, memory = policy.rng.bit_generator.state, policy._last_move
    obs, *_ = tiny.step(1)  # mid-episode
    before = tiny.state, tiny._done, list(tiny.world.uav.path)
    regret(policy, tiny, weights=DEFAULT_EXPERT_WEIGHTS)
    assert (tiny.state, tiny._done, list(tiny.world.uav.path)) == before
    assert policy.rng.bit_generator.state == state and policy._last_move == memory
    np.testing.assert_array_equal(tiny.step(0)[0], tiny.features.values[
        tiny.tables.next_cell[before[0][0], 0], 2, 0].astype(np.float32))


def test_moving_ues_are_held_still_in_flights(tiny):
    """With ue_mobility the regret is that of the current layout: a flown policy agrees with
    its action table, and the env's tables are not touched."""
    moving = UAVEnv(dataclasses.replace(TINY, ue_mobility=True))
    moving.reset(seed=1)
    for action in (4, 9, 2):
        moving.step(action)  # the UEs have moved
    tables = moving.tables
    w = np.array(RNG_WEIGHTS[2])
    tabled, flown = FixedAction(3), FixedAction(3)
    tabled.markov, flown.markov = True, False
    np.testing.assert_allclose(regret(flown, moving, w).policy,
                               regret(tabled, moving, w).policy, rtol=0, atol=1e-12)
    assert moving.tables is tables and moving.config.ue_mobility


def test_a_declared_stochastic_policy_is_scored_by_its_exact_expectation(tiny):
    """30/70 between two actions that depend on the cell: the expectation over the tree of
    every action sequence it may fly, walked through env.step."""
    w = np.array(RNG_WEIGHTS[0])
    policy = Declared(tiny, two_action_table(tiny))
    result = regret(policy, tiny, weights=w, gamma=0.9)
    assert result.to_dict() == regret(policy, tiny, weights=w, gamma=0.9).to_dict()
    for i, start in enumerate(result.start_cells):
        assert result.policy[i] == pytest.approx(
            tree_expectation(tiny, policy, w, 0.9, int(start)), abs=1e-12)
    values = expected_policy_values(tiny, w, policy_probabilities(policy, tiny), 0.9)
    for cell in range(TINY.n_cells):  # mid-episode states too
        for hops in range(TINY.hop_limit):
            s = flat_index(tiny, cell, hops, 1)
            expected = (0.0 if cell == TINY.destination_cell
                        else tree_expectation(tiny, policy, w, 0.9, cell, hops, 1))
            assert values[s] == pytest.approx(expected, abs=1e-12)


def test_uniform_probabilities_have_normalised_regret_one_from_every_start(env):
    n_states = env.config.n_cells * (env.config.hop_limit + 1) * env.config.n_powers
    uniform = Declared(env, np.full((n_states, env.action_space.n), 1 / env.action_space.n))
    result = regret(uniform, env, weights=DEFAULT_EXPERT_WEIGHTS)
    gap = (result.optimal - result.policy) / (result.optimal - result.random)
    assert np.all(np.isclose(gap, 1.0, rtol=0, atol=1e-12))
    assert np.isclose(result.normalised_source, 1.0) and np.isclose(result.normalised_mean, 1.0)
    np.testing.assert_allclose(
        expected_policy_values(env, DEFAULT_EXPERT_WEIGHTS, uniform.table),
        random_policy_values(env, DEFAULT_EXPERT_WEIGHTS), rtol=0, atol=1e-12)


def test_random_policy_is_scored_by_the_exact_expectation_of_its_draws(tiny, env):
    """RandomPolicy draws moves that stay on the grid (uniform over them) and any power: its
    exact value, the same on every call, is the expectation over that tree. It is not the
    uniform random policy V_rand (which also wastes steps on moves off the grid), except
    where every move stays on the grid."""
    w = np.array(DEFAULT_EXPERT_WEIGHTS)
    policy = RandomPolicy(tiny, random_state=0)
    state = policy.rng.bit_generator.state
    result = regret(policy, tiny, weights=w)
    assert result.to_dict() == regret(policy, tiny, weights=w).to_dict()
    assert policy.rng.bit_generator.state == state  # scoring draws nothing
    for i, start in enumerate(result.start_cells):
        assert result.policy[i] == pytest.approx(
            tree_expectation(tiny, policy, w, GAMMA, int(start)), abs=1e-12)
    big = RandomPolicy(env, random_state=0)
    obs, info = env.reset()
    for cell in range(env.config.n_cells):
        info = {**info, "cell": cell}
        p = big.action_probabilities(obs, info)
        on_grid = env.world.grid.neighbour_table[cell] >= 0
        assert p.shape == (env.action_space.n,) and p.sum() == pytest.approx(1.0)
        np.testing.assert_allclose(p.reshape(env.config.n_powers, -1),
                                   np.broadcast_to(on_grid / on_grid.sum()
                                                   / env.config.n_powers, (6, 6)))
    scored = regret(big, env, weights=w)
    assert scored.to_dict() == regret(big, env, weights=w).to_dict()
    assert 0.5 < scored.normalised_mean < 1.5


def test_a_per_episode_mixture_is_the_expectation_over_its_members(tiny, env, expert):
    w = np.array(RNG_WEIGHTS[1])
    members = [FixedAction(2), OptimalExpert().fit(tiny, w), ScriptedPolicy([1, 4, 9])]
    p = np.array([0.2, 0.5, 0.3])
    mixture = EpisodeMixture(members, p)
    result = regret(mixture, tiny, weights=w)
    each = np.array([regret(m, tiny, weights=w).policy for m in members])
    np.testing.assert_allclose(result.policy, p @ each, rtol=0, atol=1e-12)
    assert result.to_dict() == regret(mixture, tiny, weights=w).to_dict()


# -- weights and the result -------------------------------------------------------------------
def test_default_weights_come_from_the_policy_then_the_env(env):
    w = np.array(RNG_WEIGHTS[2])
    blank = UAVEnv(weights=None)
    trained = TableQ(blank, np.zeros((1350, 36)))
    trained.weights_ = w
    assert regret(trained, blank).to_dict() == regret(trained, blank, weights=w).to_dict()
    with pytest.raises(ValueError, match="weights"):
        regret(FixedAction(0), blank)
    weighted = UAVEnv(weights=w)
    assert regret(FixedAction(0), weighted).mean == regret(FixedAction(0), blank, w).mean


def test_to_dict_is_plain_json(env):
    result = regret(FixedAction(4), env, weights=DEFAULT_EXPERT_WEIGHTS)
    data = json.loads(json.dumps(result.to_dict()))
    assert data["source"] == result.source and data["mean"] == result.mean
    assert data["start_cells"][0] == env.config.source_cell
    assert len(data["optimal"]) == env.config.n_cells - 1
    assert env.config.destination_cell not in data["start_cells"]
    with pytest.raises(ValueError, match="policy has shape"):
        Regret(np.zeros(3), np.zeros(2), np.zeros(3), np.arange(3))


# -- bad input --------------------------------------------------------------------------------
@pytest.mark.parametrize("learner", ["DQN", "QLearningLFA", "OptimalExpert"])
def test_unfitted_learner_raises_not_fitted(env, learner):
    if learner == "OptimalExpert":
        model = OptimalExpert()
    else:
        from uavirl_edu import learners
        model = getattr(learners, learner)()
    with pytest.raises(NotFittedError, match=f"{learner} is not fitted.*fit"):
        regret(model, env, weights=DEFAULT_EXPERT_WEIGHTS)
    with pytest.raises(NotFittedError, match=learner):
        policy_actions(model, env)


@pytest.mark.parametrize("gamma", [0, -0.5, 1.5, float("nan"), "0.9", True, None])
def test_bad_gamma_raises(env, gamma):
    with pytest.raises(ValueError, match=r"gamma = .* 0 < gamma <= 1"):
        regret(FixedAction(0), env, weights=DEFAULT_EXPERT_WEIGHTS, gamma=gamma)
    with pytest.raises(ValueError, match="gamma"):
        random_policy_values(env, DEFAULT_EXPERT_WEIGHTS, gamma=gamma)


@pytest.mark.parametrize("weights", [[np.nan, 0, 0, 0, 0], [0, 0, np.inf, 0, 0], [1, 2, 3]])
def test_bad_weights_raise(env, weights):
    with pytest.raises(ValueError):
        regret(FixedAction(0), env, weights=weights)


def test_bad_declarations_and_probabilities_raise(tiny):
    n_states = TINY.n_cells * (TINY.hop_limit + 1) * TINY.n_powers
    n_actions = tiny.action_space.n
    vague = FixedAction(0)
    vague.markov = "yes"
    with pytest.raises(ValueError, match=r"FixedAction.markov = 'yes' is invalid: expected "
                                         "True .* or False"):
        regret(vague, tiny, weights=DEFAULT_EXPERT_WEIGHTS)
    with pytest.raises(ValueError, match=r"policy = .*act\(obs, info\) or "
                                         r"action_probabilities\(obs, info\)"):
        regret(object(), tiny, weights=DEFAULT_EXPERT_WEIGHTS)
    for table, what in ((np.full((n_states, n_actions), 0.5), "sum"),
                        (np.full((n_states, 3), 1 / 3), "shape"),
                        (-np.eye(n_actions)[np.zeros(n_states, int)], "negative")):
        with pytest.raises(ValueError, match=r"Declared.action_probabilities returned .* in "
                                             r"state \(cell=0, hops=0, power_index=0\): "
                                             f"expected {n_actions} finite numbers >= 0 that "
                                             "sum to 1"):
            regret(Declared(tiny, table), tiny, weights=DEFAULT_EXPERT_WEIGHTS)
    with pytest.raises(ValueError, match=r"probabilities has shape \(3, 3\)"):
        expected_policy_values(tiny, DEFAULT_EXPERT_WEIGHTS, np.ones((3, 3)))
    with pytest.raises(ValueError, match=r"probabilities\[0\] = .* sum to 1"):
        expected_policy_values(tiny, DEFAULT_EXPERT_WEIGHTS, np.zeros((n_states, n_actions)))
    with pytest.raises(ValueError, match="action_probabilities"):
        policy_probabilities(FixedAction(0), tiny)
    with pytest.raises(ValueError, match=r"EpisodeMixture.probabilities = \[0.5, 0.6\] is "
                                         "invalid"):
        regret(EpisodeMixture([FixedAction(0), FixedAction(1)], [0.5, 0.6]), tiny,
               weights=DEFAULT_EXPERT_WEIGHTS)


def test_bad_flights_raise(tiny):
    with pytest.raises(ValueError, match=r"FixedAction flown from start cell 0: action = 12 is "
                                         r"invalid: expected an integer in 0..11"):
        regret(FixedAction(12), tiny, weights=DEFAULT_EXPERT_WEIGHTS)

    class Uncopyable(FixedAction):
        def __deepcopy__(self, memo):
            raise TypeError("cannot pickle '_thread.lock' object")

    with pytest.raises(TypeError, match=r"policy = .* cannot be copied .*markov = True"):
        regret(Uncopyable(0), tiny, weights=DEFAULT_EXPERT_WEIGHTS)
    with pytest.raises(ValueError, match="gamma"):
        flown_returns(FixedAction(0), tiny, DEFAULT_EXPERT_WEIGHTS, gamma=0)


@pytest.mark.parametrize("learner", ["qlearning", "dqn"])
def test_the_regret_of_a_learner_that_reads_the_cell_is_that_of_its_actions(learner: str
                                                                             ) -> None:
    """q_values of a Markov learner are read on the Markov observation of every state: the
    regret is that of the same learner asked for one action at a time through act."""
    from uavirl_edu.learners.dqn import DQN
    from uavirl_edu.learners.qlearning_lfa import QLearningLFA

    env, w = UAVEnv(), np.array(DEFAULT_EXPERT_WEIGHTS, dtype=float)
    model = (QLearningLFA(n_episodes=300, observation="markov", random_state=0)
             if learner == "qlearning" else
             DQN(n_episodes=40, observation="markov", random_state=0)).fit(env, w)

    class OneActionAtATime:
        markov = True

        def act(self, obs, info):
            return model.act(obs, info)

    read, asked = regret(model, env, w), regret(OneActionAtATime(), env, w)
    for field in dataclasses.fields(read):
        np.testing.assert_array_equal(getattr(read, field.name), getattr(asked, field.name))
