"""Regret: exact V*, V_pi and V_rand agree with brute force over env.step, the expert's own
policy has zero regret, the q_values and act code paths agree, and bad input is refused."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from sklearn.exceptions import NotFittedError

from uavirl_edu import (DEFAULT_EXPERT_WEIGHTS, OptimalExpert, Regret, SimConfig, UAVEnv,
                        rollout)
from uavirl_edu.baselines import ShortestPathPolicy
from uavirl_edu.regret import policy_actions, policy_values, random_policy_values, regret

GAMMA = 0.99
# 3x3 cells, two powers (12 joint actions), hop limit 3: 12**3 = 1728 action sequences per
# start, few enough to enumerate through env.step
TINY = SimConfig(n_rows=3, n_cols=3, destination_cell=8, hop_limit=3, ue_layout="random",
                 n_ues=12, powers_mw=(50.0, 200.0))
RNG_WEIGHTS = [tuple(np.random.default_rng(seed).uniform(-1, 1, 5)) for seed in (0, 1, 2)]


@pytest.fixture(scope="module")
def tiny() -> UAVEnv:
    return UAVEnv(TINY)


def flat_index(env: UAVEnv, cell: int, hops: int, power: int) -> int:
    return (cell * (env.config.hop_limit + 1) + hops) * env.config.n_powers + power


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


class FixedAction:
    """Always the same joint action (a Policy, act only)."""

    def __init__(self, action: int) -> None:
        self.action = action

    def act(self, obs, info) -> int:
        return self.action


class TableQ:
    """A fixed Q table over the flat states, exposing both q_values and act."""

    def __init__(self, env: UAVEnv, table: np.ndarray) -> None:
        self.env, self.table = env, table

    def q_values(self, obs):
        assert obs.shape[1:] == (5,) and obs.dtype == np.float32
        return self.table

    def act(self, obs, info) -> int:
        s = flat_index(self.env, info["cell"], info["hops"], info["power_index"])
        return int(np.argmax(self.table[s]))


class ActOnly:
    def __init__(self, policy) -> None:
        self.policy = policy

    def act(self, obs, info) -> int:
        return self.policy.act(obs, info)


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


def start_mid_episode(env: UAVEnv, cell: int, hops: int, power: int):
    """Put ``env`` in state (cell, hops, power) as if reached by earlier steps."""
    env.reset(options={"start_cell": cell})
    env._hops, env._power = hops, power
    return env._observation(), env._info()


def test_policy_values_in_every_state_match_rollouts(tiny):
    """Not only the start states: V_pi(cell, hops, power) is the return of following the
    action table through env.step from that state."""
    rng = np.random.default_rng(3)
    w = rng.uniform(-1, 1, 5)
    n_states = TINY.n_cells * (TINY.hop_limit + 1) * TINY.n_powers
    actions = rng.integers(0, tiny.action_space.n, size=n_states)
    values = policy_values(tiny, w, actions, gamma=0.9)
    tiny.set_weights(w)
    for cell in range(TINY.n_cells):
        for hops in range(TINY.hop_limit + 1):
            for power in range(TINY.n_powers):
                s = flat_index(tiny, cell, hops, power)
                if cell == TINY.destination_cell or hops == TINY.hop_limit:
                    assert values[s] == 0.0
                    continue
                _, info = start_mid_episode(tiny, cell, hops, power)
                total, discount, done = 0.0, 1.0, False
                while not done:
                    action = actions[flat_index(tiny, info["cell"], info["hops"],
                                                info["power_index"])]
                    _, reward, terminated, truncated, info = tiny.step(int(action))
                    total += discount * reward
                    discount *= 0.9
                    done = terminated or truncated
                assert values[s] == pytest.approx(total, abs=1e-12)


def test_random_values_are_the_exhaustive_mean_over_action_sequences_everywhere(tiny):
    w = np.array(RNG_WEIGHTS[0])
    values = random_policy_values(tiny, w, gamma=0.8)
    n_actions = tiny.action_space.n
    for start in range(TINY.n_cells - 1):
        sequences = np.stack(np.unravel_index(np.arange(n_actions ** 2), (n_actions,) * 2),
                             axis=1)
        # from (start, hops=1): two hops left
        tiny.set_weights(w)
        returns = []
        for seq in sequences:
            start_mid_episode(tiny, start, 1, 0)  # one hop in: two hops left
            total, discount = 0.0, 1.0
            for a in seq:
                _, r, te, tr, _ = tiny.step(int(a))
                total += discount * r
                discount *= 0.8
                if te or tr:
                    break
            returns.append(total)
        for power in range(TINY.n_powers):
            assert values[flat_index(tiny, start, 1, power)] == pytest.approx(
                np.mean(returns), abs=1e-12)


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


def test_act_gets_the_observation_and_info_of_env_step(tiny):
    seen: dict[tuple[int, int, int], tuple[np.ndarray, dict]] = {}

    class Recorder:
        def act(self, obs, info):
            seen[info["cell"], info["hops"], info["power_index"]] = (obs, info)
            return 0

    policy_actions(Recorder(), tiny)
    obs, info = tiny.reset(options={"start_cell": 4})
    for action in (1, 8):
        got_obs, got_info = seen[info["cell"], info["hops"], info["power_index"]]
        assert got_obs.dtype == np.float32
        np.testing.assert_array_equal(got_obs, obs)
        assert got_info == info
        obs, _, _, _, info = tiny.step(action)
    n_live = (TINY.n_cells - 1) * TINY.hop_limit * TINY.n_powers
    assert len(seen) == n_live  # every non-terminal state, once


def test_shortest_path_policy_matches_its_rollouts(env):
    w = np.array(DEFAULT_EXPERT_WEIGHTS)
    result = regret(ShortestPathPolicy(env, power_index=2), env, weights=w)
    for start in (0, 5, 12):
        trajectory = rollout(env, ShortestPathPolicy(env, power_index=2), start_cell=start)
        i = result.start_cells.tolist().index(start)
        assert result.policy[i] == pytest.approx(
            episode_return(env, start, trajectory.acts, w), abs=1e-12)
    assert result.source > 0 and 0 < result.normalised_mean < 1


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


def test_bad_policy_output_raises(env):
    with pytest.raises(ValueError, match="act returned 36"):
        policy_actions(FixedAction(36), env)
    with pytest.raises(ValueError, match=r"policy = .*q_values\(obs\) or act\(obs, info\)"):
        policy_actions(object(), env)
    with pytest.raises(ValueError, match="q_values returned shape"):
        policy_actions(TableQ(env, np.zeros((3, 36))), env)
    with pytest.raises(ValueError, match="NaN"):
        policy_actions(TableQ(env, np.full((1350, 36), np.nan)), env)
    with pytest.raises(ValueError, match="actions"):
        policy_values(env, DEFAULT_EXPERT_WEIGHTS, np.zeros(1350))
