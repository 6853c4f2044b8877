"""plots.channel: the curves of eqs. (1)-(6), each drawn onto the given ax."""

import numpy as np
import pytest
from matplotlib.figure import Figure

from uavirl_edu import PRESETS, SimConfig
from uavirl_edu.plots import plot_los_probability, plot_path_loss, plot_power_sweep


@pytest.fixture
def ax():
    return Figure().add_subplot()


def test_plot_los_probability_one_curve_per_preset(ax):
    lines = plot_los_probability(ax, highlight="urban", marks_deg=[45.0])
    assert len(lines) == len(PRESETS) + 1
    assert [line.get_label() for line in lines[:4]] == [n.replace("_", " ") for n in PRESETS]
    widths = {line.get_label(): line.get_linewidth() for line in lines[:4]}
    assert widths["urban"] > widths["suburban"]
    for line in lines[:4]:
        y = line.get_ydata()
        assert np.all(np.diff(y) >= 0) and 0 <= y.min() and y.max() <= 1


def test_plot_path_loss_orders_los_mix_nlos(ax):
    los, nlos, mix, mark = plot_path_loss(ax, SimConfig(), marks_m=[17.3])
    assert np.all(los.get_ydata() <= mix.get_ydata())
    assert np.all(mix.get_ydata() <= nlos.get_ydata())
    assert np.all(np.diff(mix.get_ydata()) > 0)


def test_plot_power_sweep(ax, world):
    line, dots = plot_power_sweep(ax, world, cell=6)
    assert np.all(np.diff(line.get_ydata()) > 0)
    np.testing.assert_allclose(dots.get_offsets()[:, 1], world.tables.throughput_bps[6] / 1e6)
    line, dots = plot_power_sweep(ax, world, quantity="snr", power_range_mw=(1.0, 10.0))
    assert line.get_xdata()[0] == 1.0 and line.get_xdata()[-1] == 10.0
    np.testing.assert_allclose(dots.get_offsets()[:, 1], world.tables.snr_db[0])
    with pytest.raises(ValueError, match="quantity = 'rate' is invalid"):
        plot_power_sweep(ax, world, quantity="rate")
