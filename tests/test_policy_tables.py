"""Policy tables: policy_kind follows the declarations then the defaults, act is read in every
live state with the obs and info of env.step, the exact values of an action table and of the
random policy match rollouts through env.step (one-hot probabilities give the deterministic
values), and bad policy output is refused."""

from __future__ import annotations

import numpy as np
import pytest

from uavirl_edu import DEFAULT_EXPERT_WEIGHTS, SimConfig, UAVEnv
from uavirl_edu.baselines import ShortestPathPolicy
from uavirl_edu.sim.policies import HumanPolicy, RandomPolicy, ScriptedPolicy
from uavirl_edu.policy_tables import (expected_policy_values, policy_actions, policy_kind,
                                      policy_values, random_policy_values)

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


def start_mid_episode(env: UAVEnv, cell: int, hops: int, power: int):
    """Put ``env`` in state (cell, hops, power) as if reached by earlier steps."""
    env.reset(options={"start_cell": cell})
    env._hops, env._power = hops, power
    return env._observation(), env._info()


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
    """``policy``'s act alone, declared Markov: scored by its action table."""

    markov = True

    def __init__(self, policy) -> None:
        self.policy = policy

    def act(self, obs, info) -> int:
        return self.policy.act(obs, info)


class Undeclared:
    """``policy``'s act alone, with no declaration: scored by flying it."""

    def __init__(self, policy) -> None:
        self.policy = policy

    def act(self, obs, info) -> int:
        return self.policy.act(obs, info)


class Declared:
    """Fixed action probabilities ``table[s]`` over the flat states (stochastic, Markov)."""

    def __init__(self, env: UAVEnv, table: np.ndarray) -> None:
        self.env, self.table = env, table
        self.rng = np.random.default_rng(0)

    def action_probabilities(self, obs, info) -> np.ndarray:
        return self.table[flat_index(self.env, info["cell"], info["hops"], info["power_index"])]

    def act(self, obs, info) -> int:
        return int(self.rng.choice(self.table.shape[1], p=self.action_probabilities(obs, info)))


class EpisodeMixture:
    """Draws one of ``members`` with ``probabilities`` at the start of every episode."""

    def __init__(self, members, probabilities, seed: int = 0) -> None:
        self.members, self.probabilities = list(members), np.asarray(probabilities)
        self.rng, self.member = np.random.default_rng(seed), 0

    def act(self, obs, info) -> int:
        if info["hops"] == 0:
            self.member = int(self.rng.choice(len(self.members), p=self.probabilities))
        return self.members[self.member].act(obs, info)


def two_action_table(env: UAVEnv, p_first: float = 0.3) -> np.ndarray:
    """In cell c: action c % n_actions with probability ``p_first``, action (5c + 7) %
    n_actions with 1 - p_first."""
    n_states = env.config.n_cells * (env.config.hop_limit + 1) * env.config.n_powers
    n_actions = env.action_space.n
    table = np.zeros((n_states, n_actions))
    cells = np.arange(n_states) // ((env.config.hop_limit + 1) * env.config.n_powers)
    table[np.arange(n_states), cells % n_actions] += p_first
    table[np.arange(n_states), (5 * cells + 7) % n_actions] += 1 - p_first
    return table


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


def test_policy_kind_follows_the_declarations_then_the_defaults(env, expert):
    table = np.zeros((1350, 36))
    assert policy_kind(RandomPolicy(env)) == "stochastic"
    assert policy_kind(Declared(env, two_action_table(env))) == "stochastic"
    assert policy_kind(TableQ(env, table)) == "markov"  # q_values: greedy
    assert policy_kind(expert) == "markov"  # a fitted scikit-learn estimator
    assert policy_kind(ActOnly(FixedAction(0))) == "markov"  # markov = True
    assert policy_kind(EpisodeMixture([FixedAction(0)], [1.0])) == "mixture"
    for flown in (ShortestPathPolicy(env), ScriptedPolicy([0] * 8), HumanPolicy(6),
                  FixedAction(0), Undeclared(expert)):
        assert policy_kind(flown) == "flown"
    memory = TableQ(env, table)
    memory.markov = False  # declared memory wins over q_values
    assert policy_kind(memory) == "flown"


def test_one_hot_probabilities_give_the_deterministic_values(tiny):
    rng = np.random.default_rng(4)
    w = rng.uniform(-1, 1, 5)
    n_states = TINY.n_cells * (TINY.hop_limit + 1) * TINY.n_powers
    actions = rng.integers(0, tiny.action_space.n, size=n_states)
    one_hot = np.eye(tiny.action_space.n)[actions]
    np.testing.assert_allclose(expected_policy_values(tiny, w, one_hot, 0.95),
                               policy_values(tiny, w, actions, 0.95), rtol=0, atol=1e-12)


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
