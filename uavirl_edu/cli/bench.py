"""``python -m uavirl_edu bench``: speed and quality figures of the package (benchmarks, not
tests).

Each benchmark is a function ``benchmark(fast) -> {json_key: value}``; :data:`BENCHMARKS` lists
them in the order :func:`run_benchmarks` runs them, all in one process. ``fast=True`` shrinks
every budget to seconds (for smoke tests; its numbers say little).

The keys:

- ``env_steps_per_s``: :class:`~uavirl_edu.sim.env.UAVEnv` steps per second, random actions.
- ``world_build_100x100_s``, ``world_build_100x100_mib``: seconds to build a
  :class:`~uavirl_edu.sim.env.UAVEnv` on a 100x100 grid (source 0, destination 9999, a random
  layout of 3 UEs per cell as in the paper's 75 UEs on 25 cells, other fields at their
  defaults), the fastest of three builds (one with ``fast``), and the peak memory that build
  allocates, traced by :mod:`tracemalloc` in one more build.
- ``qlfa_env_steps_per_s_r1`` / ``_r25``: environment steps per second of Algorithm 2
  (:class:`~uavirl_edu.learners.QLearningLFA`) training 1 and 25 runs as one batch
  (``fit_runs``), counted over all runs; ``qlfa_batch_speedup`` = r25 / r1.
- ``dqn_updates_per_s_r1`` / ``_r25``: run-updates per second of the DQN (Algorithm 3) training
  1 and 25 runs as one batch, a run-update being one gradient step of one run (the fitted
  models' ``n_gradient_steps_`` summed over runs; learning from the first minibatch on);
  ``dqn_batch_speedup`` = r25 / r1; ``dqn_paper_updates_per_s_r25``: the same for
  ``DQN.paper()``, Algorithm 3 with Table 2's values (a gradient step per move).
- The limit, measured in the same run (:mod:`~uavirl_edu.cli.arithmetic_limit`):
  ``dqn_bare_updates_per_s_r25`` and ``dqn_bare_gflops``, the bare PyTorch loop of the default
  update at R = 25 (no environment, memory or bookkeeping) and the FLOP/s it reaches;
  ``float32_peak_gflops``, a 1024 x 1024 float32 matrix product on one thread;
  ``dqn_update_limit_per_s_r25`` = peak / FLOP of one run-update, the rate if the update's
  arithmetic ran at the peak; ``dqn_updates_r25_of_bare`` and ``dqn_updates_r25_of_limit``,
  the engine's r25 over each.
- ``dqn_regret``: the normalised regret from the source (:func:`~uavirl_edu.regret.regret`; 0 =
  optimal, 1 = no better than random) of ``DQN()`` trained alone on the expert's own weights
  :data:`~uavirl_edu.expert.DEFAULT_EXPERT_WEIGHTS` for 1e4 episodes, the median over seeds
  0-4 trained as one batch: how well the inner RL step solves a reward it is given;
  ``dqn_regret_markov``: the same for ``DQN(observation="markov")``, which reads the cell.
- ``irl_qlfa_s``, ``irl_dqn_s``: wall time of one apprenticeship-learning run (Algorithm 1) at
  the paper's budget (1e4 episodes per iteration, up to 10 iterations, epsilon_IRL = 0.1,
  default expert and world), with ``irl_*_iterations``, ``irl_*_min_hyper_distance`` and
  ``irl_*_regret``, the normalised regret from the source of the returned policy on its own
  reward (``irl.history_[irl.returned_iteration_].regret.normalised_source``);
  ``irl_dqn_markov_*``: the same keys for ``DQN(observation="markov")``.
- ``expert_fit_reward_ms``, ``expert_fit_paper_ms``, ``expert_windy_demos_per_s``: the exact
  expert.
- ``reproduce_5_runs_s``: wall time of ``run_experiment(reproduce_config(n_runs=5))``, the
  ``reproduce`` experiment (training and flying, no file writing) with 5 of its 25 runs;
  ``reproduce_paper_s_extrapolated`` = 25 / 5 times that, an upper bound for the 25-run
  command: the extrapolation takes the cost as linear in the runs, while the learners train
  all runs as one batch, whose cost grows more slowly than the number of runs (see the
  ``*_batch_speedup`` keys), and the per-channel set-up is paid once.
- ``transfer_worlds_per_min_w1`` / ``_w2``: unseen worlds flown per minute by the
  ``transfer`` experiment (:func:`~uavirl_edu.evaluation.transfer.run_transfer` at its default
  budget: 4 worlds of each family, the first with the learners, 5 seeds; the paper world's
  rewards trained once beforehand, untimed) on 1 and 2 worker processes of this machine;
  ``transfer_worlds_per_min_dask_w2``: the same on a local Dask cluster of 2 worker processes
  (when ``distributed`` is installed: the cluster extra).
- ``peak_memory_mib``: the peak resident memory of this process or of its largest child
  process (the learners may train in joblib workers), whichever is larger.
"""

from __future__ import annotations

import resource
import sys
import time
import tracemalloc
from collections.abc import Callable

import numpy as np

from ..sim.config import SimConfig
from ..sim.env import UAVEnv

__all__ = ["BENCHMARKS", "BATCH_RUNS", "bench_env_steps", "bench_world_build",
           "bench_qlfa_batch", "bench_dqn_batch", "bench_dqn_regret", "bench_irl_qlfa",
           "bench_irl_dqn", "bench_expert", "bench_reproduce", "bench_transfer",
           "run_benchmarks"]

BATCH_RUNS = (1, 25)
"""The batch sizes (runs trained together) of the throughput benchmarks."""

_REPRODUCE_RUNS = 5
_PAPER_RUNS = 25
_BUILD_GRID = 100  # rows and columns of the world-build benchmark
_UES_PER_CELL = 3  # the paper's 75 UEs on 25 cells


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


def bench_world_build(fast: bool = False) -> dict[str, float]:
    """Seconds and peak traced MiB of building ``UAVEnv`` on a 100x100 grid: the fastest of
    three untraced builds (one with ``fast``), then one build under :mod:`tracemalloc`."""
    n = _BUILD_GRID
    config = SimConfig(n_rows=n, n_cols=n, destination_cell=n * n - 1, ue_layout="random",
                       n_ues=_UES_PER_CELL * n * n)
    seconds = []
    for _ in range(1 if fast else 3):
        start = time.perf_counter()
        UAVEnv(config)
        seconds.append(time.perf_counter() - start)
    tracing_before = tracemalloc.is_tracing()
    if not tracing_before:
        tracemalloc.start()
    tracemalloc.reset_peak()
    base = tracemalloc.get_traced_memory()[0]
    UAVEnv(config)
    peak = tracemalloc.get_traced_memory()[1] - base
    if not tracing_before:
        tracemalloc.stop()
    return {f"world_build_{n}x{n}_s": min(seconds),
            f"world_build_{n}x{n}_mib": peak / 2 ** 20}


def _expert_weights(n_runs: int) -> np.ndarray:
    from ..sim.models.paper import DEFAULT_EXPERT_WEIGHTS

    return np.tile(np.asarray(DEFAULT_EXPERT_WEIGHTS, dtype=float), (n_runs, 1))


def bench_qlfa_batch(fast: bool = False) -> dict[str, float]:
    """Environment steps per second of Algorithm 2 training R = 1 and R = 25 runs as one batch
    on the expert's weights (steps of every run counted: the visited cells of each episode
    minus its start)."""
    from ..learners import QLearningLFA

    env = UAVEnv()
    n_episodes = 50 if fast else 2_000
    QLearningLFA(n_episodes=2).fit_runs(env, _expert_weights(1), [0])  # warm-up, untimed
    rates = {}
    for n_runs in BATCH_RUNS:
        start = time.perf_counter()
        models = QLearningLFA(n_episodes=n_episodes).fit_runs(env, _expert_weights(n_runs),
                                                              list(range(n_runs)))
        elapsed = time.perf_counter() - start
        steps = sum(int((np.asarray(m.episode_cells_) >= 0).sum()) - m.episode_cells_.shape[0]
                    for m in models)
        rates[n_runs] = steps / elapsed
    return {**{f"qlfa_env_steps_per_s_r{r}": v for r, v in rates.items()},
            "qlfa_batch_speedup": rates[BATCH_RUNS[-1]] / rates[BATCH_RUNS[0]]}


def bench_dqn_batch(fast: bool = False) -> dict[str, float]:
    """Run-updates per second of the DQN training R = 1 and R = 25 runs as one batch on the
    expert's weights (gradient steps of every run counted, ``n_gradient_steps_``), with its
    defaults and as Algorithm 3 with Table 2's values (``DQN.paper()``), both with
    ``learning_starts`` = one minibatch (24 steps), so that gradient steps fill the measured
    time from the start; beside them the bare update loop and the core's float32 peak
    (:mod:`~uavirl_edu.cli.arithmetic_limit`), measured in the same run."""
    from ..learners import DQN
    from .arithmetic_limit import bare_update_rate, peak_flops, update_flops

    env = UAVEnv()
    n_episodes = 40 if fast else 1_000
    DQN(n_episodes=4, learning_starts=1).fit_runs(env, _expert_weights(1), [0])  # warm-up

    def rate(learner: DQN, n_runs: int) -> float:
        start = time.perf_counter()
        models = learner.fit_runs(env, _expert_weights(n_runs), list(range(n_runs)))
        return sum(m.n_gradient_steps_ for m in models) / (time.perf_counter() - start)

    rates = {n_runs: rate(DQN(n_episodes=n_episodes, learning_starts=24), n_runs)
             for n_runs in BATCH_RUNS}
    paper = rate(DQN.paper(n_episodes=n_episodes, learning_starts=24), BATCH_RUNS[-1])
    bare, bare_flops = bare_update_rate(n_runs=BATCH_RUNS[-1], seconds=0.3 if fast else 3.0)
    peak = peak_flops(size=256 if fast else 1024)
    limit = peak / update_flops((5, 30, 30, 36), 24)
    r25 = rates[BATCH_RUNS[-1]]
    return {**{f"dqn_updates_per_s_r{r}": v for r, v in rates.items()},
            "dqn_batch_speedup": r25 / rates[BATCH_RUNS[0]],
            "dqn_paper_updates_per_s_r25": paper,
            "dqn_bare_updates_per_s_r25": bare, "dqn_bare_gflops": bare_flops / 1e9,
            "float32_peak_gflops": peak / 1e9, "dqn_update_limit_per_s_r25": limit,
            "dqn_updates_r25_of_bare": r25 / bare, "dqn_updates_r25_of_limit": r25 / limit}


def bench_dqn_regret(fast: bool = False) -> dict[str, float]:
    """The normalised regret from the source of ``DQN()`` alone on the expert's own weights,
    1e4 episodes, the median over seeds 0-4 trained as one batch: reading the features
    (``dqn_regret``) and the Markov observation (``dqn_regret_markov``)."""
    from ..sim.models.paper import DEFAULT_EXPERT_WEIGHTS
    from ..learners import DQN
    from ..regret import regret

    env = UAVEnv()
    seeds = [0, 1] if fast else [0, 1, 2, 3, 4]
    results = {}
    for observation, key in (("features", "dqn_regret"), ("markov", "dqn_regret_markov")):
        models = DQN(n_episodes=100 if fast else 10_000, observation=observation).fit_runs(
            env, _expert_weights(len(seeds)), seeds)
        values = [regret(m, env, DEFAULT_EXPERT_WEIGHTS).normalised_source for m in models]
        results[key] = float(np.median(values))
    return results


def _irl_run(learner, max_iter: int) -> tuple[object, float]:
    from ..expert import OptimalExpert, demonstrate
    from ..irl.apprenticeship import ApprenticeshipLearning

    env = UAVEnv()
    demos = demonstrate(env, OptimalExpert().fit(env), 1, np.random.default_rng(0))
    irl = ApprenticeshipLearning(learner, epsilon=0.1, max_iter=max_iter, random_state=0,
                                 progress=False)
    start = time.perf_counter()
    irl.fit(demos, env)
    return irl, time.perf_counter() - start


def _irl_keys(prefix: str, irl, elapsed: float) -> dict[str, float]:
    return {f"{prefix}_s": elapsed, f"{prefix}_iterations": float(irl.n_iter_),
            f"{prefix}_min_hyper_distance": float(irl.hyper_distances_.min()),
            f"{prefix}_regret": float(irl.history_[irl.returned_iteration_].regret
                                      .normalised_source)}


def bench_irl_qlfa(fast: bool = False) -> dict[str, float]:
    """One apprenticeship-learning run with QLearningLFA at the paper's budget: 1e4 episodes
    per iteration, up to 10 iterations, epsilon_IRL = 0.1, default expert and world; its wall
    time and the normalised regret of the returned policy."""
    from ..learners import QLearningLFA

    irl, elapsed = _irl_run(QLearningLFA(n_episodes=200 if fast else 10_000),
                            2 if fast else 10)
    return _irl_keys("irl_qlfa", irl, elapsed)


def bench_irl_dqn(fast: bool = False) -> dict[str, float]:
    """One apprenticeship-learning run with the DQN at the paper's budget: 1e4 episodes per
    iteration, up to 10 iterations, epsilon_IRL = 0.1, default expert and world; its wall
    time, the normalised regret of the returned policy (the paper's rule: the stopping
    iteration, or the last), and whether that policy reaches the destination from the source
    (1.0) or not (0.0). Keys ``irl_dqn_*``: the DQN reading the features; ``irl_dqn_markov_*``:
    reading the Markov observation."""
    from ..learners import DQN
    from ..sim.trajectories import rollout

    results = {}
    for observation, prefix in (("features", "irl_dqn"), ("markov", "irl_dqn_markov")):
        irl, elapsed = _irl_run(DQN(n_episodes=50 if fast else 10_000, observation=observation),
                                2 if fast else 10)
        results.update(_irl_keys(prefix, irl, elapsed))
        results[f"{prefix}_reaches_destination"] = float(rollout(UAVEnv(), irl.policy_).terminal)
    return results


def bench_expert(fast: bool = False) -> dict[str, float]:
    """The exact expert: milliseconds per fit (reward and problem (10) objectives) and windy
    demonstrations per second (p = 0.3), on the default world."""
    from ..expert import OptimalExpert, demonstrate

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


def bench_reproduce(fast: bool = False) -> dict[str, float]:
    """Seconds of the ``reproduce`` experiment with 5 runs (both channels, every method of its
    default trained and flown in both scenarios; ``fast``: far below its fast budget), and the
    25-run extrapolation, linear in the runs (an upper bound: the learners' batches grow
    sublinearly with the runs)."""
    from ..evaluation import run_experiment
    from ..reproduce import reproduce_config

    config = reproduce_config(fast=fast, n_runs=_REPRODUCE_RUNS)
    if fast:  # seconds: one IRL iteration of a few episodes, learners in this process
        config = config.replace(qlearning_episodes=30, dqn_episodes=20, irl_max_iter=1,
                                bc_demonstrations=10, n_jobs=1)
    start = time.perf_counter()
    run_experiment(config, progress=False)
    elapsed = time.perf_counter() - start
    return {"reproduce_5_runs_s": elapsed,
            "reproduce_paper_s_extrapolated": elapsed * _PAPER_RUNS / _REPRODUCE_RUNS}


def bench_transfer(fast: bool = False) -> dict[str, float]:
    """Unseen worlds per minute of the transfer experiment on 1 and 2 worker processes, and
    on a local Dask cluster of 2 workers when ``distributed`` is installed."""
    import importlib.util

    from ..evaluation.transfer import TransferConfig, run_transfer, train_in_paper_world

    config = (TransferConfig.fast(n_worlds=1, n_learner_worlds=1) if fast
              else TransferConfig(n_worlds=4, n_learner_worlds=1))
    rewards = train_in_paper_world(config)
    n_worlds = config.n_worlds * len(config.families)

    def per_minute(run_config: TransferConfig) -> float:
        start = time.perf_counter()
        run_transfer(run_config, rewards=rewards)
        return 60.0 * n_worlds / (time.perf_counter() - start)

    rates = {f"transfer_worlds_per_min_w{n}": per_minute(config.replace(n_jobs=n))
             for n in (1, 2)}
    if importlib.util.find_spec("distributed") is not None:
        from distributed import LocalCluster

        with LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                          dashboard_address=None, silence_logs=40) as cluster:
            rates["transfer_worlds_per_min_dask_w2"] = per_minute(
                config.replace(scheduler=cluster.scheduler_address))
    return rates


BENCHMARKS: list[Callable[[bool], dict[str, float]]] = [
    bench_env_steps, bench_world_build, bench_qlfa_batch, bench_dqn_batch, bench_dqn_regret,
    bench_irl_qlfa, bench_irl_dqn, bench_expert, bench_reproduce, bench_transfer]


def _peak_memory_mib() -> float:
    """The larger peak resident memory of this process and of its largest finished child."""
    scale = 1024 * 1024 if sys.platform == "darwin" else 1024  # ru_maxrss: bytes on macOS
    peak = max(resource.getrusage(who).ru_maxrss
               for who in (resource.RUSAGE_SELF, resource.RUSAGE_CHILDREN))
    return peak / scale


def run_benchmarks(fast: bool = False) -> dict[str, float]:
    """Run every benchmark of :data:`BENCHMARKS` in this process; add ``peak_memory_mib``."""
    results: dict[str, float] = {}
    for benchmark in BENCHMARKS:
        results.update(benchmark(fast))
    results["peak_memory_mib"] = _peak_memory_mib()
    return results
