"""The model-comparison controller and its widgets (notebook 10)."""

import numpy as np
import pytest

from uavirl_edu.sim.models import reference_code as rc
from uavirl_edu.widgets.model_compare import ModelComparison, ModelComparisonApp, draw_demo_features


def test_defaults_reproduce_the_codes_stored_mu():
    c = ModelComparison()
    assert (c.radio_model, c.feature_model, c.gamma) == ("reference-code", "reference-code",
                                                         0.999)
    assert c.features.shape == (7, 5) and c.names == rc.FEATURE_NAMES
    np.testing.assert_allclose(c.mu, rc.DEMO_MU, atol=1e-5)
    assert "max |mu - stored mu_E| = " in c.summary()


def test_setters_switch_one_model_at_a_time():
    c = ModelComparison()
    code_mu = c.mu
    c.set_radio_model("paper")
    assert (c.radio_model, c.feature_model) == ("paper", "reference-code")
    np.testing.assert_allclose(c.mu[:3], code_mu[:3])  # geometry-only features unchanged
    assert not np.allclose(c.mu[3:], code_mu[3:])
    c.set_feature_model("paper")
    assert c.names[1] == "hops" and c.features.max() <= 1.0
    c.set_gamma(1.0)
    np.testing.assert_allclose(c.mu, c.features.sum(axis=0))


def test_bad_values_raise_naming_them():
    c = ModelComparison()
    with pytest.raises(ValueError, match=r"gamma = 1\.5.*discount"):
        c.set_gamma(1.5)
    with pytest.raises(ValueError, match="SimConfig.radio_model = 'x' is invalid"):
        c.set_radio_model("x")
    assert c.radio_model == "reference-code"  # a failed switch leaves the state as it was


def test_widgets_drive_the_controller():
    app = ModelComparisonApp()
    app.radio.value = "paper"
    app.features.value = "paper"
    app.gamma.value = 0.9
    c = app.comparison
    assert (c.radio_model, c.feature_model, c.gamma) == ("paper", "paper", 0.9)
    assert app.image.value[:4] == b"\x89PNG" and "features paper" in app.text.value


def test_draw_demo_features_draws_one_line_per_feature():
    from matplotlib.figure import Figure

    lines = draw_demo_features(Figure().add_subplot(), ModelComparison())
    assert len(lines) == 5 and len(lines[0].get_xdata()) == 7
