"""Chapter 6's exercises and stored results: the deep Q-network of section 3.4 (Algorithm 3).

Exercises: the training step of Algorithm 3 (lines 7-15), written by the student into the
textbook loop of :mod:`uavirl_edu.textbook.algorithm_3` and checked by behaviour; the
minibatch loss (eq. (29), and Huber's) and the Double DQN target for R runs, whose references
run the engine's step, :meth:`uavirl_edu.learners.dqn.DQN.minibatch_losses`.

Stored results: ``06-comparison`` (Algorithm 3 with Table 2's values against the defaults, on
the expert's reward, several seeds) and ``06-irl`` (the DQN inside apprenticeship learning,
Algorithm 1, whose accumulated reward per episode is Fig. 8). torch is imported only when a
reference or a builder runs, so checking another chapter's answers does not load it.
"""

from __future__ import annotations

import copy
from dataclasses import dataclass
from typing import Any

import numpy as np

from ..checker import BUILDING_MINUTES, MALFORMED, NOT_SOLVED, WRONG, Exercise, close, register
from ..stored import register_stored

__all__ = ["COMPARISON_EPISODES", "COMPARISON_SEEDS", "IRL_EPISODES", "IRL_ITERATIONS",
           "STEP_WORLD", "STEP_WEIGHTS", "STEP_EPISODES", "STEP_TARGET_UPDATE", "STEP_SECONDS",
           "PUBLIC_STEPS", "HIDDEN_STEPS", "StepOutcome", "small_world", "step_arguments",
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


# -- exercise: lines 7-15 of Algorithm 3, the training step inside the textbook loop ------------
STEP_WORLD: dict[str, Any] = {"n_rows": 2, "n_cols": 3, "hop_limit": 3, "ue_layout": "random",
                              "n_ues": 12, "ue_seed": 9, "source_cell": 0, "destination_cell": 5}
"""The small world the training step is checked on: 2x3 cells, a hop limit of 3."""
STEP_WEIGHTS = (-0.5, -0.5, 1.0, 0.0, -1.0)
"""Its reward weights: success pays, interference costs."""
STEP_EPISODES, STEP_TARGET_UPDATE, STEP_SECONDS = 200, 50, 60.0
"""The check's training of the textbook loop with the student's step: its episodes, the
gradient steps between the target network's copies, and the seconds it may take."""
PUBLIC_STEPS, HIDDEN_STEPS = ((0, False), (0, True)), ((7, False), (9, True))
"""The (seed, same_network) of the public and the hidden one-step checks
(:func:`step_arguments`); each seed's minibatch holds a transition that ends at the
destination."""
_BATCH, _GAMMA = 24, 0.99


def small_world() -> Any:
    """The environment of :data:`STEP_WORLD` with the reward :data:`STEP_WEIGHTS`."""
    from ... import SimConfig, UAVEnv

    return UAVEnv(SimConfig(**STEP_WORLD), weights=np.array(STEP_WEIGHTS))


def step_arguments(seed: int, same_network: bool = False) -> tuple[Any, ...]:
    """The arguments ``(memory, rng, q_network, target_network, optimizer, batch_size, gamma)``
    of a training step mid-training: 300 random transitions of the small world, an online
    network after 20 Adam steps (the last one's gradients still in ``.grad``), and its copy
    from before them as target (``same_network``: itself, as in Algorithm 3)."""
    import torch

    from ...learners.networks import torch_threads
    from ...textbook.algorithm_3 import ReplayMemory, q_network, training_step

    env, rng = small_world(), np.random.default_rng(seed)
    memory = ReplayMemory(1000, 5)
    while memory.n_added < 300:  # random flights
        (obs, _), done = env.reset(), False
        while not done:
            action = int(rng.integers(36))
            next_obs, reward, terminated, truncated, _ = env.step(action)
            memory.add(obs, action, reward, next_obs, terminated)
            obs, done = next_obs, terminated or truncated
    online = q_network(generator=torch.Generator().manual_seed(seed))
    target = online if same_network else copy.deepcopy(online)
    optimizer = torch.optim.Adam(online.parameters(), lr=1e-3)
    with torch_threads(1):
        for _ in range(20):
            training_step(memory, rng, online, target, optimizer, _BATCH, _GAMMA)
    return (memory, np.random.default_rng(seed + 1), online, target, optimizer, _BATCH, _GAMMA)


@dataclass(frozen=True)
class StepOutcome:
    """The reference step's loss, how far the student's online network ended from the
    reference's (the largest difference of a weight), and whether the student's step changed
    a separate target network."""

    loss: float
    gap: float
    target_changed: bool


def _outcome(args: tuple[Any, ...], pristine: tuple[Any, ...]) -> StepOutcome:
    """Run the textbook's step on ``pristine`` (a copy of ``args`` from before the student's
    step ran on ``args``) and collect both outcomes."""
    import torch

    from ...textbook.algorithm_3 import training_step

    loss = training_step(*pristine)
    online, target = args[2], args[3]
    changed = target is not online and any(
        not torch.equal(a, b) for a, b in zip(target.parameters(), pristine[3].parameters()))
    gap = max(float((a - b).abs().max().detach())
              for a, b in zip(online.parameters(), pristine[2].parameters()))
    return StepOutcome(loss, gap, changed)


def _step_reference(seed: int | None = None,
                    same_network: bool = False) -> tuple[Any, ...] | None:
    """A hidden case (seed, same network): the arguments of one training step, on which the
    comparison runs the student's step and the textbook's. The public check (no case):
    nothing, the comparison builds its own steps."""
    return None if seed is None else step_arguments(seed, same_network)


def _judge_outcome(loss: Any, outcome: StepOutcome) -> tuple[str, str] | None:
    if not isinstance(loss, (float, int, np.floating)) or isinstance(loss, bool):
        return MALFORMED, (f"your step returned {type(loss).__name__} {loss!r:.40}; expected "
                           "the minibatch loss as a float")
    if not np.isclose(float(loss), outcome.loss, rtol=1e-5, atol=1e-8):
        return WRONG, (f"your step's loss is {float(loss):.6g}, the reference's "
                       f"{outcome.loss:.6g} on the same minibatch")
    if outcome.target_changed:
        return WRONG, "your step changed the target network's weights"
    if outcome.gap > 1e-6:
        return WRONG, ("after your step the online network's weights differ from the "
                       f"reference's by up to {outcome.gap:.2g}")
    return None


def _judge_step(step: Any, args: tuple[Any, ...]) -> tuple[str, str] | None:
    """Run ``step`` on ``args`` and the textbook's step on a copy made before; compare."""
    pristine = copy.deepcopy(args)
    try:
        loss = step(*args)
    except NotImplementedError:
        return NOT_SOLVED, ""
    except Exception as error:  # a student's function: its failure is a verdict
        return MALFORMED, f"your step raised {type(error).__name__}: {error}"
    return _judge_outcome(loss, _outcome(args, pristine))


def _check_training_step(answer: Any, step: tuple[Any, ...] | None) -> tuple[str, str] | None:
    """Public check: the student's step on two mid-training steps (a separate target network,
    then the online network as its own target), then the textbook loop trained with it on the
    small world for :data:`STEP_EPISODES` episodes: its greedy flight must arrive, within
    :data:`STEP_SECONDS`; PyTorch on one thread. A hidden case: the student's step on the
    arguments ``step`` of one training step."""
    import time

    from ...learners.networks import torch_threads
    from ...textbook.algorithm_3 import dqn
    from ...sim.trajectories import rollout

    if not callable(answer):
        return MALFORMED, f"expected a function, got {type(answer).__name__} {answer!r:.40}"
    if step is not None:
        with torch_threads(1):
            return _judge_step(answer, step)
    with torch_threads(1):
        for seed, same_network in PUBLIC_STEPS:
            found = _judge_step(answer, step_arguments(seed, same_network))
            if found is not None:
                own = " (target network = the online network)" if same_network else ""
                return found[0], f"one training step{own}: {found[1]}" if found[1] else ""
        env, start = small_world(), time.perf_counter()
        try:
            model = dqn(env, n_episodes=STEP_EPISODES, target_update=STEP_TARGET_UPDATE,
                        random_state=0, step=answer)
        except Exception as error:  # a student's function: its failure is a verdict
            return MALFORMED, f"the loop with your step raised {type(error).__name__}: {error}"
    seconds, flight = time.perf_counter() - start, rollout(env, model)
    if seconds > STEP_SECONDS:
        return WRONG, (f"the loop with your step took {seconds:.0f} s for {STEP_EPISODES} "
                       f"episodes, more than {STEP_SECONDS:.0f} s")
    if not flight.terminal:
        return WRONG, (f"trained {STEP_EPISODES} episodes with your step, the greedy flight "
                       f"{flight.cells} does not reach the destination")
    return None


register(Exercise(
    key="06-training-step",
    title="lines 7-15 of Algorithm 3: one training step inside the textbook loop",
    reference=_step_reference,
    compare=_check_training_step,
    hidden_cases=HIDDEN_STEPS,
    minutes=BUILDING_MINUTES,
    reveals=("training_step",),
    hint="the check replays the reference's minibatch, so let the memory draw it with the "
         "generator you are given; the target of eq. (26) is read off the target network and "
         "carries no gradient, and nothing is bootstrapped after a transition that ends at the "
         "destination; eq. (29) is a mean of squares; gradients pile up in .grad until "
         "something clears them; return the loss as a Python float",
))


def _minibatch_loss(q_sa: Any, q_plus: Any, loss: str) -> float:
    """The loss the DQN's training step takes for Q(s_i, a_i) = ``q_sa`` and targets
    ``q_plus``: a network whose output layer is its bias (zero weights) gives action i the
    value q_sa[i]; transition i takes action i and ends the episode, so its target is R_i."""
    import torch

    from ...learners.dqn import DQN
    from ...learners.networks import StackedQNetwork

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
    hint="work with the differences d between the targets and the estimates; eq. (29) "
         "averages their squares; Huber's loss is quadratic for small |d| and linear for large "
         "|d|, the two pieces meeting smoothly at |d| = 1",
))


def _double_dqn_target(online: Any, target: Any, batch: tuple[Any, ...], phi: Any,
                       gamma: float) -> np.ndarray:
    """The Double DQN targets the engine's own training step computes for ``batch``."""
    from ...learners.dqn import DQN

    learner = DQN(gamma=gamma, target_update=1, double_q=True, loss="mse")
    return training_step(learner, online, target, batch, phi)[0]


register(Exercise(
    key="06-double-dqn-target",
    title="the Double DQN target: the online network picks a', the target network values it",
    reference=_double_dqn_target,
    inputs=("online", "target", "batch", "phi", "gamma"),
    compare=close(rtol=1e-5, atol=1e-6),
    hint="the next action is the one the online network rates highest in s' (along the "
         "action axis); its value is the one the target network gives that same action; then "
         "eq. (26) as usual, with nothing bootstrapped where done = 1; one number per run and "
         "transition",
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

    from ...sim.env import UAVEnv
    from ...sim.models.paper import DEFAULT_EXPERT_WEIGHTS
    from ...expert import OptimalExpert
    from ...learners.dqn import DQN
    from ...regret import regret
    from ...sim.trajectories import rollout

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

    from ...sim.env import UAVEnv
    from ...expert import OptimalExpert, demonstrate
    from ...irl.apprenticeship import ApprenticeshipLearning
    from ...learners.dqn import DQN
    from ...sim.trajectories import rollout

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
