"""What a learner's Q-function reads: the features of eq. (11), or a Markov observation.

The reward stays ``w . phi(s')`` of eq. (12) whatever the learner reads. The five features
phi(s) of eq. (11) are a basis for that reward, not a state: two cells can share every
feature (cell 5 at hop 0 looks exactly like the source in the default world) while the best
action for some w differs between them, and no function of phi alone can then act well in
both. The observation a learner reads is therefore a choice, one of :data:`OBSERVATIONS`:

``"features"``
    phi(s), the paper's (eq. (11), the input of the network of Fig. 4): 5 numbers.
``"markov"``
    phi(s), then a one-hot of the cell (``n_cells`` numbers), then ``hops / hop_limit``:
    5 + n_cells + 1 numbers (31 in the default world). From ``(cell, hops, power)`` action
    ``a`` leads to ``(next_cell[cell, a], hops + 1, power_of_action[a])``, so the cell and
    the hop count fix every future and hence Q(s, .); the features stay, as what the
    reward is made of.

:class:`ObservationEncoding` computes an observation from ``(phi, cell, hops)``, for one
state, for the flat states of :class:`~uavirl_edu.sim.mdp.FlatMDP`
(:meth:`ObservationEncoding.table`), or from what :meth:`UAVEnv.step
<uavirl_edu.sim.env.UAVEnv.step>` returns (:meth:`ObservationEncoding.from_step`: the features
and the ``info`` dict). :class:`MarkovObservation` is the Gymnasium observation wrapper that
makes an environment return the Markov observation, with its own ``observation_space``, so
that any Gymnasium code (Stable-Baselines3, the textbook algorithms) reads it unchanged.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces
from numpy.typing import ArrayLike, NDArray

from .._internal.checks import is_integer
from .env import UAVEnv
from .models import N_FEATURES

__all__ = ["OBSERVATIONS", "check_observation", "ObservationEncoding", "observation_table",
           "MarkovObservation"]

OBSERVATIONS = ("features", "markov")
"""What a learner's Q-function can read (see the module docstring)."""


def check_observation(observation: object) -> None:
    """ValueError unless ``observation`` is one of :data:`OBSERVATIONS`."""
    if not (isinstance(observation, str) and observation in OBSERVATIONS):
        raise ValueError(f"observation = {observation!r} is invalid: expected one of "
                         f"{list(OBSERVATIONS)} ('features': phi(s) of eq. (11); 'markov': "
                         "phi(s), a one-hot of the cell and hops / hop_limit)")


@dataclass(frozen=True)
class ObservationEncoding:
    """The observation ``kind`` (one of :data:`OBSERVATIONS`) of a world of ``n_cells``
    cells and hop limit ``hop_limit``."""

    kind: str
    n_cells: int
    hop_limit: int

    def __post_init__(self) -> None:
        check_observation(self.kind)
        for name in ("n_cells", "hop_limit"):
            value = getattr(self, name)
            if not (is_integer(value) and value >= 1):
                raise ValueError(f"ObservationEncoding.{name} = {value!r} is invalid: "
                                 "expected an integer >= 1")

    @classmethod
    def of(cls, env: gym.Env, kind: str) -> "ObservationEncoding":
        """The encoding ``kind`` of the world of ``env`` (a :class:`~uavirl_edu.sim.env.UAVEnv`
        or a wrapper of one)."""
        check_observation(kind)
        config = _uav_env(env).config
        return cls(kind, int(config.n_cells), int(config.hop_limit))

    @property
    def size(self) -> int:
        """The length of one observation."""
        return N_FEATURES if self.kind == "features" else N_FEATURES + self.n_cells + 1

    def encode(self, phi: ArrayLike, cell: ArrayLike, hops: ArrayLike) -> NDArray[np.float64]:
        """The observations of states with features ``phi`` (..., 5), cells ``cell`` and hop
        counts ``hops`` (each of shape ``...``), as float64 (..., size)."""
        features = np.asarray(phi, dtype=float)
        if self.kind == "features":
            return features
        cells = np.asarray(cell, dtype=np.int64)
        one_hot = (cells[..., None] == np.arange(self.n_cells)).astype(float)
        hop_fraction = np.asarray(hops, dtype=float)[..., None] / self.hop_limit
        return np.concatenate([features, one_hot, hop_fraction], axis=-1)

    def table(self, env: UAVEnv) -> NDArray[np.float64]:
        """The observation of every flat state ``s = (cell * (hop_limit + 1) + hops) *
        n_powers + power`` of ``env.tables`` (at call time), (n_states, size); for
        ``"features"`` exactly the feature table's rows."""
        values = _uav_env(env).tables.features.values  # [cell, hops, power, feature]
        self._check_world(values.shape[0], values.shape[1] - 1)
        cell, hops, _ = np.unravel_index(np.arange(int(np.prod(values.shape[:3]))),
                                         values.shape[:3])
        return self.encode(values.reshape(-1, values.shape[-1]), cell, hops)

    def from_step(self, obs: ArrayLike, info: Mapping[str, Any] | None) -> ArrayLike:
        """This encoding's observation from what ``env.step`` or ``env.reset`` returns: ``obs``
        as it is for ``"features"`` or when it already has ``size`` numbers in its last axis
        (a :class:`MarkovObservation`'s), or, for ``"markov"``, the features ``obs`` (5,) of a
        bare environment completed with ``info["cell"]`` and ``info["hops"]``."""
        if self.kind == "features":
            return obs
        x = np.asarray(obs, dtype=float)
        if x.shape[-1:] == (self.size,):
            return obs
        if x.shape == (N_FEATURES,):
            if info is None or "cell" not in info or "hops" not in info:
                raise ValueError(f"info = {info!r} is invalid with the features obs of shape "
                                 f"{x.shape}: observation = 'markov' needs info['cell'] and "
                                 "info['hops'] (what UAVEnv.step returns), or the Markov "
                                 f"observation ({self.size},) of MarkovObservation(env)")
            cell, hops = info["cell"], info["hops"]
            if not (is_integer(cell) and 0 <= cell < self.n_cells
                    and is_integer(hops) and 0 <= hops <= self.hop_limit):
                raise ValueError(f"info cell = {cell!r}, hops = {hops!r} is invalid: expected "
                                 f"a cell in 0..{self.n_cells - 1} and hops in "
                                 f"0..{self.hop_limit}")
            return self.encode(x, cell, hops)
        raise ValueError(f"obs of shape {x.shape} is invalid for observation = 'markov': "
                         f"expected ({self.size},) (MarkovObservation(env)) or the features "
                         f"({N_FEATURES},) with info")

    def bounds(self, features_space: spaces.Box) -> tuple[NDArray[np.float32],
                                                          NDArray[np.float32]]:
        """The float32 ``(low, high)`` of this encoding's observations, from the features'
        Box: the features' bounds, then [0, 1] for the one-hot and the hop fraction."""
        low = np.asarray(features_space.low, dtype=np.float32)
        high = np.asarray(features_space.high, dtype=np.float32)
        extra = self.size - N_FEATURES
        return (np.concatenate([low, np.zeros(extra, np.float32)]),
                np.concatenate([high, np.ones(extra, np.float32)]))

    def _check_world(self, n_cells: int, hop_limit: int) -> None:
        if (n_cells, hop_limit) != (self.n_cells, self.hop_limit):
            raise ValueError(f"env has {n_cells} cells and hop limit {hop_limit}: this "
                             f"{self.kind!r} observation was made for {self.n_cells} cells and "
                             f"hop limit {self.hop_limit} (expected the world it was fitted on)")


def observation_table(env: UAVEnv, observation: str = "features") -> NDArray[np.float64]:
    """The ``observation`` (one of :data:`OBSERVATIONS`) of every flat state of ``env``,
    (n_states, size): what a learner reading it is shown in each state."""
    return ObservationEncoding.of(env, observation).table(env)


class MarkovObservation(gym.ObservationWrapper):
    """A :class:`~uavirl_edu.sim.env.UAVEnv` (or a wrapper of one) that returns the Markov
    observation: phi(s) of eq. (11), a one-hot of the cell and ``hops / hop_limit``.

    ``observation_space`` is ``Box(low, high, (5 + n_cells + 1,), float32)``, the features'
    bounds followed by [0, 1]; rewards, ends and ``info`` are the environment's. Wrap the
    wind (:mod:`uavirl_edu.sim.wind`) inside this wrapper, so that a gust's step is encoded too.
    """

    def __init__(self, env: gym.Env) -> None:
        super().__init__(env)
        self.encoding = ObservationEncoding.of(env, "markov")
        low, high = self.encoding.bounds(env.observation_space)
        self.observation_space = spaces.Box(low, high, dtype=np.float32)

    def observation(self, observation: NDArray[np.float32]) -> NDArray[np.float32]:
        cell, hops, _ = _uav_env(self).state
        return self.encoding.encode(observation, cell, hops).astype(np.float32)


def _uav_env(env: gym.Env) -> UAVEnv:
    base = env.unwrapped
    if not isinstance(base, UAVEnv):
        raise ValueError(f"env = {env!r} is invalid: expected a UAVEnv or a wrapper of one")
    return base
