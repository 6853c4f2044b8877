"""Algorithm 2 of the paper: Q-learning with a linear Q over a feature map, one run.

One linear model per joint action, ``Q(s, a) = theta[a] . x(s)`` (eq. (25)); the agent acts
epsilon-greedily on it (eq. (24)) and moves the model of the action taken one SGD step on the
loss of eq. (27) towards the TD target of eq. (26), by eq. (28):

    Q+(s, a) = R(s')                                if s' is the destination,
    Q+(s, a) = R(s') + gamma * max_a' Q(s', a')     otherwise,
    theta[a] <- theta[a] + alpha * (Q+(s, a) - theta[a] . x(s)) * x(s).

The environment is stepped through the Gymnasium API (``env.reset()``, ``env.step(a)``);
``terminated`` is the destination, ``truncated`` the hop limit DIST_LIM. The comments give
the lines of the paper's pseudo-code as it prints them (line 1 is "Initialization:").
The feature map ``x`` is a parameter: :func:`raw_basis` is the paper's ``[1, phi(s)]``,
:func:`one_hot_basis` one indicator per distinct observation of the world.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from ..sim.env import UAVEnv
from .arguments import check_integer, check_number

__all__ = ["FeatureMap", "Training", "raw_basis", "one_hot_basis", "exploration_draws",
           "q_values", "td_update", "q_learning_lfa"]

FeatureMap = Callable[[NDArray[np.float32]], NDArray[np.float64]]
"""x(s) of eq. (25): an observation (the five features) to the vector the models read."""
BLOCK = 8192
"""Steps whose exploration numbers are drawn from the generator in one call."""


def raw_basis(obs: NDArray[np.float32]) -> NDArray[np.float64]:
    """The paper's x(s) = [1, phi(s)] (eq. (25)): a bias and the five features."""
    return np.concatenate(([1.0], np.asarray(obs, dtype=np.float64)))


def one_hot_basis(env: UAVEnv) -> FeatureMap:
    """x(s) = one indicator per distinct observation of ``env``'s feature table (sorted rows,
    float32 as the environment emits them): a table over what the UAV can see."""
    rows = env.features.values.reshape(-1, env.features.values.shape[-1]).astype(np.float32)
    observations = np.unique(rows, axis=0)
    column = {tuple(row.tolist()): j for j, row in enumerate(observations)}

    def x(obs: NDArray[np.float32]) -> NDArray[np.float64]:
        out = np.zeros(len(observations))
        out[column[tuple(np.asarray(obs, dtype=np.float32).tolist())]] = 1.0
        return out
    return x


def exploration_draws(rng: np.random.Generator, n_actions: int
                      ) -> Iterator[tuple[float, int]]:
    """Endless (u, random action) pairs, one per step: the step explores when u < epsilon.

    Drawn in blocks of :data:`BLOCK` steps, first the uniforms and then the actions, not one
    pair per step: the batched engine draws this way, so that one run's numbers do not depend
    on the other runs, and the same seed then gives the same actions here and there."""
    while True:
        uniforms, actions = rng.random(BLOCK), rng.integers(n_actions, size=BLOCK)
        yield from zip(uniforms.tolist(), actions.tolist())


def q_values(theta: NDArray[np.float64], x_s: NDArray[np.float64]) -> NDArray[np.float64]:
    """Q(s, .) of eq. (25), one entry per action: each row of ``theta`` times x(s), summed
    left to right (``theta @ x_s`` may round differently, which can change a tied argmax)."""
    return (theta * x_s).sum(axis=1)


def td_update(theta: NDArray[np.float64], x_s: NDArray[np.float64], action: int,
              reward: float, x_next: NDArray[np.float64], terminated: bool,
              gamma: float, alpha: float) -> None:
    """Lines 17-23: the TD target of eq. (26) and one SGD step of eq. (28) on the model of
    ``action`` (in place); every other row of ``theta`` stays as it is."""
    q_next = q_values(theta, x_next)                   # line 17: Q(s') = predict(model, phi(s'))
    if terminated:                                     # line 18: s' is the DESTINATION
        q_plus = reward                                # line 20: Q+ = R(s')
    else:
        q_plus = reward + gamma * q_next.max()         # line 22: eq. (26)
    error = q_plus - (theta[action] * x_s).sum()      # eq. (27): L = error^2 / 2
    theta[action] = theta[action] + alpha * error * x_s  # line 23: eq. (28)


@dataclass(frozen=True)
class Training:
    """What one run of :func:`q_learning_lfa` returns: ``theta`` (n_actions, n_columns), the
    36 SGD models, one row per joint action; ``returns``, the accumulated reward of every
    episode (Fig. 7)."""

    theta: NDArray[np.float64]
    returns: list[float]


def q_learning_lfa(env: UAVEnv, seed: int, n_episodes: int = 10_000, *,
                   feature_map: FeatureMap = raw_basis, gamma: float = 0.99,
                   alpha: float = 0.001, epsilon_min: float = 0.1) -> Training:
    """Algorithm 2, one run of ``n_episodes`` episodes with exploration seed ``seed``.

    Defaults are the paper's (Table 2): NUM_EPS = 1e4, gamma = 0.99, alpha = 0.001, the
    epsilon floor 0.1 and the raw basis. The reward is the environment's, ``w . phi(s')``
    (eq. (12)): set it with ``env.set_weights(w)``.
    """
    check_integer("n_episodes", n_episodes, 1)
    check_number("gamma", gamma, 0, 1)
    check_number("alpha", alpha, 0, low_open=True)
    check_number("epsilon_min", epsilon_min, 0, 1)
    n_actions = env.action_space.n                     # 6 moves x 6 powers = 36
    draws = exploration_draws(np.random.default_rng(seed), n_actions)
    obs, _ = env.reset(seed=seed)                      # line 2: load the environment
    theta = np.zeros((n_actions, len(feature_map(obs))))  # the models, from zero
    epsilon = 1.0                                      # line 3
    returns = []
    for episode in range(n_episodes):                  # lines 4, 27: episode < NUM_EPS
        obs, _ = env.reset()                           # lines 5-7: distance 0, reset the UAV
        x_s, total = feature_map(obs), 0.0
        terminated = truncated = False
        while not (terminated or truncated):           # line 8: distance < DIST_LIM, not DONE
            u, random_action = next(draws)
            if u < epsilon:                            # line 9
                action = random_action                 # line 10: random action
            else:                                      # line 11
                action = int(q_values(theta, x_s).argmax())  # line 12: greedy, eq. (24)
            obs, reward, terminated, truncated, _ = env.step(action)  # lines 13-16
            x_next = feature_map(obs)
            td_update(theta, x_s, action, reward, x_next, terminated,
                      gamma, alpha)                    # lines 17-23
            x_s, total = x_next, total + reward        # line 24: distance += 1 (env counts)
        returns.append(total)
        if epsilon > epsilon_min and episode > n_episodes / 10:  # line 25
            epsilon = max(epsilon - 1 / n_episodes, epsilon_min)  # line 26, floor kept
    return Training(theta, returns)                    # line 28: return the SGD model
