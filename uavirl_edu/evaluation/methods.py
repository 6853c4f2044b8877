"""The registry of methods: every way to fly that the package trains, flies and compares.

One :class:`Method` per way to fly holds its name, its label and colour, its family (how it
is trained), how to build its learner or policy, and which episode budget its learner trains
with. The experiment of section 4 (:mod:`uavirl_edu.evaluation`), the report and figures
(:mod:`uavirl_edu.reproduce`), the simulator app and the IRL controls
(:mod:`uavirl_edu.widgets`) all read it, so a new learner is one module and one
:func:`register` call::

    register(Method("irl_mine", "IRL + my learner", "tab:olive", APPRENTICESHIP,
                    build=lambda episodes, gamma, random_state: MyLearner(...),
                    budget="qlearning"))

The families:

- ``"reference"``: the exact optimum (:class:`~uavirl_edu.expert.OptimalExpert`), flown
  beside every method as the yardstick;
- ``"apprenticeship"``: Algorithm 1 (sections 3.1-3.2) with the method's learner as its RL
  step (the paper's are Algorithms 2 and 3; the exact planner is ours), trained on the
  expert's demonstration;
- ``"maxent"``: the reward of maximum causal entropy IRL (:mod:`uavirl_edu.irl.maxent`), beyond
  the paper, learned or planned by the method's learner;
- ``"cloning"``: behavioural cloning (section 3.5) on windy expert demonstrations;
- ``"baseline"``: a policy that needs no training (the shortest path, random);
- ``"human"``: the app's pilot, never flown by the experiment.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator, Mapping
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from .budgets import Budget

__all__ = ["Method", "FAMILIES", "REFERENCE", "APPRENTICESHIP", "MAXENT", "CLONING",
           "BASELINE", "HUMAN", "BUDGET_KEYS", "register", "unregister", "get",
           "names", "LABELS", "COLOURS"]

REFERENCE, APPRENTICESHIP, MAXENT, CLONING, BASELINE, HUMAN = (
    "reference", "apprenticeship", "maxent", "cloning", "baseline", "human")
FAMILIES = (REFERENCE, APPRENTICESHIP, MAXENT, CLONING, BASELINE, HUMAN)
"""How a method is trained (see the module's docstring)."""

BUDGET_KEYS = ("qlearning", "dqn")
"""The learners whose training episodes a :class:`~uavirl_edu.evaluation.budgets.Budget`
holds: ``qlearning_episodes`` and ``dqn_episodes``."""

_LEARNER_FAMILIES = (APPRENTICESHIP, MAXENT)


@dataclass(frozen=True)
class Method:
    """One way to fly.

    ``build``: for the learner families (``"apprenticeship"``, ``"maxent"``), a function
    ``build(episodes, gamma, random_state)`` returning an unfitted
    :class:`~uavirl_edu.sim.policies.Learner`; for ``"baseline"``, ``build(env, random_state)``
    returning a :class:`~uavirl_edu.sim.policies.Policy`; None for the others, which the
    experiment and the app build themselves. ``budget``: one of :data:`BUDGET_KEYS`, the
    episodes the learner trains per fit (None: it trains no episodes, like the exact planner).
    ``reward`` and ``executor`` describe, for the learner families, where the reward comes
    from and who flies it (the comparison after the gust). ``optional``: flown by the
    experiment only when asked for (``ExperimentConfig.paper_methods``); ``in_app``: offered
    by the simulator app's policy menu.
    """

    name: str
    label: str
    colour: str
    family: str
    build: Callable[..., Any] | None = None
    budget: str | None = None
    reward: str = ""
    executor: str = ""
    optional: bool = False
    in_app: bool = True

    def __post_init__(self) -> None:
        if not (isinstance(self.name, str) and self.name.isidentifier()):
            raise ValueError(f"Method.name = {self.name!r} is invalid: expected a Python "
                             "identifier such as 'irl_mine'")
        if self.family not in FAMILIES:
            raise ValueError(f"Method.family = {self.family!r} is invalid: expected one of "
                             f"{list(FAMILIES)}")
        if self.budget is not None and self.budget not in BUDGET_KEYS:
            raise ValueError(f"Method.budget = {self.budget!r} is invalid: expected None or "
                             f"one of {list(BUDGET_KEYS)}")
        needs_build = self.family in (*_LEARNER_FAMILIES, BASELINE)
        if needs_build and not callable(self.build):
            raise ValueError(f"Method.build = {self.build!r} is invalid: a {self.family!r} "
                             "method needs a callable that builds its learner or policy")
        if self.optional and self.family != APPRENTICESHIP:
            raise ValueError(f"Method.optional = True is invalid for family {self.family!r}: "
                             "only apprenticeship learners are optional")

    @property
    def is_learner(self) -> bool:
        """True for the families whose ``build`` makes a learner trained on a reward."""
        return self.family in _LEARNER_FAMILIES

    @property
    def in_experiment(self) -> bool:
        """True when the experiment flies it by default."""
        return self.family != HUMAN and not self.optional

    def make_learner(self, budget: Budget, gamma: float = 0.99,
                     random_state: int | None = None) -> Any:
        """The unfitted learner at ``budget``."""
        if not self.is_learner:
            raise ValueError(f"method = {self.name!r} is invalid here: expected a learner of "
                             f"family {list(_LEARNER_FAMILIES)}, got family {self.family!r}")
        return self.build(self.episodes(budget), gamma, random_state)

    def episodes(self, budget: Budget) -> int:
        """Training episodes per fit at ``budget`` (0 when it trains none)."""
        if self.budget == "qlearning":
            return budget.qlearning_episodes
        if self.budget == "dqn":
            return budget.dqn_episodes
        return 0


_REGISTRY: dict[str, Method] = {}


def register(method: Method, *, replace: bool = False) -> Method:
    """Add ``method`` to the registry (after the methods already there) and return it;
    ``replace=True`` overwrites a method of the same name in place."""
    if not isinstance(method, Method):
        raise ValueError(f"method = {method!r} is invalid: expected a Method")
    if method.name in _REGISTRY and not replace:
        raise ValueError(f"method = {method.name!r} is invalid: already registered (pass "
                         "replace=True to overwrite it)")
    _REGISTRY[method.name] = method
    return method


def unregister(name: str) -> Method:
    """Remove the method ``name`` and return it."""
    method = get(name)
    del _REGISTRY[name]
    return method


def get(name: str) -> Method:
    """The registered method ``name``."""
    if name not in _REGISTRY:
        raise ValueError(f"method = {name!r} is invalid: expected one of {list(_REGISTRY)}")
    return _REGISTRY[name]


def names(family: str | tuple[str, ...] | None = None, *, experiment: bool | None = None,
          optional: bool | None = None, app: bool | None = None) -> tuple[str, ...]:
    """The registered names, in registration order, that belong to ``family`` (a family or a
    tuple of them; None: every family) and match each filter that is not None:
    ``experiment`` (flown by default), ``optional``, ``app`` (in the app's menu)."""
    families = (family,) if isinstance(family, str) else family
    if families is not None and any(f not in FAMILIES for f in families):
        raise ValueError(f"family = {family!r} is invalid: expected one of {list(FAMILIES)}")
    return tuple(m.name for m in _REGISTRY.values()
                 if (families is None or m.family in families)
                 and (experiment is None or m.in_experiment == experiment)
                 and (optional is None or m.optional == optional)
                 and (app is None or m.in_app == app))


class _FieldView(Mapping[str, str]):
    """A read-only mapping name -> one field of every registered method, always current."""

    def __init__(self, field: str) -> None:
        self._field = field

    def __getitem__(self, name: str) -> str:
        if name not in _REGISTRY:
            raise KeyError(name)
        return getattr(_REGISTRY[name], self._field)

    def __iter__(self) -> Iterator[str]:
        return iter(list(_REGISTRY))

    def __len__(self) -> int:
        return len(_REGISTRY)

    def __repr__(self) -> str:
        return f"{type(self).__name__}({dict(self)!r})"


LABELS: Mapping[str, str] = _FieldView("label")
"""Every registered method's label, by name (follows :func:`register`)."""
COLOURS: Mapping[str, str] = _FieldView("colour")
"""Every registered method's matplotlib colour, by name (follows :func:`register`)."""


# -- the package's methods -----------------------------------------------------------------------
def _qlearning(episodes: int, gamma: float, random_state: int | None) -> Any:
    from ..learners import QLearningLFA  # the learners pull in torch

    return QLearningLFA(n_episodes=episodes, gamma=gamma, random_state=random_state)


def _qlearning_paper(episodes: int, gamma: float, random_state: int | None) -> Any:
    from ..learners import ALGORITHM_2, QLearningLFA

    return QLearningLFA(n_episodes=episodes, gamma=gamma, random_state=random_state,
                        **ALGORITHM_2)


def _dqn(episodes: int, gamma: float, random_state: int | None) -> Any:
    from ..learners import DQN

    return DQN(n_episodes=episodes, gamma=gamma, random_state=random_state)


def _dqn_paper(episodes: int, gamma: float, random_state: int | None) -> Any:
    from ..learners import DQN

    return DQN.paper(n_episodes=episodes, gamma=gamma, random_state=random_state)


def _qlearning_markov(episodes: int, gamma: float, random_state: int | None) -> Any:
    from ..learners import QLearningLFA

    return QLearningLFA(n_episodes=episodes, gamma=gamma, random_state=random_state,
                        observation="markov")


def _dqn_markov(episodes: int, gamma: float, random_state: int | None) -> Any:
    from ..learners import DQN

    return DQN(n_episodes=episodes, gamma=gamma, random_state=random_state,
               observation="markov")


def _planner(episodes: int, gamma: float, random_state: int | None) -> Any:
    from ..expert import OptimalExpert

    return OptimalExpert(gamma=gamma)


def _shortest_path(env: Any, random_state: int | None) -> Any:
    from ..baselines import ShortestPathPolicy

    return ShortestPathPolicy(env, random_state=random_state)


def _random(env: Any, random_state: int | None) -> Any:
    from ..sim.policies import RandomPolicy

    return RandomPolicy(env, random_state=random_state)


_ABBEEL_NG, _MAXENT = "Abbeel-Ng (max-margin)", "maximum causal entropy"
_READS_FEATURES, _READS_STATE = "DQN, reads the features", "exact planner, reads the state"
_READS_CELL = "the features, a one-hot of the cell and the hops"

for _method in (
        Method("expert", "expert (exact optimum)", "k", REFERENCE),
        Method("irl_qlearning", "IRL + Q-learning", "tab:blue", APPRENTICESHIP,
               build=_qlearning, budget="qlearning", reward=_ABBEEL_NG,
               executor="Q-learning, one-hot features"),
        Method("irl_dqn", "IRL + DQN", "tab:red", APPRENTICESHIP, build=_dqn, budget="dqn",
               reward=_ABBEEL_NG, executor=_READS_FEATURES),
        Method("irl_qlearning_markov", "IRL + Q-learning, reads the cell", "navy",
               APPRENTICESHIP, build=_qlearning_markov, budget="qlearning", reward=_ABBEEL_NG,
               executor=f"Q-learning, one-hot of {_READS_CELL}", in_app=False),
        Method("irl_dqn_markov", "IRL + DQN, reads the cell", "darkred", APPRENTICESHIP,
               build=_dqn_markov, budget="dqn", reward=_ABBEEL_NG,
               executor=f"DQN, reads {_READS_CELL}", in_app=False),
        Method("irl_planner", "IRL + exact planner", "tab:purple", APPRENTICESHIP,
               build=_planner, reward=_ABBEEL_NG, executor=_READS_STATE),
        Method("maxent_dqn", "MaxEnt IRL + DQN", "tab:brown", MAXENT, build=_dqn,
               budget="dqn", reward=_MAXENT, executor=_READS_FEATURES, in_app=False),
        Method("maxent_planner", "MaxEnt IRL + exact planner", "tab:olive", MAXENT,
               build=_planner, reward=_MAXENT, executor=_READS_STATE),
        Method("bc", "behavioural cloning", "tab:green", CLONING,
               reward="none (behavioural cloning)", executor="decision tree, reads the features"),
        Method("shortest_path", "shortest path", "tab:orange", BASELINE, build=_shortest_path),
        Method("random", "random", "tab:gray", BASELINE, build=_random),
        Method("irl_qlearning_paper", "IRL + Q-learning (paper's Algorithm 2)", "tab:cyan",
               APPRENTICESHIP, build=_qlearning_paper, budget="qlearning", optional=True,
               in_app=False),
        Method("irl_dqn_paper", "IRL + DQN (paper's Algorithm 3)", "tab:pink", APPRENTICESHIP,
               build=_dqn_paper, budget="dqn", optional=True, in_app=False),
        Method("human", "human", "m", HUMAN)):
    register(_method)
del _method
