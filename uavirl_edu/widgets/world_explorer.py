"""Chapters 1 and 2 in the notebook: build the world and fly it by hand; explore the channel.

Each tool is a plain controller (all state and logic, driven directly by tests and scripts)
plus a thin ipywidgets view whose callbacks are one-line adapters over controller methods.
Figures are drawn with matplotlib on the Agg canvas and shown as PNG ``Image`` widgets, so
neither ipympl nor a GUI toolkit is needed and the kernel's backend is left alone.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import Any

from matplotlib.figure import Figure

from .._internal.checks import is_integer, is_number
from ..sim.config import CHANNELS, PRESETS, SimConfig
from ..sim.env import UAVEnv, encode_action
from ..plots import draw_path, draw_world, plot_los_probability, plot_path_loss, plot_power_sweep
from ..sim.world import MOVE_NAMES, MOVES, World
from .playback import figure_png
from .view import WidgetView

__all__ = ["WorldExplorer", "WorldExplorerView", "ChannelExplorer", "ChannelExplorerView"]

REFERENCE_SEED, REFERENCE_N_UES = 0, 75
"""The seed and UE count that select the authors' fixed UE layout (``ue_layout="reference"``)."""
POWER_RANGE_MW = (10.0, 400.0)
"""Range of the channel explorer's power slider and throughput curve (the paper: 50-200 mW)."""


class WorldExplorer:
    """Chapter 1: the world of section 2 built from a seed, a UE count and an altitude, and
    the UAV flown one move at a time.

    With seed 0 and 75 UEs on the paper's grid the UEs are the authors' fixed positions; any
    other seed or UE count draws a seeded uneven layout (``ue_layout="random"``). Every change
    of seed, UE count or altitude rebuilds the world and starts a new flight from the source.
    Listeners in :attr:`on_change` are called after every change (the view redraws).
    """

    def __init__(self, config: SimConfig | None = None, power_index: int = 0) -> None:
        self.base_config = config if config is not None else SimConfig()
        self.seed, self.n_ues = self.base_config.ue_seed, self.base_config.n_ues
        self.altitude_m = self.base_config.altitude_m
        self.on_change: list[Callable[[WorldExplorer], None]] = []
        self.power_index = 0
        self._rebuild()
        self.set_power(power_index)

    # -- world --------------------------------------------------------------------------------
    def config_for(self, seed: int, n_ues: int, altitude_m: float) -> SimConfig:
        """The validated config of a seed, UE count and altitude (reference layout when the
        base config uses it and the seed and UE count are the reference's)."""
        reference = (self.base_config.ue_layout == "reference"
                     and (seed, n_ues) == (REFERENCE_SEED, REFERENCE_N_UES))
        return self.base_config.replace(ue_seed=seed, n_ues=n_ues, altitude_m=altitude_m,
                                        ue_layout="reference" if reference else "random")

    def _rebuild(self, seed: int | None = None, n_ues: int | None = None,
                 altitude_m: float | None = None) -> None:
        seed = self.seed if seed is None else seed
        n_ues = self.n_ues if n_ues is None else n_ues
        altitude_m = self.altitude_m if altitude_m is None else altitude_m
        self.config = self.config_for(seed, n_ues, altitude_m)  # raises before any change
        self.seed, self.n_ues, self.altitude_m = seed, n_ues, altitude_m
        self.env = UAVEnv(self.config)
        self.reset()

    @property
    def world(self) -> World:
        return self.env.world

    def set_seed(self, seed: int) -> None:
        """Seed of the UE layout (0 with 75 UEs: the authors' positions)."""
        self._rebuild(seed=seed)

    def set_n_ues(self, n_ues: int) -> None:
        """Number of ground UEs."""
        self._rebuild(n_ues=n_ues)

    def set_altitude(self, altitude_m: float) -> None:
        """UAV altitude H in metres (changes every link of eqs. (1)-(4))."""
        self._rebuild(altitude_m=altitude_m)

    def set_power(self, power_index: int) -> None:
        """Transmit power (index into ``config.powers_mw``) used by the next moves."""
        n = self.config.n_powers
        if not (is_integer(power_index) and 0 <= power_index < n):
            raise ValueError(f"power_index = {power_index!r} is invalid: expected 0..{n - 1}")
        self.power_index = int(power_index)
        self._notify()

    # -- flight -------------------------------------------------------------------------------
    def reset(self) -> None:
        """A new flight from the source cell."""
        _, info = self.env.reset(seed=self.seed)
        self.infos: list[dict[str, Any]] = [info]
        self.rewards: list[float] = []
        self.terminated = self.truncated = False
        self._notify()

    @property
    def done(self) -> bool:
        return self.terminated or self.truncated

    def fly(self, move: int | str) -> bool:
        """One move (index 0..5 or name N, NE, SE, S, SW, NW) at the current power; False,
        and nothing changes, once the flight has ended (reset to fly again)."""
        if isinstance(move, str):
            if move not in MOVES:
                raise ValueError(f"move = {move!r} is invalid: expected one of "
                                 f"{list(MOVE_NAMES)}")
            move = MOVES[move]
        action = encode_action(move, self.power_index, self.config.n_powers)
        if self.done:
            return False
        _, reward, self.terminated, self.truncated, info = self.env.step(action)
        self.infos.append(info)
        self.rewards.append(reward)
        self._notify()
        return True

    @property
    def info(self) -> dict[str, Any]:
        """The environment's info of the current state."""
        return self.infos[-1]

    @property
    def path(self) -> list[int]:
        return list(self.world.uav.path)

    def status(self) -> str:
        """One line: where the UAV is and what its link does there."""
        i = self.info
        end = (" - destination reached" if self.terminated
               else " - hop limit reached" if self.truncated else "")
        return (f"cell {i['cell']}, hop {i['hops']}/{self.config.hop_limit}, "
                f"{i['power_mw']:.0f} mW: throughput {i['throughput_bps'] / 1e6:.2f} Mbit/s, "
                f"interference {i['interference_mw'] * 1e3:.3f} µW on {i['neighbour_ues']} "
                f"neighbour UEs, {i['distance_to_destination']} hops to go{end}")

    def draw(self, fig: Figure) -> None:
        """The map (shade: UEs in neighbour cells) with the flight so far."""
        fig.clear()
        ax = fig.add_subplot()
        draw_world(ax, self.world)
        draw_path(ax, self.world, self.world.uav.path, self.world.uav.powers)
        ax.set_title(f"seed {self.seed}, {self.n_ues} UEs ({self.config.ue_layout} layout), "
                     f"H = {self.altitude_m:.0f} m", fontsize=10)

    def _notify(self) -> None:
        for listener in self.on_change:
            listener(self)


class WorldExplorerView(WidgetView):
    """ipywidgets for :class:`WorldExplorer`: ``display(WorldExplorerView())``.

    Seed, UE count and altitude controls rebuild the world; the power menu sets the power of
    the six move buttons; each move button flies one step.
    """

    def __init__(self, controller: WorldExplorer | None = None) -> None:
        import ipywidgets as W

        c = self.controller = controller if controller is not None else WorldExplorer()
        self.figure = Figure(figsize=(5.6, 5.6))
        self.seed = W.BoundedIntText(value=c.seed, min=0, max=2**31 - 1, description="seed")
        self.n_ues = W.IntSlider(value=c.n_ues, min=0, max=300, description="UEs")
        self.altitude = W.FloatSlider(value=c.altitude_m, min=5.0, max=300.0, step=5.0,
                                      description="altitude (m)")
        self.power = W.Dropdown(options=[(f"{p:.0f} mW", i)
                                         for i, p in enumerate(c.config.powers_mw)],
                                value=c.power_index, description="power")
        self.moves = {name: W.Button(description=name, layout=W.Layout(width="52px"))
                      for name in MOVE_NAMES}
        self.reset_button = W.Button(description="reset", icon="undo")
        self.image = W.Image(format="png")
        self.status = W.HTML()

        self.seed.observe(lambda ch: c.set_seed(ch["new"]), names="value")
        self.n_ues.observe(lambda ch: c.set_n_ues(ch["new"]), names="value")
        self.altitude.observe(lambda ch: c.set_altitude(ch["new"]), names="value")
        self.power.observe(lambda ch: c.set_power(ch["new"]), names="value")
        for name, button in self.moves.items():
            button.on_click(lambda _, name=name: c.fly(name))
        self.reset_button.on_click(lambda _: c.reset())
        c.on_change.append(lambda _: self.redraw())

        m = self.moves  # the six buttons laid out like the compass around the hexagon
        pad = W.Box(layout=W.Layout(width="52px"))
        compass = W.VBox([W.HBox([m["NW"], m["N"], m["NE"]]),
                          W.HBox([m["SW"], m["S"], m["SE"]]), W.HBox([pad, self.reset_button])])
        controls = W.VBox([self.seed, self.n_ues, self.altitude, self.power, compass])
        self.widget = W.VBox([W.HBox([self.image, controls]), self.status])
        self.redraw()

    def redraw(self) -> None:
        self.controller.draw(self.figure)
        self.image.value = figure_png(self.figure)
        self.status.value = self.controller.status()


class ChannelExplorer:
    """Chapter 2: the channel of eqs. (1)-(9) as a function of altitude, power, frequency,
    Al-Hourani preset and channel scenario.

    :attr:`world` is rebuilt at every change with the single power :attr:`power_mw`, so its
    tables hold the SNR, throughput and interference at exactly that power.
    """

    def __init__(self, config: SimConfig | None = None, power_mw: float | None = None) -> None:
        self.base_config = config if config is not None else SimConfig()
        self.on_change: list[Callable[[ChannelExplorer], None]] = []
        self.config = base = self.base_config
        self._set(altitude_m=base.altitude_m, frequency_hz=base.frequency_hz,
                  preset=base.preset, channel=base.channel,
                  powers_mw=(max(base.powers_mw) if power_mw is None else power_mw,))

    def _set(self, **changes: Any) -> None:
        config = self.config.replace(**changes)
        self.config, self.world = config, World(config)  # validated before anything changes
        self._notify()

    altitude_m = property(lambda self: self.config.altitude_m, doc="UAV altitude H (m).")
    power_mw = property(lambda self: self.config.powers_mw[0], doc="UAV power (mW).")
    frequency_hz = property(lambda self: self.config.frequency_hz, doc="Carrier f (Hz).")
    preset = property(lambda self: self.config.preset, doc="Al-Hourani environment.")
    channel = property(lambda self: self.config.channel, doc="'probabilistic' or 'los'.")

    def set_altitude(self, altitude_m: float) -> None:
        self._set(altitude_m=altitude_m)

    def set_power(self, power_mw: float) -> None:
        if not (is_number(power_mw) and math.isfinite(power_mw) and power_mw > 0):
            raise ValueError(f"power_mw = {power_mw!r} is invalid: expected a finite power > 0 mW")
        self._set(powers_mw=(power_mw,))

    def set_frequency(self, frequency_hz: float) -> None:
        self._set(frequency_hz=frequency_hz)

    def set_preset(self, preset: str) -> None:
        self._set(preset=preset)

    def set_channel(self, channel: str) -> None:
        self._set(channel=channel)

    @property
    def neighbour_distance_m(self) -> float:
        """Horizontal distance from a cell centre to a neighbour BS: sqrt(3) R."""
        return math.sqrt(3) * self.config.cell_radius_m

    @property
    def neighbour_elevation_deg(self) -> float:
        """Elevation angle of the UAV seen from a neighbour BS (eq. (3))."""
        return math.degrees(math.atan2(self.altitude_m, self.neighbour_distance_m))

    def summary(self) -> dict[str, float]:
        """The link numbers of a UAV above the source cell at :attr:`power_mw`."""
        t, cell = self.world.tables, self.config.source_cell
        return {"snr_db": float(t.snr_db[cell, 0]),
                "throughput_bps": float(t.throughput_bps[cell, 0]),
                "interference_mw": float(t.interference_mw[cell, 0]),
                "neighbour_elevation_deg": self.neighbour_elevation_deg}

    def draw(self, fig: Figure) -> None:
        """Four panels: eq. (3), eqs. (1)-(4), eq. (6) against power, eq. (7) per cell."""
        fig.clear()
        (los, loss), (rate, cells) = fig.subplots(2, 2)
        plot_los_probability(los, highlight=self.preset, marks_deg=[self.neighbour_elevation_deg])
        los.legend(fontsize=7, loc="lower right")
        los.set_title("LoS probability, eq. (3)", fontsize=9)
        plot_path_loss(loss, self.config, marks_m=[self.neighbour_distance_m])
        loss.legend(fontsize=7, loc="lower right")
        loss.set_title(f"path loss at H = {self.altitude_m:.0f} m, "
                       f"f = {self.frequency_hz / 1e9:.2f} GHz", fontsize=9)
        plot_power_sweep(rate, self.world, self.config.source_cell,
                         power_range_mw=POWER_RANGE_MW)
        rate.set_title("UAV throughput above its BS, eq. (6)", fontsize=9)
        shade = draw_world(cells, self.world, labels=False, show_ues=True,
                           values=self.world.tables.interference_mw[:, 0] * 1e3, cmap="Reds")
        fig.colorbar(shade[0], ax=cells, label="interference (µW)")
        cells.set_title(f"interference per UAV cell at {self.power_mw:.0f} mW, eq. (7)",
                        fontsize=9)
        fig.subplots_adjust(left=0.08, right=0.95, bottom=0.08, top=0.95, hspace=0.35,
                            wspace=0.3)  # fixed: tight_layout doubles the redraw time

    def _notify(self) -> None:
        for listener in self.on_change:
            listener(self)


class ChannelExplorerView(WidgetView):
    """ipywidgets for :class:`ChannelExplorer`: ``display(ChannelExplorerView())``."""

    def __init__(self, controller: ChannelExplorer | None = None) -> None:
        import ipywidgets as W

        c = self.controller = controller if controller is not None else ChannelExplorer()
        self.figure = Figure(figsize=(10, 7.5))
        self.altitude = W.FloatSlider(value=c.altitude_m, min=5.0, max=300.0, step=5.0,
                                      description="altitude (m)")
        self.power = W.FloatSlider(value=c.power_mw, min=POWER_RANGE_MW[0],
                                   max=POWER_RANGE_MW[1], step=10.0, description="power (mW)")
        self.frequency = W.FloatSlider(value=c.frequency_hz / 1e9, min=0.7, max=6.0, step=0.1,
                                       description="f (GHz)")
        self.preset = W.Dropdown(options=list(PRESETS), value=c.preset, description="preset")
        self.channel = W.ToggleButtons(options=list(CHANNELS), value=c.channel,
                                       description="channel")
        self.image = W.Image(format="png")
        self.status = W.HTML()

        self.altitude.observe(lambda ch: c.set_altitude(ch["new"]), names="value")
        self.power.observe(lambda ch: c.set_power(ch["new"]), names="value")
        self.frequency.observe(lambda ch: c.set_frequency(ch["new"] * 1e9), names="value")
        self.preset.observe(lambda ch: c.set_preset(ch["new"]), names="value")
        self.channel.observe(lambda ch: c.set_channel(ch["new"]), names="value")
        c.on_change.append(lambda _: self.redraw())

        controls = W.HBox([W.VBox([self.altitude, self.power, self.frequency]),
                           W.VBox([self.preset, self.channel])])
        self.widget = W.VBox([controls, self.status, self.image])
        self.redraw()

    def redraw(self) -> None:
        self.controller.draw(self.figure)
        self.image.value = figure_png(self.figure)
        s = self.controller.summary()
        self.status.value = (f"UAV above the source BS: SNR per RB {s['snr_db']:.1f} dB, "
                             f"throughput {s['throughput_bps'] / 1e6:.2f} Mbit/s, interference "
                             f"{s['interference_mw'] * 1e3:.3f} µW; neighbour BSs see it at "
                             f"{s['neighbour_elevation_deg']:.0f}°")
