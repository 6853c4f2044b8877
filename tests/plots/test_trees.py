"""plots.trees: behavioural cloning's accuracy against the tree depth, and the tree."""

import numpy as np
import pytest
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from uavirl_edu.bc import BehavioralCloning
from uavirl_edu.plots import action_label, draw_tree, plot_accuracy_by_depth


@pytest.fixture
def ax():
    return Figure().add_subplot()


def test_action_label_names_the_move_and_the_power():
    assert action_label(6 * 2 + 1, (50.0, 100.0, 200.0)) == "NE 200"


def test_plot_accuracy_by_depth_marks_the_current_depth(ax):
    curve, mark = plot_accuracy_by_depth(ax, [1, 2, None], [0.5, 0.75, 1.0], current=2)
    np.testing.assert_allclose(curve.get_ydata(), [50, 75, 100])
    assert mark.get_xdata()[0] == 1 and mark.get_markersize() == 12
    assert [t.get_text() for t in ax.get_xticklabels()] == ["1", "2", "none"]
    assert len(plot_accuracy_by_depth(Figure().add_subplot(), [1, 2], [0.5, 0.6])) == 1


def test_draw_tree_names_the_classes_by_move_and_power(expert_demos, env):
    fig = Figure()
    FigureCanvasAgg(fig)
    model = BehavioralCloning(max_depth=2, random_state=0).fit(expert_demos * 4)
    boxes = draw_tree(fig.add_subplot(), model, env.config.powers_mw)
    texts = " ".join(box.get_text() for box in boxes)
    assert len(boxes) >= 1 and "class = " in texts
    assert any(action_label(a, env.config.powers_mw) in texts for a in model.tree_.classes_)
