"""plots.features: the features of eq. (11) as bars and along a flight."""

import numpy as np
import pytest
from matplotlib.figure import Figure

from uavirl_edu.plots import feature_bars, plot_features_along


@pytest.fixture
def ax():
    return Figure().add_subplot()


def test_feature_bars(ax):
    phi = np.array([0.1, 0.5, 0.0, 1.0, 0.3])
    bars = feature_bars(ax, phi, ["a", "b", "c", "d", "e"])
    assert [b.get_height() for b in bars] == list(phi)
    assert ax.get_ylim() == (0.0, 1.0)


def test_plot_features_along_one_line_per_feature_ticked_by_cell(ax):
    phi = np.linspace(0, 1, 15).reshape(3, 5)
    names = ["a", "b", "c", "d", "e"]
    lines = plot_features_along(ax, phi, names, [6, 11, 12])
    assert [line.get_label() for line in lines] == names
    np.testing.assert_array_equal(lines[2].get_ydata(), phi[:, 2])
    np.testing.assert_array_equal(lines[0].get_xdata(), [1, 2, 3])
    assert [t.get_text() for t in ax.get_xticklabels()] == ["1\ncell 6", "2\ncell 11",
                                                             "3\ncell 12"]
    assert ax.get_legend() is not None and ax.get_ylabel() == "phi"
