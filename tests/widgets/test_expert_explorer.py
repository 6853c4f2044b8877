"""The expert explorer: its controller, and the view driven by setting slider values."""

from __future__ import annotations

import pytest

from uavirl_edu import DEFAULT_EXPERT_WEIGHTS, OptimalExpert
from uavirl_edu.widgets.expert_explorer import ExpertExplorer, ExpertExplorerView


def test_controller_refits_on_every_change(env):
    explorer = ExpertExplorer(env)
    assert explorer.plan == OptimalExpert().fit(env).plan()
    assert explorer.params["weights"] == tuple(DEFAULT_EXPERT_WEIGHTS)
    seen = []
    explorer.on_change.append(lambda e: seen.append(len(e.plan)))
    explorer.set_weight("hops", -0.2)  # a costlier hop: no detour
    assert explorer.params["weights"][1] == -0.2 and len(explorer.plan) == 6
    paper = explorer.set(objective="paper")
    assert paper == OptimalExpert(objective="paper").fit(env).plan()
    assert seen == [6, 6]
    summary = explorer.summary()
    assert summary["cost_13"] == pytest.approx(paper.value)
    assert summary["reaches_destination"] and summary["moves"] == len(paper)


def test_controller_rejects_bad_values_and_keeps_its_state(env):
    explorer = ExpertExplorer(env, objective="paper")
    before = explorer.plan
    with pytest.raises(ValueError, match=r"beta = .* and delta = .*beta \+ delta > 0"):
        explorer.set(beta=0.0)
    with pytest.raises(ValueError, match="unknown parameters \\['speed'\\]"):
        explorer.set(speed=1)
    with pytest.raises(ValueError, match="feature = 'height' is invalid"):
        explorer.set_weight("height", 1.0)
    assert explorer.plan == before and explorer.params["beta"] == 1.0


def test_view_sliders_drive_the_controller(env):
    view = ExpertExplorerView(ExpertExplorer(env))
    e = view.explorer
    view.weights["hops"].value = -0.2
    assert e.params["weights"][1] == -0.2 and len(e.plan) == 6
    view.objective.value = "paper"
    assert e.params["objective"] == "paper" and view.weights["hops"].disabled
    assert not view.alpha.disabled
    view.alpha.value = 1e4
    assert e.params["alpha"] == pytest.approx(1e4)
    assert e.plan == OptimalExpert(objective="paper", alpha=e.params["alpha"]).fit(env).plan()
    view.beta.value = 0.0  # with delta = 0: refused, shown, nothing changes
    assert "beta + delta > 0" in view.panel.value and e.params["beta"] == 1.0
