"""The interactive simulator of section 4.1 in the notebook: watch, fly and compare policies.

The paper's simulator has a GUI that draws the UAV, its power as a circle and its path as
arrows, and that can be switched off for speed. Ours is split in two:

- :class:`~uavirl_edu.widgets.simulator.SimulatorController`, a plain class holding all state
  and logic (:mod:`uavirl_edu.widgets.simulator`). Tests and scripts drive it directly.
- :class:`SimulatorApp`, the ipywidgets view: every callback is a one-line adapter over a
  controller method, and the drawing (:mod:`uavirl_edu.plots`) renders plain matplotlib
  figures to PNG on the Agg canvas (no Qt, no Tk, no ipympl; the kernel's backend is left
  alone).
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from matplotlib.axes import Axes
from matplotlib.figure import Figure

from ..evaluation import methods as registry
from ..sim.config import CHANNELS, MODEL_PRESETS, PRESETS
from ..plots.labels import PANEL_METRICS
from ..plots.flight import draw_flight_figure
from ..plots.training import draw_training_curve
from ..sim.world import MOVE_NAMES
from .playback import figure_png
from .simulator import SimulatorController, policy_names
from .view import WidgetView

__all__ = ["draw_app_figure", "SimulatorApp"]

# -- drawing (:mod:`uavirl_edu.plots` on the controller's state) ---------------------------
def _status(controller: SimulatorController) -> str:
    if controller.terminated:
        return "reached the destination"
    if controller.done:
        return "hop limit used up"
    return "flying"


def draw_app_figure(fig: Figure, controller: SimulatorController) -> list[Axes]:
    """The app's picture (:func:`~uavirl_edu.plots.draw_flight_figure`): the map with the
    episode so far (left) and small running plots of every metric of
    :data:`~uavirl_edu.plots.labels.PANEL_METRICS` (right).
    Clears ``fig`` first; returns the axes."""
    trajectory, config = controller.trajectory, controller.config
    gusts = f", {len(controller.gusts)} gusts (dashed)" if controller.gusts else ""
    title = (f"{registry.LABELS[controller.policy_name]}: step {len(trajectory)}, "
             f"{_status(controller)}\n{config.channel} channel, {config.preset}{gusts}")
    return draw_flight_figure(fig, controller.world, trajectory, controller.metrics(),
                              hop_limit=config.hop_limit, gusts=controller.gusts, title=title,
                              metrics=PANEL_METRICS)


def _live_panel_html(controller: SimulatorController) -> str:
    info = controller.info
    rows = [("policy", registry.LABELS[controller.policy_name]), ("status", _status(controller)),
            ("step", f"{info['hops']} of {controller.config.hop_limit}"),
            ("cell", str(info["cell"])),
            ("power", f"{info['power_mw']:.0f} mW"),
            ("neighbour UEs", str(info["neighbour_ues"]))]
    rows += [(label, f"{info[key] * scale:.3f}")
             for key, (label, scale) in PANEL_METRICS.items()]
    rows.append(("wind gusts", str(len(controller.gusts))))
    cells = "".join(f"<tr><td>{k}</td><td><b>{v}</b></td></tr>" for k, v in rows)
    return f"<table style='font-size:12px'>{cells}</table>"


# -- the ipywidgets view --------------------------------------------------------------------
class SimulatorApp(WidgetView):
    """The simulator in the notebook: ``display(SimulatorApp())``.

    Every widget callback is a one-line adapter over a :class:`SimulatorController` method
    (``app.controller``); the figures are rendered to PNG into ``Image`` widgets, so the app
    needs neither ipympl nor a GUI toolkit. Keyword arguments go to the controller.
    """

    def __init__(self, controller: SimulatorController | None = None, **kwargs: Any) -> None:
        import ipywidgets as W

        kwargs.setdefault("progress", True)
        c = self.controller = controller if controller is not None else \
            SimulatorController(**kwargs)
        cfg = c.config
        self.figure = Figure(figsize=(8.6, 5.4))
        self.training_figure = Figure(figsize=(4.2, 2.6))
        self.training_figure.subplots_adjust(left=0.2, bottom=0.2)
        small = W.Layout(width="auto")
        self.policy = W.Dropdown(options=[(registry.LABELS[name], name) for name in
                                          policy_names()], value=c.policy_name,
                                 description="policy")
        self.channel = W.Dropdown(options=CHANNELS, value=cfg.channel, description="channel")
        self.preset = W.Dropdown(options=sorted(PRESETS), value=cfg.preset,
                                 description="preset")
        self.model = W.Dropdown(options=list(MODEL_PRESETS), value=c.model, description="model")
        self.mobility = W.Checkbox(value=cfg.ue_mobility, description="UEs move")
        self.start_cell = W.IntSlider(value=c.start_cell, min=0, max=cfg.n_cells - 1,
                                      description="start cell")
        self.wind = W.FloatSlider(value=c.wind, min=0.0, max=1.0, step=0.05,
                                  description="wind")
        self.speed = W.FloatSlider(value=c.speed, min=0.5, max=20.0, step=0.5,
                                   description="steps/s")
        self.move = W.ToggleButtons(options=list(MOVE_NAMES), value=MOVE_NAMES[c.human.move],
                                    description="move", style={"button_width": "52px"})
        self.power = W.Dropdown(options=self._power_options(), value=c.human.power_index,
                                description="power")
        self.reset_button = W.Button(description="reset", icon="undo", layout=small)
        self.step_button = W.Button(description="step", icon="step-forward", layout=small)
        self.play_button = W.Button(description="play", icon="play", layout=small)
        self.replay_button = W.Button(description="replay as animation", icon="film",
                                      layout=small)
        self.live_training = W.Checkbox(value=c.live_training, description="live training view")
        self.train_every = W.IntSlider(value=c.train_every, min=10, max=1000, step=10,
                                       description="every N ep.")
        self.map_image = W.Image(format="png")
        self.training_image = W.Image(format="png", layout=W.Layout(width="340px"))
        self.panel = W.HTML()
        self.animation = W.Output()
        self.progress = W.Output()  # tqdm bars of apprenticeship learning while it trains
        self.animation_html = ""  # the last playback shown below the app

        # thin adapters: widget event -> controller method (those that may train a learned
        # policy run inside the progress output, where its tqdm bars appear)
        def training(method: Callable[[Any], None]) -> Callable[[dict], None]:
            def adapter(change: dict) -> None:
                with self.progress:
                    method(change["new"])
            return adapter

        self.policy.observe(training(c.set_policy), names="value")
        self.channel.observe(training(c.set_channel), names="value")
        self.preset.observe(training(c.set_preset), names="value")
        self.model.observe(training(c.set_model), names="value")
        self.mobility.observe(training(c.set_mobility), names="value")
        self.start_cell.observe(lambda ch: c.reset(start_cell=ch["new"]), names="value")
        self.wind.observe(lambda ch: c.set_wind(ch["new"]), names="value")
        self.speed.observe(lambda ch: c.set_speed(ch["new"]), names="value")
        self.move.observe(lambda ch: c.set_human(ch["new"], self.power.value), names="value")
        self.power.observe(lambda ch: c.set_human(self.move.value, ch["new"]), names="value")
        self.live_training.observe(lambda ch: c.set_live_training(ch["new"]), names="value")
        self.train_every.observe(lambda ch: c.set_live_training(c.live_training, ch["new"]),
                                 names="value")
        self.reset_button.on_click(lambda _: c.reset())
        self.step_button.on_click(lambda _: c.step())
        self.play_button.on_click(lambda _: c.play(paced=True))
        self.replay_button.on_click(lambda _: self.show_animation())
        c.on_change.append(lambda _: self.redraw())
        c.on_training.append(lambda _: self.redraw_training())

        self.widget = W.VBox([
            W.HBox([self.policy, self.channel, self.preset, self.model, self.mobility]),
            W.HBox([self.start_cell, self.wind, self.speed]),
            W.HBox([self.move, self.power]),
            W.HBox([self.reset_button, self.step_button, self.play_button, self.replay_button,
                    self.live_training, self.train_every]),
            W.HBox([self.map_image, W.VBox([self.panel, self.training_image])]),
            self.progress,
            self.animation,
        ])
        self.redraw()
        self.redraw_training()

    def redraw(self) -> None:
        """Draw the map, the running plots and the live panel from the controller's state."""
        c = self.controller
        self.move.disabled = self.power.disabled = (
            registry.get(c.policy_name).family != registry.HUMAN)
        if self.power.options != self._power_options():  # another model's powers
            self.power.options = self._power_options()
        draw_app_figure(self.figure, c)
        self.map_image.value = figure_png(self.figure)
        self.panel.value = _live_panel_html(c)

    def _power_options(self) -> tuple[tuple[str, int], ...]:
        return tuple((f"{p:.0f} mW", i) for i, p in enumerate(self.controller.config.powers_mw))

    def redraw_training(self) -> None:
        """Draw the live training view (the returns the last trained learner reported)."""
        c = self.controller
        self.training_figure.clear()
        draw_training_curve(self.training_figure.add_subplot(), c.training_returns,
                            c.train_every, c.training_status, c.training_segments or (0,))
        self.training_image.value = figure_png(self.training_figure)

    def show_animation(self) -> None:
        """Replay the current episode as a JavaScript animation below the app."""
        from IPython.display import HTML, display

        self.animation_html = self.controller.animation_html()
        self.animation.clear_output(wait=True)
        with self.animation:
            display(HTML(self.animation_html))

    def screenshot(self, path: str) -> None:
        """Save the app's picture (map and running plots) as a PNG, atomically."""
        from .._internal.atomic_files import atomic_write

        png = figure_png(self.figure, dpi=100)
        atomic_write(path, lambda handle: handle.write(png))
