"""Validated, frozen configuration of the simulated world (paper Table 2 and its open choices).

Every field says where its value comes from:

- *paper*: Table 2 or sections 2 / 4.1 of the paper;
- *code*: the authors' public simulator (facts in ``shared/DESIGN.md``);
- *ours*: the paper is silent; our choice, with the reason next to it.
"""

from __future__ import annotations

import dataclasses
import math
import numbers
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import NamedTuple

import numpy as np


__all__ = ["EnvironmentPreset", "PRESETS", "CHANNELS", "RADIO_MODELS", "UE_LAYOUTS",
           "FEATURE_MODELS", "MODEL_PRESETS", "PhysicalRange", "PHYSICAL_RANGES",
           "MAX_TABLE_BYTES", "SimConfig"]


@dataclass(frozen=True)
class EnvironmentPreset:
    """Al-Hourani et al. (2014) air-to-ground parameters: eq. (3) constants and excess losses."""

    name: str
    c1: float
    c2: float
    eta_los_db: float
    eta_nlos_db: float


# Al-Hourani, Kandeepan, Lardner, "Optimal LAP altitude for maximum coverage", IEEE WCL 2014,
# Table I. Dense urban uses the paper's Table 2 values (12.076, 0.114), which are that fit's.
PRESETS: dict[str, EnvironmentPreset] = {
    "suburban": EnvironmentPreset("suburban", 4.88, 0.43, 0.1, 21.0),
    "urban": EnvironmentPreset("urban", 9.61, 0.16, 1.0, 20.0),
    "dense_urban": EnvironmentPreset("dense_urban", 12.076, 0.114, 1.6, 23.0),
    "high_rise_urban": EnvironmentPreset("high_rise_urban", 27.23, 0.08, 2.3, 34.0),
}

CHANNELS = ("probabilistic", "los")
"""``"probabilistic"``: the LoS/NLoS mix of eq. (4); ``"los"``: always line of sight."""

RADIO_MODELS = ("paper", "reference-code")
"""The radio models a config may name (:func:`uavirl_edu.sim.models.radio_model`): ``"paper"``:
eqs. (1)-(9) with the :data:`CHANNELS` scenario; ``"reference-code"``: the authors' code's
``|h|^2 = 2 G^2 / d^4``, throughput in bit/s/Hz and interference at the UEs
(:mod:`uavirl_edu.sim.models.reference_code`; the channel scenario, noise, frequency and resource
blocks are not part of it, nor are the UEs' rates)."""

UE_LAYOUTS = ("reference", "random")
"""``"reference"``: the authors' 75 fixed UE positions; ``"random"``: seeded uneven layout."""

FEATURE_MODELS = ("paper", "reference-code")
"""The feature models a config may name (:func:`uavirl_edu.sim.models.feature_model`): ``"paper"``:
the section 3.1 features in [0, 1]; ``"reference-code"``: the authors' code's five (squared)
features, success = 5 (:mod:`uavirl_edu.sim.models.reference_code`)."""

REFERENCE_CODE_POWERS_MW = (50.0, 60.0, 80.0, 100.0, 150.0, 200.0)
"""The authors' code's six UAV transmit powers in mW (``reference_code.POWERS_MW``)."""

MODEL_PRESETS: dict[str, dict[str, object]] = {
    "paper": {},
    "reference-code": {
        "radio_model": "reference-code",
        "feature_model": "reference-code",
        "powers_mw": REFERENCE_CODE_POWERS_MW,  # code: its six powers, 50 to 200 mW
        "throughput_threshold_bps": 0.0,  # code: no throughput constraint
    },
}
"""Whole-model presets, the fields they set on top of the defaults: ``"paper"`` is the paper's
model (the defaults), ``"reference-code"`` the authors' public code, which reproduces its stored
numbers. Select one with :meth:`SimConfig.from_model_preset` (``preset`` is the Al-Hourani
environment of the channel, a different thing)."""


class PhysicalRange(NamedTuple):
    """The closed range ``[low, high]`` (in ``unit``) a physical field of :class:`SimConfig`
    may take, and what its ends stand for."""

    low: float
    high: float
    unit: str
    meaning: str

    def __str__(self) -> str:
        return f"a value in [{self.low:g}, {self.high:g}] {self.unit} ({self.meaning})"


PHYSICAL_RANGES: dict[str, PhysicalRange] = {
    "cell_radius_m": PhysicalRange(1.0, 1e5, "m", "from a 1 m pico cell to a 100 km macro cell"),
    "altitude_m": PhysicalRange(1.0, 2e4, "m", "from 1 m up to a high-altitude platform"),
    "antenna_gain": PhysicalRange(1e-3, 1e6, "(linear)", "-30 dBi to +60 dBi"),
    "frequency_hz": PhysicalRange(1e6, 3e11, "Hz", "radio, 1 MHz to 300 GHz"),
    "noise_dbm": PhysicalRange(-200.0, 30.0, "dBm", "noise power per resource block"),
    "rb_bandwidth_hz": PhysicalRange(1.0, 1e9, "Hz", "1 Hz to 1 GHz per resource block"),
    "ue_power_mw": PhysicalRange(1e-6, 1e4, "mW", "-60 dBm to 40 dBm"),
    "powers_mw": PhysicalRange(1e-6, 1e4, "mW", "each power, -60 dBm to 40 dBm"),
    "n_resource_blocks": PhysicalRange(1, 10_000, "RBs", "a carrier has at most a few hundred"),
}
"""The physical fields' ranges (for ``powers_mw``, of each power): within them every radio
table of the world is finite (the world still checks its tables and names the fields if one is
not)."""

MAX_TABLE_BYTES = 2 * 1024 ** 3
"""Largest :meth:`SimConfig.table_bytes` a config may have (2 GiB); larger worlds are refused
before anything is allocated. The estimate covers one environment's tables; learners may hold
a copy per worker process, and 2 GiB keeps a few copies within a laptop's memory while still
admitting a 300x300 grid at the default hop limit and powers."""

# sizes the table estimate uses (config cannot import world or features, which import it)
_ENTRY_BYTES = 8  # float64 and int64 entries
_N_FEATURES = 5  # features.N_FEATURES
_N_MOVES = 6  # len(world.MOVE_NAMES)


def _fail(field_name: str, value: object, allowed: str) -> None:
    raise ValueError(f"SimConfig.{field_name} = {value!r} is invalid: expected {allowed}")


def _fail_together(fields: Mapping[str, object], allowed: str) -> None:
    """Reject a combination of fields: ``SimConfig.a = 1, b = 2 are invalid together: ...``."""
    values = ", ".join(f"{name} = {value!r}" for name, value in fields.items())
    raise ValueError(f"SimConfig.{values} are invalid together: expected {allowed}")


def _check_choice(field_name: str, value: object, choices: Sequence[str]) -> None:
    """Reject ``value`` unless it is a string among ``choices``."""
    if not isinstance(value, str) or value not in choices:
        _fail(field_name, value, f"a string, one of {list(choices)}")


def _format_bytes(n_bytes: float) -> str:
    """``n_bytes`` in the largest of KiB, MiB and GiB it reaches, one decimal (``"1.5 GiB"``)."""
    for unit, size in (("GiB", 1024 ** 3), ("MiB", 1024 ** 2)):
        if n_bytes >= size:
            return f"{n_bytes / size:.1f} {unit}"
    return f"{n_bytes / 1024:.1f} KiB"


@dataclass(frozen=True)
class SimConfig:
    """All parameters of the simulated world; the defaults reproduce the paper's setting.

    Invalid values raise ``ValueError`` naming the field, the value and what is allowed:
    physical fields must lie in their :data:`PHYSICAL_RANGES`, and the world's tables
    (:meth:`table_bytes`) within :data:`MAX_TABLE_BYTES`.
    Use :meth:`replace` to derive a variant (``cfg.replace(channel="los")``).
    """

    # --- grid -------------------------------------------------------------------------------
    n_rows: int = 5  # code: 5x5 cells (paper: 25 BSs)
    n_cols: int = 5  # code
    cell_radius_m: float = 10.0  # code: hexagon radius R = 10 m (paper silent)
    source_cell: int = 0  # paper: BS_0 is the source (section 4.1)
    destination_cell: int = 24  # paper: BS_24 is the destination
    hop_limit: int = 8  # code: DIST_LIM = 8 hops (paper: "a certain number of movements")

    # --- UAV --------------------------------------------------------------------------------
    altitude_m: float = 50.0  # paper Table 2: H = 50 m
    powers_mw: tuple[float, ...] = (50.0, 80.0, 110.0, 140.0, 170.0, 200.0)
    # paper: six discrete powers from 50 to 200 mW; ours: evenly spaced (paper gives only the ends)
    antenna_gain: float = 100.0  # paper Table 2: UAV antenna gain 100 (linear)

    # --- radio ------------------------------------------------------------------------------
    frequency_hz: float = 2.0e9  # paper Table 2: 2 GHz
    noise_dbm: float = -90.0  # paper Table 2: N0 = -90 dBm; ours: read as noise power per RB
    preset: str = "dense_urban"  # paper: dense urban environment
    channel: str = "probabilistic"  # paper: eq. (4); "los" is the second scenario of section 4
    n_resource_blocks: int = 4  # ours: K = 4 UAV uplink RBs (paper silent), power split evenly
    rb_bandwidth_hz: float = 180e3  # ours: one LTE resource block is 180 kHz (paper silent)
    rbs_shared_per_ue: int = 1  # paper eq. (7): "at least one" RB of each neighbour UE is shared
    throughput_threshold_bps: float = 10.0e6
    # ours: T_bar = 10 Mbit/s, below the UAV's rate at every power on the default world, so the
    # constraint of eq. (10d) is active only when a user lowers the power range or raises T_bar.

    # --- ground users -----------------------------------------------------------------------
    n_ues: int = 75  # paper Table 2: 75 UEs
    ue_power_mw: float = 2.0  # paper Table 2: UE transmit power 2 mW
    ue_layout: str = "reference"  # code: the authors' 75 positions; "random" for other layouts
    ue_seed: int = 0  # ours: seed of the "random" layout (UE moves draw from the env's RNG)
    ue_mobility: bool = False  # paper: UEs move randomly; code: static. Off by default (code)
    ue_step_m: float = 1.0  # ours: std of a UE's random-walk step per UAV step when mobile

    # --- models (MODEL_PRESETS sets both) -----------------------------------------------------
    radio_model: str = "paper"  # one of RADIO_MODELS
    feature_model: str = "paper"  # one of FEATURE_MODELS

    # derived, for convenience
    n_cells: int = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        self._normalise_numbers()
        for name in ("n_rows", "n_cols"):
            if getattr(self, name) < 1:
                _fail(name, getattr(self, name), "a positive integer")
        if self.n_rows * self.n_cols < 2:
            _fail("n_rows", self.n_rows, "a grid of at least two cells (n_rows * n_cols >= 2)")
        n_cells = self.n_rows * self.n_cols
        object.__setattr__(self, "n_cells", n_cells)
        for name in ("cell_radius_m", "altitude_m", "antenna_gain", "frequency_hz",
                     "rb_bandwidth_hz", "ue_power_mw"):
            if getattr(self, name) <= 0:
                _fail(name, getattr(self, name), "a finite number > 0")
        for name in ("source_cell", "destination_cell"):
            value = getattr(self, name)
            if not 0 <= value < n_cells:
                _fail(name, value, f"a cell id in 0..{n_cells - 1} on a "
                      f"{self.n_rows}x{self.n_cols} grid")
        if self.source_cell == self.destination_cell:
            _fail("destination_cell", self.destination_cell,
                  f"a cell other than source_cell = {self.source_cell}")
        if self.hop_limit < 1:
            _fail("hop_limit", self.hop_limit, "a positive integer")
        powers = _as_floats(self.powers_mw)
        if not powers or not all(math.isfinite(p) and p > 0 for p in powers):
            _fail("powers_mw", self.powers_mw, "a non-empty sequence of finite powers > 0 mW")
        if list(powers) != sorted(set(powers)):
            _fail("powers_mw", self.powers_mw, "distinct powers in increasing order")
        object.__setattr__(self, "powers_mw", powers)
        _check_choice("preset", self.preset, sorted(PRESETS))
        _check_choice("channel", self.channel, CHANNELS)
        for name in ("n_resource_blocks", "rbs_shared_per_ue"):
            if getattr(self, name) < 1:
                _fail(name, getattr(self, name), "a positive integer")
        if self.rbs_shared_per_ue > self.n_resource_blocks:
            _fail("rbs_shared_per_ue", self.rbs_shared_per_ue,
                  f"at most n_resource_blocks = {self.n_resource_blocks}")
        self._check_physical_ranges()
        for name in ("throughput_threshold_bps", "ue_step_m"):
            if getattr(self, name) < 0:
                _fail(name, getattr(self, name), "a finite number >= 0")
        for name in ("n_ues", "ue_seed"):
            if getattr(self, name) < 0:
                _fail(name, getattr(self, name), "an integer >= 0")
        _check_choice("ue_layout", self.ue_layout, UE_LAYOUTS)
        if self.ue_layout == "reference" and (n_cells != 25 or self.n_ues != 75
                                              or self.cell_radius_m != 10.0):
            _fail("ue_layout", self.ue_layout, "'random' unless the grid is 5x5 with radius "
                  "10 m and n_ues = 75 (the authors' fixed positions exist only for that world)")
        if not isinstance(self.ue_mobility, (bool, np.bool_)):
            _fail("ue_mobility", self.ue_mobility, "True or False")
        object.__setattr__(self, "ue_mobility", bool(self.ue_mobility))
        _check_choice("radio_model", self.radio_model, RADIO_MODELS)
        _check_choice("feature_model", self.feature_model, FEATURE_MODELS)
        self._check_table_bytes()

    def _check_physical_ranges(self) -> None:
        """Reject a physical field (each power of ``powers_mw``) outside its
        :data:`PHYSICAL_RANGES` entry."""
        for name, allowed in PHYSICAL_RANGES.items():
            value = getattr(self, name)
            values = value if isinstance(value, tuple) else (value,)
            if not all(allowed.low <= v <= allowed.high for v in values):
                _fail(name, value, str(allowed))

    def _check_table_bytes(self) -> None:
        """Reject a world whose :meth:`table_bytes` exceed :data:`MAX_TABLE_BYTES`."""
        needed = self.table_bytes()
        if needed > MAX_TABLE_BYTES:
            n_states = self.n_cells * (self.hop_limit + 1) * self.n_powers
            _fail_together(
                {name: getattr(self, name)
                 for name in ("n_rows", "n_cols", "hop_limit", "powers_mw", "n_ues")},
                f"tables of at most MAX_TABLE_BYTES = {_format_bytes(MAX_TABLE_BYTES)}; these "
                f"need {_format_bytes(needed)} (n_rows * n_cols * (hop_limit + 1) * "
                f"len(powers_mw) = {n_states} states, {_N_MOVES * self.n_powers} actions)")

    def table_bytes(self) -> int:
        """Estimated bytes of the tables one environment of this config holds.

        Counted in 8-byte entries: per state (``n_cells * (hop_limit + 1) * n_powers`` of
        them) the features, the reward and the successor of every action (the flat MDP of the
        learners); per cell the neighbours, their gains and hop distances, the successor of
        every action and the radio tables; per UE its position and cell, and for each of its
        neighbour cells the UAV's interference and the UE's rate loss at every power.
        """
        n_actions = _N_MOVES * self.n_powers
        n_states = self.n_cells * (self.hop_limit + 1) * self.n_powers
        per_state = _N_FEATURES + 1 + n_actions
        per_cell = 3 * _N_MOVES + n_actions + 5 * self.n_powers
        per_ue = 3 + _N_MOVES * (3 + 2 * self.n_powers)
        return _ENTRY_BYTES * (n_states * per_state + self.n_cells * per_cell
                               + self.n_ues * per_ue)

    def _normalise_numbers(self) -> None:
        """Store integer fields as ``int`` and real fields as ``float`` (numpy scalars are
        accepted, e.g. from widgets); anything else, booleans included, is rejected."""
        for name in _INT_FIELDS:
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, numbers.Integral):
                _fail(name, value, "an integer")
            object.__setattr__(self, name, int(value))
        for name in _FLOAT_FIELDS:
            value = getattr(self, name)
            if (isinstance(value, bool) or not isinstance(value, numbers.Real)
                    or not math.isfinite(value)):
                _fail(name, value, "a finite number")
            object.__setattr__(self, name, float(value))

    @property
    def environment(self) -> EnvironmentPreset:
        """The Al-Hourani preset named by :attr:`preset`."""
        return PRESETS[self.preset]

    @property
    def n_powers(self) -> int:
        return len(self.powers_mw)

    def replace(self, **changes: object) -> "SimConfig":
        """A copy with ``changes`` applied and validated."""
        return dataclasses.replace(self, **changes)

    @classmethod
    def from_model_preset(cls, name: str, **changes: object) -> "SimConfig":
        """The config of a :data:`MODEL_PRESETS` entry, with ``changes`` applied on top.

        ``SimConfig.from_model_preset("reference-code")`` is the authors' code's model,
        ``SimConfig.from_model_preset("paper")`` equals ``SimConfig()``.
        """
        if name not in MODEL_PRESETS:
            raise ValueError(f"model preset = {name!r} is invalid: expected one of "
                             f"{list(MODEL_PRESETS)}")
        return cls(**{**MODEL_PRESETS[name], **changes})


_INT_FIELDS = ("n_rows", "n_cols", "source_cell", "destination_cell", "hop_limit",
               "n_resource_blocks", "rbs_shared_per_ue", "n_ues", "ue_seed")
_FLOAT_FIELDS = ("cell_radius_m", "altitude_m", "antenna_gain", "frequency_hz", "noise_dbm",
                 "rb_bandwidth_hz", "throughput_threshold_bps", "ue_power_mw", "ue_step_m")


def _as_floats(value: object) -> tuple[float, ...] | None:
    """``value`` as a tuple of floats, or None when it is not a sequence of real numbers."""
    if isinstance(value, (str, bytes)):
        return None
    try:
        items = tuple(value)  # type: ignore[call-overload]
    except TypeError:
        return None
    if not all(isinstance(v, numbers.Real) and not isinstance(v, bool) for v in items):
        return None
    return tuple(float(v) for v in items)
