"""``UAVEnv``: the paper's MDP (section 3.1) as a Gymnasium 1.x environment."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces
from numpy.typing import ArrayLike, NDArray

from .._internal.checks import is_integer
from .config import SimConfig
from .models import FeatureTable
from .features import check_weights, feature_table
from .world import MOVE_NAMES, World

__all__ = ["N_MOVES", "encode_action", "decode_action", "MDPTables", "UAVEnv", "reference_code_env"]

N_MOVES = len(MOVE_NAMES)

RESET_OPTIONS = ("start_cell",)
"""The keys :meth:`UAVEnv.reset` reads from ``options``."""


def encode_action(move: int, power_index: int, n_powers: int = 6) -> int:
    """Joint action id ``power_index * 6 + move`` (the authors' encoding)."""
    if not (is_integer(move) and 0 <= move < N_MOVES):
        raise ValueError(f"move = {move!r} is invalid: expected 0..{N_MOVES - 1} "
                         f"({', '.join(MOVE_NAMES)})")
    if not (is_integer(power_index) and 0 <= power_index < n_powers):
        raise ValueError(f"power_index = {power_index!r} is invalid: expected 0..{n_powers - 1}")
    return int(power_index) * N_MOVES + int(move)


def decode_action(action: int, n_powers: int = 6) -> tuple[int, int]:
    """Inverse of :func:`encode_action`: ``(move, power_index)``."""
    if not (is_integer(action) and 0 <= action < N_MOVES * n_powers):
        raise ValueError(f"action = {action!r} is invalid: expected an integer in "
                         f"0..{N_MOVES * n_powers - 1}")
    power_index, move = divmod(int(action), N_MOVES)
    return move, power_index


@dataclass(frozen=True)
class MDPTables:
    """The deterministic MDP as arrays, for planners and fast learners.

    A state is ``(cell, hops, power_index)``; action ``a`` leads to
    ``(next_cell[cell, a], hops + 1, power_of_action[a])``.
    """

    next_cell: NDArray[np.int64]  # [cell, action]
    power_of_action: NDArray[np.int64]  # [action]
    move_of_action: NDArray[np.int64]  # [action]
    features: FeatureTable
    source_cell: int
    destination_cell: int
    hop_limit: int

    @property
    def n_actions(self) -> int:
        return self.power_of_action.size

    @classmethod
    def from_world(cls, world: World, features: FeatureTable) -> "MDPTables":
        cfg = world.config
        n_actions = N_MOVES * cfg.n_powers
        actions = np.arange(n_actions)
        power_of_action, move_of_action = np.divmod(actions, N_MOVES)
        table = world.grid.neighbour_table[:, move_of_action]
        stay = np.broadcast_to(np.arange(cfg.n_cells)[:, None], table.shape)
        return cls(np.where(table < 0, stay, table), power_of_action, move_of_action, features,
                   cfg.source_cell, cfg.destination_cell, cfg.hop_limit)


class UAVEnv(gym.Env):
    """A cellular-connected UAV flying over hexagonal cells (paper, sections 2 and 3.1).

    ## Description
    The UAV starts in the source cell and must reach the destination cell within the hop
    limit, choosing at every step one of six moves and one of the transmit powers. It trades
    its uplink throughput (eq. (6)) against the interference (eq. (7)) it causes on the UEs of the
    neighbour cells.

    ## Action Space
    ``Discrete(6 * n_powers)`` (36 by default): ``action = power_index * 6 + move`` with moves
    N, NE, SE, S, SW, NW (see :func:`encode_action`). A move off the grid leaves the UAV where
    it is and still uses a step.

    ## Observation Space
    ``Box(0, 1, (5,), float32)``: the features of eq. (11), (distance, hops, success,
    throughput, interference); see :mod:`uavirl_edu.sim.features`. The bounds are the feature
    table's (``config.feature_model = "reference-code"``: success reaches 5). Two cells can
    share every feature; :class:`~uavirl_edu.sim.observations.MarkovObservation` wraps the
    environment to add a one-hot of the cell and the hop fraction (a Markov observation).

    ## Starting State
    The source cell (``options={"start_cell": k}`` picks another; ``start_cell`` is the only
    option, :data:`RESET_OPTIONS`), zero hops, and the lowest power for the throughput and
    interference features (no transmission has been chosen yet). Starting in the destination
    gives an episode that is already over.

    ## Reward
    ``weights . phi(s')`` of eq. (12) for the state reached; 0 when ``weights`` is None.

    ## Episode End
    ``terminated`` when the UAV reaches the destination; ``truncated`` when the hop limit is
    used up first. Calling ``step`` after the end raises ``RuntimeError``.

    ## Arguments
    ``config``: a :class:`~uavirl_edu.SimConfig` (default: the paper's). ``weights``: five
    reward weights or None. ``render_mode``: None or ``"rgb_array"``.
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 4}

    def __init__(self, config: SimConfig | None = None, weights: ArrayLike | None = None,
                 render_mode: str | None = None) -> None:
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode = {render_mode!r} is invalid: expected None or "
                             "'rgb_array'")
        if config is not None and not isinstance(config, SimConfig):
            raise ValueError(f"config = {config!r} is invalid: expected None (the paper's "
                             "world) or a SimConfig, e.g. SimConfig.from_model_preset('paper')")
        self.config = config if config is not None else SimConfig()
        self.render_mode = render_mode
        self.world = World(self.config)
        self.features = feature_table(self.world)
        self.tables = MDPTables.from_world(self.world, self.features)
        self.action_space = spaces.Discrete(self.tables.n_actions)
        self.observation_space = spaces.Box(np.array(self.features.low, dtype=np.float32),
                                            np.array(self.features.high, dtype=np.float32),
                                            dtype=np.float32)
        self.feature_names = self.features.names
        self.set_weights(weights)
        self._done = True
        self._cell, self._hops, self._power = self.config.source_cell, 0, 0

    def set_weights(self, weights: ArrayLike | None) -> None:
        """Set the reward weights w of eq. (12) (None: zero reward).

        ValueError, leaving the weights as they were, unless ``weights`` passes
        :func:`~uavirl_edu.sim.features.check_weights` and gives a finite reward in every state."""
        if weights is None:
            self.weights = None
            self._reward_table = np.zeros(self.features.values.shape[:3])
            return
        w = check_weights(weights)
        with np.errstate(over="ignore", invalid="ignore"):
            table = self.features.values @ w
        if not np.all(np.isfinite(table)):
            raise ValueError(f"weights = {weights!r} is invalid: the reward w . phi(s) "
                             "overflows to inf in some state; expected weights whose reward "
                             "is finite in every state (smaller magnitudes)")
        self.weights, self._reward_table = w, table

    # -- Gymnasium API -----------------------------------------------------------------------
    def reset(self, *, seed: int | None = None,
              options: dict[str, Any] | None = None) -> tuple[NDArray[np.float32], dict]:
        start = self.config.source_cell
        if options is not None and not isinstance(options, Mapping):
            raise ValueError(f"options = {options!r} is invalid: expected None or a dict, "
                             f"with the keys {list(RESET_OPTIONS)}")
        unknown = [key for key in options or () if key not in RESET_OPTIONS]
        if unknown:
            raise ValueError(f"options = {options!r} is invalid: unknown key(s) "
                             f"{', '.join(map(repr, unknown))}; expected only "
                             f"{list(RESET_OPTIONS)}")
        if options and "start_cell" in options:
            start = options["start_cell"]
            if not (is_integer(start) and 0 <= start < self.config.n_cells):
                raise ValueError(f"options['start_cell'] = {start!r} is invalid: expected a "
                                 f"cell id in 0..{self.config.n_cells - 1}")
            start = int(start)
        super().reset(seed=seed)
        if self.config.ue_mobility:
            self.world = World(self.config)  # every episode starts from the same UE layout
            self._refresh_tables()
        self._cell, self._hops, self._power = start, 0, 0
        self._done = start == self.config.destination_cell
        self.world.uav.reset(start)
        return self._observation(), self._info()

    def step(self, action: int) -> tuple[NDArray[np.float32], float, bool, bool, dict]:
        if not (is_integer(action) and 0 <= action < self.tables.n_actions):
            raise ValueError(f"action = {action!r} is invalid: expected an integer in "
                             f"0..{self.tables.n_actions - 1}")
        if self._done:
            raise RuntimeError("step() called after the episode ended: call reset() first")
        if self.config.ue_mobility:
            self.world.move_ues(self.np_random)
            self._refresh_tables()
        self._cell = int(self.tables.next_cell[self._cell, action])
        self._power = int(self.tables.power_of_action[action])
        self._hops += 1
        self.world.uav.fly(self._cell, self._power)
        terminated = self._cell == self.config.destination_cell
        truncated = not terminated and self._hops >= self.config.hop_limit
        self._done = terminated or truncated
        reward = float(self._reward_table[self._cell, self._hops, self._power])
        return self._observation(), reward, terminated, truncated, self._info()

    def push(self, cell: int) -> tuple[NDArray[np.float32], float, bool, bool, dict]:
        """An external push (a wind gust): move the UAV into ``cell`` without using a hop.

        Keeps the hop count and the power; returns what :meth:`step` returns, for the state
        the UAV was pushed into (``terminated`` if that is the destination). Used by
        :func:`uavirl_edu.expert.demonstrate` for windy demonstrations.
        """
        if not (is_integer(cell) and 0 <= cell < self.config.n_cells):
            raise ValueError(f"cell = {cell!r} is invalid: expected a cell id in "
                             f"0..{self.config.n_cells - 1}")
        if self._done:
            raise RuntimeError("push() called after the episode ended: call reset() first")
        self._cell = int(cell)
        uav = self.world.uav
        uav.cell = self._cell
        uav.path.append(self._cell)
        uav.powers.append(self._power)
        terminated = self._cell == self.config.destination_cell
        truncated = not terminated and self._hops >= self.config.hop_limit
        self._done = terminated or truncated
        reward = float(self._reward_table[self._cell, self._hops, self._power])
        return self._observation(), reward, terminated, truncated, self._info()

    def render(self) -> NDArray[np.uint8] | None:
        if self.render_mode != "rgb_array":
            return None
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.figure import Figure

        from ..plots.world import draw_path, draw_world

        fig = Figure(figsize=(6, 6), dpi=80)
        canvas = FigureCanvasAgg(fig)
        ax = fig.add_subplot()
        draw_world(ax, self.world)
        draw_path(ax, self.world, self.world.uav.path, self.world.uav.powers)
        canvas.draw()
        return np.asarray(canvas.buffer_rgba())[..., :3].copy()

    # -- state -------------------------------------------------------------------------------
    @property
    def state(self) -> tuple[int, int, int]:
        """The true MDP state ``(cell, hops, power_index)``."""
        return self._cell, self._hops, self._power

    def _refresh_tables(self) -> None:
        self.features = feature_table(self.world)
        self.tables = MDPTables.from_world(self.world, self.features)
        self.set_weights(self.weights)

    def _observation(self) -> NDArray[np.float32]:
        return self.features.values[self._cell, self._hops, self._power].astype(np.float32)

    def _info(self) -> dict[str, Any]:
        t = self.world.tables
        c, p = self._cell, self._power
        return {
            "cell": c,
            "hops": self._hops,
            "power_index": p,
            "power_mw": self.config.powers_mw[p],
            "throughput_bps": float(t.throughput_bps[c, p]),
            "interference_mw": float(t.interference_mw[c, p]),
            "snr_db": float(t.snr_db[c, p]),
            "rate_loss_bps": float(t.rate_loss_bps[c, p]),
            "distance_to_destination": int(self.world.hop_distance_to_destination[c]),
            "neighbour_ues": int(t.neighbour_ue_counts[c]),
        }


def reference_code_env(**kwargs: Any) -> UAVEnv:
    """The environment of the authors' code's model (``SimConfig.from_model_preset(
    "reference-code")``), Gymnasium's ``"UAVIRL-ReferenceCode-v0"``."""
    return UAVEnv(SimConfig.from_model_preset("reference-code"), **kwargs)
