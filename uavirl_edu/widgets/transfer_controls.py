"""Chapter 13 in the notebook: the paper world's rewards flown in a world they never saw.

:class:`TransferWorlds` is the plain controller: it holds the rewards and trees recovered in
the paper's world (:func:`~uavirl_edu.evaluation.transfer.train_in_paper_world`), a family,
a world of it and a seed; it flies every method there
(:func:`~uavirl_edu.evaluation.transfer.fly_world`, the trained learners only when asked) and
draws the flights on the map with the gap of each, and reruns the first few worlds of the
family live (:func:`~uavirl_edu.evaluation.transfer.run_transfer`). :class:`TransferWorldsView`
is the thin ipywidgets adapter.
"""

from __future__ import annotations

from typing import Any

from matplotlib.figure import Figure

from .._internal.checks import is_integer
from ..evaluation.transfer import (PaperWorldRewards, TransferConfig, TransferResult,
                                   fly_world, run_transfer)
from ..evaluation.transfer_records import TRANSFER_LABELS, WorldRecord
from ..plots.transfer import plot_transfer_flights, plot_transfer_gaps
from ..sim.world import World
from ..sim.world_families import FAMILIES, unseen_worlds
from .playback import figure_png
from .view import RedrawnView, WidgetView

__all__ = ["TransferWorlds", "TransferWorldsView", "TransferRerunView",
           "rerun_table_html", "MAX_LIVE_WORLDS"]

MAX_LIVE_WORLDS = 40
"""The most worlds :meth:`TransferWorlds.rerun` flies (live, in the notebook)."""


class TransferWorlds:
    """One unseen world of ``family`` (world ``index``, of ``config.n_worlds``), flown by every
    method with the rewards of run ``seed``; ``learners``: also train the DQN and Q-learning
    there (seconds per world at ``config``'s budget)."""

    def __init__(self, rewards: PaperWorldRewards, config: TransferConfig | None = None, *,
                 family: str = FAMILIES[0], index: int = 0, seed: int | None = None,
                 learners: bool = False) -> None:
        self.rewards = rewards
        self.config = (config or TransferConfig.fast()).replace(seeds=rewards.seeds, n_jobs=1)
        self.family, self.index = FAMILIES[0], 0
        self.seed = rewards.seeds[0]
        self.learners = False
        self.set_family(family)
        self.set_index(index)
        self.set_seed(rewards.seeds[0] if seed is None else seed)
        self.set_learners(learners)
        self._flown: dict[tuple[str, int, bool], WorldRecord] = {}

    # -- the knobs ---------------------------------------------------------------------------
    def set_family(self, family: str) -> None:
        if family not in FAMILIES:
            raise ValueError(f"family = {family!r} is invalid: expected one of {list(FAMILIES)}")
        self.family = family

    def set_index(self, index: int) -> None:
        if not (is_integer(index) and 0 <= index < self.config.n_worlds):
            raise ValueError(f"index = {index!r} is invalid: expected a world 0.."
                             f"{self.config.n_worlds - 1}")
        self.index = int(index)

    def set_seed(self, seed: int) -> None:
        if seed not in self.rewards.seeds:
            raise ValueError(f"seed = {seed!r} is invalid: expected one of the paper world's "
                             f"runs {list(self.rewards.seeds)}")
        self.seed = int(seed)

    def set_learners(self, learners: bool) -> None:
        if not isinstance(learners, bool):
            raise ValueError(f"learners = {learners!r} is invalid: expected True or False")
        self.learners = learners

    # -- what it shows -----------------------------------------------------------------------
    def world(self) -> Any:
        """The :class:`~uavirl_edu.sim.config.SimConfig` of the chosen world."""
        return unseen_worlds(self.family, self.index + 1, self.config.world_seed)[self.index]

    def record(self) -> WorldRecord:
        """Every method's flights in the chosen world (flown once, then remembered)."""
        key = (self.family, self.index, self.learners)
        if key not in self._flown:
            self._flown[key] = fly_world(self.family, self.index, self.world(), self.rewards,
                                         self.config, self.learners)
        return self._flown[key]

    def rows(self) -> list[tuple[str, float, bool]]:
        """(label, gap, arrived) of each method's flight with the chosen seed."""
        return [(TRANSFER_LABELS[f.method], f.gap, f.arrived) for f in self.record().flights
                if f.seed is None or f.seed == self.seed]

    def table_html(self) -> str:
        cells = "".join(f"<tr><td>{label}</td><td>{gap:.3f}</td><td>{'yes' if arrived else 'no'}"
                        "</td></tr>" for label, gap, arrived in self.rows())
        return ("<table><tr><th>method</th><th>gap</th><th>arrives</th></tr>" + cells
                + "</table>")

    def draw(self, fig: Figure) -> None:
        """The chosen world's map with every method's flight of the chosen seed."""
        fig.clear()
        ax = fig.subplots()
        record = self.record()
        plot_transfer_flights(ax, World(record.config), record, seed=self.seed)
        handles, labels = ax.get_legend_handles_labels()
        fig.legend(handles, labels, loc="outside lower center", ncol=2, fontsize=7)

    def rerun(self, n_worlds: int) -> TransferResult:
        """The chosen family's first ``n_worlds`` worlds flown live (no learners), in this
        process."""
        if not (is_integer(n_worlds) and 1 <= n_worlds <= MAX_LIVE_WORLDS):
            raise ValueError(f"n_worlds = {n_worlds!r} is invalid: expected an integer in "
                             f"1..{MAX_LIVE_WORLDS}")
        config = self.config.replace(families=(self.family,), n_worlds=int(n_worlds),
                                     n_learner_worlds=0)
        return run_transfer(config, rewards=self.rewards)


def rerun_table_html(result: TransferResult) -> str:
    """Each method's median gap and arrivals where the world's expert arrives, over the
    worlds and seeds of ``result`` (an HTML table)."""
    from ..reproduce.transfer_report import transfer_summary

    rows = []
    for family, entry in transfer_summary(result)["families"].items():
        for method, scores in entry["methods"].items():
            where = scores["arrives_where_expert_does"]
            rows.append(f"<tr><td>{family}</td><td>{TRANSFER_LABELS[method]}</td>"
                        f"<td>{scores['gap']['median']:.3f}</td>"
                        f"<td>{where['k']}/{where['n']}</td></tr>")
    return ("<table><tr><th>family</th><th>method</th><th>median gap</th><th>arrives where "
            "the expert does</th></tr>" + "".join(rows) + "</table>")


class TransferRerunView(WidgetView):
    """``display(TransferRerunView(controls))``: how many of the chosen family's worlds to
    fly again, a button that flies them (no learners), their gaps per method and their
    table; the first ``n_worlds`` are flown at once."""

    def __init__(self, controls: TransferWorlds, n_worlds: int = 5) -> None:
        import ipywidgets as W

        self.controls = controls
        self.figure = Figure(figsize=(6.5, 3.2), layout="constrained")
        self.n_worlds = W.IntSlider(value=n_worlds, min=1, max=MAX_LIVE_WORLDS,
                                    description="worlds")
        self.run = W.Button(description="fly them", tooltip="the chosen family's first worlds, "
                            "every method but the learners")
        self.image = W.Image(format="png")
        self.table = W.HTML()
        self.result: TransferResult | None = None
        self.run.on_click(lambda _: self.fly())
        self.widget = W.VBox([W.HBox([self.n_worlds, self.run]), self.image, self.table])
        self.fly()

    def fly(self) -> None:
        self.result = result = self.controls.rerun(self.n_worlds.value)
        self.figure.clear()
        plot_transfer_gaps(self.figure.subplots(),
                           {m: [f.gap for w in result.worlds for f in w.of(m)]
                            for m in TRANSFER_LABELS},
                           f"{self.controls.family}: {len(result.worlds)} worlds, live")
        self.image.value = figure_png(self.figure)
        self.table.value = rerun_table_html(result)


class TransferWorldsView(RedrawnView):
    """``display(TransferWorldsView(TransferWorlds(rewards)))``: the family, the world, the
    seed and the learners, the map with every flight and its table."""

    def __init__(self, controls: TransferWorlds) -> None:
        import ipywidgets as W

        c = self.controls = controls
        self.figure = Figure(figsize=(7.0, 7.6), layout="constrained")
        self.family = W.Dropdown(options=FAMILIES, value=c.family, description="family")
        self.index = W.IntSlider(value=c.index, min=0, max=c.config.n_worlds - 1,
                                 description="world")
        self.seed = W.Dropdown(options=c.rewards.seeds, value=c.seed, description="run")
        self.learners = W.Checkbox(value=c.learners, description="train the learners there")
        self.image = W.Image(format="png")
        self.table = W.HTML()
        self.message = W.HTML()
        for widget, setter in ((self.family, c.set_family), (self.index, c.set_index),
                               (self.seed, c.set_seed), (self.learners, c.set_learners)):
            widget.observe(lambda change, setter=setter: self._then_redraw(setter, change),
                           names="value")
        self.widget = W.VBox([W.HBox([W.VBox([self.family, self.index]),
                                      W.VBox([self.seed, self.learners])]),
                              self.message, W.HBox([self.image, self.table])])
        self.redraw()

