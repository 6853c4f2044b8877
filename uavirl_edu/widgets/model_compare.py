"""Switch between the paper's model and the authors' code's, one difference at a time.

:class:`ModelComparison` is the plain controller: it holds the radio model, the feature model
and the discount of the feature expectation, flies the authors' stored demonstration
(:data:`~uavirl_edu.sim.models.reference_code.DEMO_CELLS`) in that world and gives its features and
mu. :class:`ModelComparisonApp` is the ipywidgets view; each callback is a one-line adapter.
The code's power set is used throughout, so that the demonstration's 150 mW exists.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from matplotlib.axes import Axes
from matplotlib.figure import Figure
from numpy.typing import NDArray

from .._internal.checks import is_number
from ..sim.models import reference_code as rc
from ..sim.trajectories import fly_authors_demonstration
from ..sim.config import FEATURE_MODELS, RADIO_MODELS, SimConfig
from ..sim.env import UAVEnv
from ..irl.apprenticeship import feature_expectation
from ..plots.features import plot_features_along
from .playback import figure_png
from .view import WidgetView

__all__ = ["ModelComparison", "draw_demo_features", "ModelComparisonApp"]


class ModelComparison:
    """The demonstration's features and feature expectation under a chosen model.

    Defaults: the code's radio and feature models and its discount 0.999, which reproduce the
    stored ``mu_E`` (:data:`~uavirl_edu.sim.models.reference_code.DEMO_MU`).
    """

    def __init__(self, radio_model: str = "reference-code",
                 feature_model: str = "reference-code",
                 gamma: float = rc.FEATURE_GAMMA) -> None:
        self.radio_model, self.feature_model, self.gamma = "", "", 1.0
        self.set_gamma(gamma)
        self._set(radio_model=radio_model, feature_model=feature_model)

    def _set(self, **models: str) -> None:
        config = SimConfig(powers_mw=rc.POWERS_MW,
                           radio_model=models.get("radio_model", self.radio_model),
                           feature_model=models.get("feature_model", self.feature_model))
        self.env = UAVEnv(config)
        self.radio_model, self.feature_model = config.radio_model, config.feature_model
        self.trajectory = fly_authors_demonstration(self.env)

    def set_radio_model(self, name: str) -> None:
        """One of :data:`~uavirl_edu.sim.config.RADIO_MODELS`."""
        self._set(radio_model=name)

    def set_feature_model(self, name: str) -> None:
        """One of :data:`~uavirl_edu.sim.config.FEATURE_MODELS`."""
        self._set(feature_model=name)

    def set_gamma(self, gamma: float) -> None:
        """The discount of the feature expectation, in (0, 1]."""
        if not (is_number(gamma) and 0.0 < gamma <= 1.0):
            raise ValueError(f"gamma = {gamma!r} is invalid: expected a discount in (0, 1]")
        self.gamma = float(gamma)

    @property
    def names(self) -> tuple[str, ...]:
        return self.env.feature_names

    @property
    def features(self) -> NDArray[np.float64]:
        """phi of the 7 states the demonstration reaches, ``(7, 5)``."""
        return self.trajectory.obs[1:]

    @property
    def mu(self) -> NDArray[np.float64]:
        """Eq. (15) of the demonstration with :attr:`gamma`."""
        return feature_expectation([self.trajectory], self.gamma, form="reached")  # as DEMO_MU

    def summary(self) -> str:
        """One line: the models, mu, and how far it is from the code's stored mu_E."""
        gap = np.abs(self.mu - np.asarray(rc.DEMO_MU)).max()
        return (f"radio {self.radio_model}, features {self.feature_model}, gamma "
                f"{self.gamma:g}: mu = {np.round(self.mu, 6).tolist()}, "
                f"max |mu - stored mu_E| = {gap:.2g}")


def draw_demo_features(ax: Axes, comparison: ModelComparison) -> list:
    """One line per feature along the demonstration (step t = state reached after move t;
    :func:`~uavirl_edu.plots.plot_features_along`), titled with the models."""
    lines = plot_features_along(ax, comparison.features, comparison.names, rc.DEMO_CELLS[1:])
    ax.set_title(f"radio: {comparison.radio_model}, features: {comparison.feature_model}",
                 fontsize=9)
    return lines


class ModelComparisonApp(WidgetView):
    """``display(ModelComparisonApp())``: two model menus, a discount slider, the features."""

    def __init__(self, comparison: ModelComparison | None = None) -> None:
        import ipywidgets as W

        c = self.comparison = comparison if comparison is not None else ModelComparison()
        self.figure = Figure(figsize=(6.4, 3.2))
        self.radio = W.Dropdown(options=RADIO_MODELS, value=c.radio_model,
                                description="radio")
        self.features = W.Dropdown(options=FEATURE_MODELS, value=c.feature_model,
                                   description="features")
        self.gamma = W.FloatSlider(value=c.gamma, min=0.5, max=1.0, step=0.001,
                                   readout_format=".3f", description="gamma")
        self.image = W.Image(format="png")
        self.text = W.HTML()
        self.radio.observe(lambda ch: self._then_redraw(c.set_radio_model, ch), names="value")
        self.features.observe(lambda ch: self._then_redraw(c.set_feature_model, ch),
                              names="value")
        self.gamma.observe(lambda ch: self._then_redraw(c.set_gamma, ch), names="value")
        self.widget = W.VBox([W.HBox([self.radio, self.features, self.gamma]), self.image,
                              self.text])
        self.redraw()

    def _then_redraw(self, setter: Any, change: dict) -> None:
        setter(change["new"])
        self.redraw()

    def redraw(self) -> None:
        self.figure.clear()
        draw_demo_features(self.figure.add_subplot(), self.comparison)
        self.figure.tight_layout()
        self.image.value = figure_png(self.figure)
        self.text.value = f"<code>{self.comparison.summary()}</code>"

