"""Chapter 6, part 5: what the network reads. The five features of eq. (11) are a basis for the
reward (12), not a state: the exercise that finds two cells they cannot tell apart, and the
stored measurement of both learners, reading the features or the Markov observation, on every
reward w_i that Algorithm 1 produces in the experiment of section 4."""

from __future__ import annotations

from typing import Any

import numpy as np

from ..checker import MALFORMED, WRONG, Exercise, register
from ..stored import register_stored

OBSERVATION_EPISODES = 10_000
"""Training episodes per reward: the paper's budget (Table 2's NUM_EPS)."""
REWARD_SEEDS = tuple(range(25))
"""The runs of ``reproduce`` whose Algorithm 1 (with the exact planner) gives the rewards."""
LEARNERS = ("dqn", "qlearning")
"""The learners measured: ``DQN()`` and ``QLearningLFA()`` at their defaults."""


def aliased_pair(table: Any) -> tuple[tuple[int, int, int], tuple[int, int, int]]:
    """Two states ``(cell, hops, power)`` in different cells whose feature vectors in the
    feature table ``table`` (shape (n_cells, hop_limit + 1, n_powers, 5)) are equal."""
    table = np.asarray(table, dtype=np.float32)  # what the network reads
    first_seen: dict[bytes, tuple[int, int, int]] = {}
    for state in np.ndindex(table.shape[:3]):
        key = table[state].tobytes()
        seen = first_seen.setdefault(key, state)
        if seen[0] != state[0]:
            return (tuple(int(v) for v in seen), tuple(int(v) for v in state))
    raise ValueError("table = ... is invalid here: no two cells share a feature vector")


def _tables(seeds: tuple[int, ...]) -> list[tuple[Any]]:
    """Feature tables of the paper's grid with its UEs placed at random (seeds ``seeds``),
    each holding cells that share a feature vector (tested)."""
    from ...sim.config import SimConfig
    from ...sim.env import UAVEnv

    configs = [SimConfig(ue_layout="random", ue_seed=seed) for seed in seeds]
    return [(UAVEnv(config).features.values,) for config in configs]


def _table_of(table: Any, **inputs: Any) -> Any:
    """What an answer is judged against: the table as the network reads it (float32)."""
    return np.asarray(table, dtype=np.float32)


def _judge_pair(answer: Any, table: Any) -> tuple[str, str] | None:
    try:
        first, second = (tuple(int(v) for v in state) for state in answer)
        if len(first) != 3 or len(second) != 3 or min(first + second) < 0:
            raise ValueError
        phi_a, phi_b = table[first], table[second]
    except (TypeError, ValueError, IndexError):
        return MALFORMED, ("expected two states (cell, hops, power) of indices >= 0 inside "
                           f"the table's shape {table.shape[:3]}, e.g. ((1, 0, 2), (7, 0, 2))")
    if first[0] == second[0]:
        return WRONG, f"both states are in cell {first[0]}: look for two different cells"
    if not np.array_equal(phi_a, phi_b):
        return WRONG, (f"phi{first} = {np.round(phi_a, 4)} and phi{second} = "
                       f"{np.round(phi_b, 4)} differ: the network tells these apart")
    return None


register(Exercise(
    key="06-aliased-pair",
    title="two cells the features cannot tell apart",
    reference=_table_of,
    compare=_judge_pair,
    cases=lambda env: [(env.features.values,)],
    inputs=("env",),
    hidden_cases=lambda env: _tables((1, 2, 3)),
    hint="group the states by their feature vector (as float32, what the network reads), "
         "e.g. in a dict keyed by phi.tobytes(), and stop at the first vector seen in two "
         "different cells",
    reveals=("aliased_pair",),
))


def algorithm_1_rewards(seeds: tuple[int, ...] = REWARD_SEEDS) -> list[dict[str, Any]]:
    """Every iteration's w_i of Algorithm 1 with the exact planner in the runs ``seeds`` of
    ``reproduce`` (its demonstrations, its epsilon and iteration budget)."""
    from ...evaluation.training import setup_channel, train_irl
    from ...reproduce import reproduce_config

    config = reproduce_config(False, None)
    setup = setup_channel(config, config.channels[0])
    fitted, _ = train_irl(setup, config, "irl_planner", list(seeds))
    return [{"seed": int(seed), "iteration": int(step.iteration),
             "weights": [float(v) for v in step.weights]}
            for seed, irl in zip(seeds, fitted) for step in irl.history_]


def build_observation() -> dict[str, Any]:
    """Both learners (:data:`LEARNERS`), reading the features or the Markov observation,
    trained for :data:`OBSERVATION_EPISODES` episodes on each reward of
    :func:`algorithm_1_rewards`, all rewards of one setting as one batch (reward k seeded
    k): each run's normalised regret from the source on its own reward, and the seconds."""
    import time

    from ...sim.env import UAVEnv
    from ...learners import DQN, QLearningLFA
    from ...regret import regret

    env = UAVEnv()
    rewards = algorithm_1_rewards()
    weights = np.array([reward["weights"] for reward in rewards])
    out: dict[str, Any] = {"n_episodes": OBSERVATION_EPISODES, "rewards": rewards,
                           "settings": {}}
    builders = {"dqn": DQN, "qlearning": QLearningLFA}
    for learner in LEARNERS:
        for observation in ("features", "markov"):
            model = builders[learner](n_episodes=OBSERVATION_EPISODES, observation=observation)
            start = time.perf_counter()
            fitted = model.fit_runs(env, weights, list(range(len(rewards))))
            seconds = time.perf_counter() - start
            out["settings"][f"{learner}-{observation}"] = {
                "learner": learner, "observation": observation, "seconds": round(seconds, 1),
                "regrets": [float(regret(run, env, w).normalised_source)
                            for run, w in zip(fitted, weights)],
            }
    return out


register_stored("06-observation", build_observation)
