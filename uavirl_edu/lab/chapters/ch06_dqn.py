"""Chapter 6's exercises and stored results: the deep Q-network of section 3.4 (Algorithm 3).

Exercises: the TD target of eq. (26) with a target network for a minibatch, the minibatch loss
(eq. (29), the MSE loss, and the Huber loss of the defaults) and the Double DQN target (the
online network picks the next action, the target network values it). Their references run
the package's own training step of Algorithm 3,
:meth:`uavirl_edu.learners.dqn.DQN.minibatch_losses`.

Stored results: ``06-comparison`` (Algorithm 3 with Table 2's values against the defaults, on
the expert's reward, several seeds) and ``06-irl`` (the DQN inside apprenticeship learning,
Algorithm 1, whose accumulated reward per episode is Fig. 8). torch is imported only when a
reference or a builder runs, so checking another chapter's answers does not load it.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ..checker import Exercise, close, register
from ..stored import register_stored

__all__ = ["COMPARISON_EPISODES", "COMPARISON_SEEDS", "IRL_EPISODES", "IRL_ITERATIONS",
           "training_step", "build_comparison", "build_irl"]

COMPARISON_EPISODES = 10_000
"""NUM_EPS of the stored comparison (Table 2: 1e4 episodes)."""
COMPARISON_SEEDS = (0, 1, 2, 3)
"""Runs per setting of the stored comparison, trained as one batch."""
IRL_EPISODES = 1_000
"""DQN episodes per IRL iteration in the stored run of Algorithm 1."""
IRL_ITERATIONS = 3
"""IRL iterations of the stored run (Fig. 8 shows iterations 1, 2, 3)."""


def training_step(learner: Any, online: Any, target: Any, batch: tuple[Any, ...],
                  phi: Any) -> tuple[np.ndarray, np.ndarray]:
    """The TD targets of eq. (26) ``(R, B)`` and each run's minibatch loss ``(R,)`` that
    ``learner``'s training step computes for ``batch = (s, a, R, s', done)`` (each ``(R, B)``)
    with the stacked networks ``online`` and ``target``.

    It runs the learner's own :meth:`~uavirl_edu.learners.dqn.DQN.minibatch_losses` (the
    targets of :meth:`~uavirl_edu.learners.dqn.DQN.td_targets`, then the loss), without a
    gradient: neither network is changed.
    """
    import torch

    dtypes = (np.int64, np.int64, np.float32, np.int64, np.float32)  # as the replay memory
    tensors = [torch.from_numpy(np.ascontiguousarray(np.asarray(x), dtype=dtype))
               for x, dtype in zip(batch, dtypes)]
    with torch.no_grad():
        targets, losses = learner.minibatch_losses(online, target, tensors, phi)
    return targets.numpy().astype(float), losses.numpy().astype(float)


def _td_targets(online: Any, target: Any, batch: tuple[Any, ...], phi: Any, gamma: float,
                double_q: bool) -> np.ndarray:
    """The targets the DQN's own training step computes for ``batch`` (Double DQN: ``online``
    picks a', ``target`` values it)."""
    from ...learners.dqn import DQN

    learner = DQN(gamma=gamma, target_update=1, double_q=double_q, loss="mse")
    return training_step(learner, online, target, batch, phi)[0]


def _dqn_target(target: Any, batch: tuple[Any, ...], phi: Any, gamma: float) -> np.ndarray:
    return _td_targets(target, target, batch, phi, gamma, double_q=False)


register(Exercise(
    key="06-dqn-target",
    title="eq. (26), the TD target, with a target network, for a minibatch",
    reference=_dqn_target,
    inputs=("target", "batch", "phi", "gamma"),
    compare=close(rtol=1e-5, atol=1e-6),
    hint="Q+ = R + gamma * max_a' Q_target(s', a') * (1 - done), with the TARGET network's "
         "values of the next states phi[s'], shape (R, B); Q+ = R where done = 1",
))


def _minibatch_loss(q_sa: Any, q_plus: Any, loss: str) -> float:
    """The loss the DQN's training step takes for Q(s_i, a_i) = ``q_sa`` and targets
    ``q_plus``: a network whose output layer is its bias (zero weights) gives action i the
    value q_sa[i]; transition i takes action i and ends the episode, so its target is R_i."""
    import torch

    from ...learners.dqn import DQN, StackedQNetwork

    q_sa, q_plus = np.asarray(q_sa, dtype=np.float32), np.asarray(q_plus, dtype=np.float32)
    size = q_sa.size
    network = StackedQNetwork(5, (30, 30), 36, [torch.Generator().manual_seed(0)])
    with torch.no_grad():
        network.weights[-1].zero_()
        network.biases[-1].zero_()
        network.biases[-1][0, 0, :size] = torch.from_numpy(q_sa)
    phi = torch.zeros((1, 5))
    zeros = np.zeros((1, size), dtype=np.int64)
    batch = (zeros, np.arange(size)[None, :], q_plus[None, :], zeros, np.ones((1, size)))
    learner = DQN(loss=loss, target_update=1, double_q=False)
    return float(training_step(learner, network, network, batch, phi)[1][0])


_LOSS_CASES = [
    (np.array([0.1, -0.2, 0.3]), np.array([0.0, 0.1, 0.2]), "mse"),
    (np.array([0.1, -0.2, 0.3]), np.array([0.0, 0.1, 0.2]), "huber"),
    (np.array([2.0, -1.0, 0.5, 0.0]), np.array([-1.5, 1.5, 0.25, 0.9]), "mse"),
    (np.array([2.0, -1.0, 0.5, 0.0]), np.array([-1.5, 1.5, 0.25, 0.9]), "huber"),
]

register(Exercise(
    key="06-dqn-loss",
    title="eq. (29), the MSE loss, and the Huber loss of the defaults, over a minibatch",
    reference=_minibatch_loss,
    cases=_LOSS_CASES,
    compare=close(rtol=1e-5, atol=1e-7),
    hint="d = Q+ - Q(s, a); 'mse' is mean(d**2) (eq. (29)); 'huber' is the mean of "
         "0.5 * d**2 where |d| < 1 and |d| - 0.5 elsewhere",
))


def _double_dqn_target(online: Any, target: Any, batch: tuple[Any, ...], phi: Any,
                       gamma: float) -> np.ndarray:
    return _td_targets(online, target, batch, phi, gamma, double_q=True)


register(Exercise(
    key="06-double-dqn-target",
    title="the Double DQN target: the online network picks a', the target network values it",
    reference=_double_dqn_target,
    inputs=("online", "target", "batch", "phi", "gamma"),
    compare=close(rtol=1e-5, atol=1e-6),
    hint="a' = argmax over the ONLINE network's values of phi[s'] (dim 2); then "
         "Q+ = R + gamma * Q_target(s', a') * (1 - done), reading a' out of the TARGET "
         "network's values with gather; shape (R, B)",
))


# -- stored results -----------------------------------------------------------------------
def _floats(values: Any) -> list[float | None]:
    """Floats with 7 significant digits for JSON (NaN as None)."""
    return [None if not np.isfinite(v) else float(f"{v:.7g}") for v in np.asarray(values)]


def _block_means(values: Any, block: int) -> list[float | None]:
    """Means over consecutive blocks of ``block`` episodes (NaN entries left out; a block
    with none finite is None)."""
    values = np.asarray(values, dtype=float)
    blocks = values[: values.size // block * block].reshape(-1, block)
    finite = np.isfinite(blocks)
    sums = np.where(finite, blocks, 0.0).sum(axis=1)
    counts = finite.sum(axis=1)
    return _floats(np.where(counts > 0, sums / np.maximum(counts, 1), np.nan))


def _flight(trajectory: Any) -> dict[str, Any]:
    return {"cells": trajectory.cells, "powers": trajectory.power_indices,
            "terminal": bool(trajectory.terminal)}


def build_comparison() -> dict[str, Any]:
    """Algorithm 3 with Table 2's values (``DQN.paper()``) against ``DQN()``, the defaults, on
    the expert's reward, :data:`COMPARISON_SEEDS` runs of :data:`COMPARISON_EPISODES` episodes
    each: every run's regret and greedy flight, every run's accumulated reward and loss per
    episode as means over blocks of 1 % of the episodes, and the first seed's raw curves."""
    import time

    from ...env import UAVEnv
    from ...expert import DEFAULT_EXPERT_WEIGHTS, OptimalExpert
    from ...learners.dqn import DQN
    from ...regret import regret
    from ...trajectories import rollout

    env, w = UAVEnv(), np.array(DEFAULT_EXPERT_WEIGHTS, dtype=float)
    expert = OptimalExpert().fit(env, w)
    out: dict[str, Any] = {
        "n_episodes": COMPARISON_EPISODES, "seeds": list(COMPARISON_SEEDS),
        "weights": [float(v) for v in w],
        "optimal_value": float(expert.value_[env.config.source_cell, 0]),
        "expert": _flight(rollout(env, expert)), "settings": {},
    }
    block = max(1, COMPARISON_EPISODES // 100)
    for name, learner in (("paper", DQN.paper(n_episodes=COMPARISON_EPISODES)),
                          ("defaults", DQN(n_episodes=COMPARISON_EPISODES))):
        start = time.perf_counter()
        models = learner.fit_runs(env, np.tile(w, (len(COMPARISON_SEEDS), 1)),
                                  list(COMPARISON_SEEDS))
        seconds = time.perf_counter() - start
        runs = []
        for seed, model in zip(COMPARISON_SEEDS, models):
            runs.append({"seed": seed, "regret": regret(model, env, w).to_dict(),
                         "flight": _flight(rollout(env, model)),
                         "best_episode": int(model.best_episode_),
                         "n_gradient_steps": int(model.n_gradient_steps_),
                         "last_losses": _floats(model.episode_losses_[
                             -max(1, COMPARISON_EPISODES // 100):])})
        first = models[0]
        out["settings"][name] = {
            "loss": learner.loss, "seconds": round(seconds, 1), "runs": runs,
            "episode_returns": _floats(first.episode_returns_),
            "episode_losses": _floats(first.episode_losses_),
            "block": block,
            "block_returns": [_block_means(m.episode_returns_, block) for m in models],
            "block_losses": [_block_means(m.episode_losses_, block) for m in models],
        }
    return out


def build_irl() -> dict[str, Any]:
    """Apprenticeship learning (Algorithm 1) with ``DQN(n_episodes=IRL_EPISODES)`` for
    :data:`IRL_ITERATIONS` iterations from the default expert's demonstration (seed 0): each
    iteration's w_i, distances, the learner's regret on its own reward and its accumulated
    reward per episode (Fig. 8), and the returned policy's flight."""
    import time

    from ...env import UAVEnv
    from ...expert import OptimalExpert, demonstrate
    from ...irl import ApprenticeshipLearning
    from ...learners.dqn import DQN
    from ...trajectories import rollout

    env = UAVEnv()
    demos = demonstrate(env, OptimalExpert().fit(env), 1, np.random.default_rng(0))
    start = time.perf_counter()
    irl = ApprenticeshipLearning(DQN(n_episodes=IRL_EPISODES), max_iter=IRL_ITERATIONS,
                                 random_state=0, progress=False).fit(demos, env)
    seconds = time.perf_counter() - start
    return {
        "n_episodes": IRL_EPISODES, "max_iter": IRL_ITERATIONS, "seconds": round(seconds, 1),
        "n_iter": int(irl.n_iter_), "returned_iteration": int(irl.returned_iteration_),
        "expert": _flight(demos[0]), "returned": _flight(rollout(env, irl.policy_)),
        "iterations": [{
            "iteration": int(r.iteration), "hyper_distance": float(r.hyper_distance),
            "distance": float(r.distance), "weights": [float(v) for v in r.weights],
            "regret_normalised_source": float(r.regret.normalised_source),
            "episode_returns": _floats(r.episode_returns),
        } for r in irl.history_],
    }


register_stored("06-comparison", build_comparison)
register_stored("06-irl", build_irl)
