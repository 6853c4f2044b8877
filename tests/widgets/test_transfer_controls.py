"""widgets.transfer_controls: chapter 13's unseen world and its live rerun, the controller
driven directly and through its widgets."""

import pytest
from matplotlib.figure import Figure

from uavirl_edu.evaluation.budgets import Budget
from uavirl_edu.evaluation.transfer import TransferConfig, fly_world, train_in_paper_world
from uavirl_edu.sim.world_families import unseen_worlds
from uavirl_edu.widgets.transfer_controls import (MAX_LIVE_WORLDS, TransferRerunView,
                                                  TransferWorlds, TransferWorldsView)

CONFIG = TransferConfig.fast(n_worlds=4, seeds=(0, 1), budget=Budget(
    dqn_episodes=20, qlearning_episodes=20, maxent_iterations=30, bc_demonstrations=20))


@pytest.fixture(scope="module")
def rewards():
    return train_in_paper_world(CONFIG)


def test_the_chosen_world_is_the_familys_world_flown_by_every_method(rewards):
    worlds = TransferWorlds(rewards, CONFIG, family="grid_7x7", index=2, seed=1)
    world = unseen_worlds("grid_7x7", 3, CONFIG.world_seed)[2]
    assert worlds.world() == world
    assert worlds.record() == fly_world("grid_7x7", 2, world, rewards, worlds.config, False)
    labels = [label for label, _, _ in worlds.rows()]
    assert labels[0] == "the new world's expert" and len(labels) == 6  # one flight per method
    assert worlds.rows()[0][1] == 0.0
    assert "<table>" in worlds.table_html()
    fig = Figure()
    worlds.draw(fig)
    assert len(fig.axes) == 1 and "grid_7x7 world 2, run 1" in fig.axes[0].get_title()


def test_the_learners_train_only_when_asked(rewards):
    worlds = TransferWorlds(rewards, CONFIG, family="ue_layouts")
    assert "irl_dqn_markov" not in {f.method for f in worlds.record().flights}
    worlds.set_learners(True)
    assert {"irl_dqn_markov", "maxent_qlearning_markov"} <= {f.method for f in
                                                             worlds.record().flights}


@pytest.mark.parametrize("setter, value, message", [
    ("set_family", "moon", r"family = 'moon' is invalid: expected one of \['ue_layouts'"),
    ("set_index", 4, r"index = 4 is invalid: expected a world 0..3"),
    ("set_seed", 7, r"seed = 7 is invalid: expected one of the paper world's runs \[0, 1\]"),
    ("set_learners", 1, r"learners = 1 is invalid: expected True or False"),
])
def test_a_bad_knob_is_named(rewards, setter, value, message):
    worlds = TransferWorlds(rewards, CONFIG)
    with pytest.raises(ValueError, match=message):
        getattr(worlds, setter)(value)


def test_the_view_drives_the_controller_and_shows_an_error_instead_of_raising(rewards):
    view = TransferWorldsView(TransferWorlds(rewards, CONFIG))
    first = bytes(view.image.value)
    view.family.value = "endpoints"
    view.index.value = 3
    view.seed.value = 1
    assert (view.controls.family, view.controls.index, view.controls.seed) == ("endpoints", 3, 1)
    assert bytes(view.image.value) != first and view.message.value == ""
    assert view.controls.rows()[0][0] in view.table.value
    bundle = view._repr_mimebundle_()
    assert "image/png" in bundle


def test_the_rerun_flies_the_familys_first_worlds(rewards):
    worlds = TransferWorlds(rewards, CONFIG, family="endpoints")
    rerun = TransferRerunView(worlds, n_worlds=1)
    assert len(rerun.result.worlds) == 1 and bytes(rerun.image.value)  # flown at once
    rerun.n_worlds.value = 2
    rerun.run.click()
    assert [(w.family, w.index) for w in rerun.result.worlds] == [("endpoints", 0),
                                                                 ("endpoints", 1)]
    assert rerun.result.worlds[0] == worlds.record()  # world 0, as the map shows it
    assert "IRL + exact planner" in rerun.table.value
    with pytest.raises(ValueError, match=rf"n_worlds = {MAX_LIVE_WORLDS + 1} is invalid"):
        worlds.rerun(MAX_LIVE_WORLDS + 1)
