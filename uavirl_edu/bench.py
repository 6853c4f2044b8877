"""``python -m uavirl_edu bench``: speed figures of the package (benchmarks, not tests).

Each benchmark is a function returning ``{json_key: value}``; :data:`BENCHMARKS` lists them in
the order they run. ``fast=True`` shrinks every budget (for smoke tests).
"""

from __future__ import annotations

import resource
import time
from collections.abc import Callable

import numpy as np

from .env import UAVEnv

__all__ = ["BENCHMARKS", "bench_env_steps", "bench_irl_qlfa", "bench_irl_dqn",
           "bench_expert", "bench_reproduce_run", "run_benchmarks"]


def bench_env_steps(fast: bool = False) -> dict[str, float]:
    """Environment steps per second: one environment, random actions, 100k steps."""
    n_steps = 5_000 if fast else 100_000
    env = UAVEnv()
    rng = np.random.default_rng(0)
    actions = rng.integers(env.action_space.n, size=n_steps).tolist()
    env.reset(seed=0)
    start = time.perf_counter()
    for action in actions:
        _, _, terminated, truncated, _ = env.step(action)
        if terminated or truncated:
            env.reset()
    elapsed = time.perf_counter() - start
    return {"env_steps_per_s": n_steps / elapsed}


def bench_irl_qlfa(fast: bool = False) -> dict[str, float]:
    """Wall time of apprenticeship learning with QLearningLFA at the paper's budget: 1e4
    episodes per iteration, up to 10 iterations, epsilon_IRL = 0.1, default expert and world."""
    from .expert import OptimalExpert, demonstrate
    from .irl import ApprenticeshipLearning
    from .learners import QLearningLFA

    env = UAVEnv()
    demos = demonstrate(env, OptimalExpert().fit(env), 1, np.random.default_rng(0))
    learner = QLearningLFA(n_episodes=500 if fast else 10_000)
    irl = ApprenticeshipLearning(learner, epsilon=0.1, max_iter=3 if fast else 10,
                                 random_state=0, progress=False)
    start = time.perf_counter()
    irl.fit(demos, env)
    elapsed = time.perf_counter() - start
    return {"irl_qlfa_s": elapsed, "irl_qlfa_iterations": float(irl.n_iter_),
            "irl_qlfa_min_hyper_distance": float(irl.hyper_distances_.min())}


def bench_irl_dqn(fast: bool = False) -> dict[str, float]:
    """Wall time of apprenticeship learning with the DQN at the paper's budget: 1e4 episodes
    per iteration, up to 10 iterations, epsilon_IRL = 0.1, default expert and world; whether
    the returned policy reaches the destination (1.0) or not (0.0)."""
    from .expert import OptimalExpert, demonstrate
    from .irl import ApprenticeshipLearning
    from .learners import DQN
    from .trajectories import rollout

    env = UAVEnv()
    demos = demonstrate(env, OptimalExpert().fit(env), 1, np.random.default_rng(0))
    irl = ApprenticeshipLearning(DQN(n_episodes=300 if fast else 10_000), epsilon=0.1,
                                 max_iter=2 if fast else 10, random_state=0, progress=False)
    start = time.perf_counter()
    irl.fit(demos, env)
    elapsed = time.perf_counter() - start
    return {"irl_dqn_s": elapsed, "irl_dqn_iterations": float(irl.n_iter_),
            "irl_dqn_min_hyper_distance": float(irl.hyper_distances_.min()),
            "irl_dqn_reaches_destination": float(rollout(env, irl.policy_).terminal)}


def bench_expert(fast: bool = False) -> dict[str, float]:
    """The exact expert: milliseconds per fit (reward and problem (13) objectives) and windy
    demonstrations per second (p = 0.3), on the default world."""
    from .expert import OptimalExpert, demonstrate

    env = UAVEnv()
    n_fits, n_demos = (5, 20) if fast else (50, 500)
    timings = {}
    for objective in ("reward", "paper"):
        start = time.perf_counter()
        for _ in range(n_fits):
            expert = OptimalExpert(objective=objective).fit(env)
        timings[f"expert_fit_{objective}_ms"] = 1e3 * (time.perf_counter() - start) / n_fits
    expert = OptimalExpert().fit(env)
    start = time.perf_counter()
    demonstrate(env, expert, n_demos, np.random.default_rng(0), wind=0.3)
    timings["expert_windy_demos_per_s"] = n_demos / (time.perf_counter() - start)
    return timings


def bench_reproduce_run(fast: bool = False) -> dict[str, float]:
    """Seconds of one run of ``python -m uavirl_edu reproduce`` at its budget (both channels,
    every method trained and flown in both scenarios); 25 runs make the full command."""
    from .evaluation import run_experiment
    from .reproduce import reproduce_config

    config = reproduce_config(fast=fast, n_runs=1)
    start = time.perf_counter()
    run_experiment(config, progress=False)
    return {"reproduce_run_s": time.perf_counter() - start}


BENCHMARKS: list[Callable[[bool], dict[str, float]]] = [bench_env_steps, bench_irl_qlfa,
                                                          bench_irl_dqn, bench_expert,
                                                          bench_reproduce_run]


def run_benchmarks(fast: bool = False) -> dict[str, float]:
    """Run every benchmark; add the process's peak resident memory in MiB."""
    results: dict[str, float] = {}
    for benchmark in BENCHMARKS:
        results.update(benchmark(fast))
    results["peak_memory_mib"] = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    return results
