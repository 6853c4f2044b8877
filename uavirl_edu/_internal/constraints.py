"""Declared parameter constraints, in the manner of scikit-learn's ``_parameter_constraints``.

An estimator states once, as a class attribute, what each of its parameters may be, and
checks them all with one call at the start of ``fit``::

    class MaxEntIRL(ValidatedParams, BaseEstimator):
        _parameter_constraints = {
            "learning_rate": Interval(float, 0, None, closed="neither", finite=True),
            "max_iter": Interval(int, 1, None, closed="left"),
            "progress": BOOLEAN,
        }

        def fit(self, demonstrations, env):
            self._validate_params()

A value that breaks its constraint raises ``ValueError("<name> = <value!r> is invalid:
expected <description>")``. Booleans are never numbers (``True`` is an ``int`` to Python, but
never a rate or a count; :func:`~uavirl_edu._internal.checks.is_number`). A list of
constraints accepts what any of them accepts, ``None`` in it standing for the value None
(:class:`AnyOf`). A rule over several parameters is a :class:`Relation`, with its own message.
"""

from __future__ import annotations

import math
from abc import ABC, abstractmethod
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any, ClassVar, Literal, TypeAlias, cast

import numpy as np

from .checks import is_integer, is_number

__all__ = ["Constraint", "Interval", "Options", "Predicate", "AnyOf", "CheckedBy", "BOOLEAN",
           "Relation", "ConstraintLike", "check_value", "validate_params", "ValidatedParams"]

Closed = Literal["both", "left", "right", "neither"]
"""Which ends of an :class:`Interval` belong to it."""


class Constraint(ABC):
    """What one value may be: :meth:`is_satisfied_by`, and the ``description`` that an error
    quotes after "expected"."""

    description: str

    @abstractmethod
    def is_satisfied_by(self, value: object) -> bool:
        """Whether ``value`` meets the constraint."""

    def check(self, name: str, value: object) -> None:
        """ValueError ``<name> = <value!r> is invalid: expected <description>`` unless
        ``value`` meets the constraint."""
        if not self.is_satisfied_by(value):
            raise ValueError(f"{name} = {value!r} is invalid: expected {self.description}")

    def __repr__(self) -> str:
        return f"{type(self).__name__}({self.description!r})"


class Interval(Constraint):
    """An integer (``kind=int``: a Python or NumPy integer) or a number (``kind=float``: any
    real number, integers included) from ``low`` to ``high`` (None: unbounded on that side);
    ``closed`` says which ends belong to it (``"left"``: ``low <= x < high``). ``finite``
    refuses inf and NaN. Described as "an integer >= 1", "a number in (0, 1]", "a finite
    number > 0", ... unless ``description`` is given."""

    def __init__(self, kind: type[int] | type[float], low: float | None, high: float | None,
                 *, closed: Closed, finite: bool = False, description: str | None = None
                 ) -> None:
        if kind not in (int, float):
            raise TypeError(f"kind = {kind!r} is invalid: expected int or float")
        if closed not in ("both", "left", "right", "neither"):
            raise ValueError(f"closed = {closed!r} is invalid: expected one of "
                             "['both', 'left', 'right', 'neither']")
        if low is not None and high is not None and low > high:
            raise ValueError(f"low = {low!r} and high = {high!r} are invalid: expected "
                             "low <= high")
        self.kind, self.low, self.high, self.closed, self.finite = kind, low, high, closed, finite
        self.description = description or self._generic_description()

    def _generic_description(self) -> str:
        noun = "an integer" if self.kind is int else "a finite number" if self.finite \
            else "a number"
        low_in, high_in = self.closed in ("both", "left"), self.closed in ("both", "right")
        if self.low is not None and self.high is not None:
            return (f"{noun} in {'[' if low_in else '('}{self.low}, {self.high}"
                    f"{']' if high_in else ')'}")
        if self.low is not None:
            return f"{noun} {'>=' if low_in else '>'} {self.low}"
        if self.high is not None:
            return f"{noun} {'<=' if high_in else '<'} {self.high}"
        return noun

    def is_satisfied_by(self, value: object) -> bool:
        if not (is_integer(value) if self.kind is int else is_number(value)):
            return False
        x = cast(float, value)
        if self.finite and not is_integer(x) and not math.isfinite(x):
            return False
        if self.low is not None and not (x >= self.low if self.closed in ("both", "left")
                                         else x > self.low):
            return False
        return self.high is None or bool(x <= self.high if self.closed in ("both", "right")
                                         else x < self.high)


class Options(Constraint):
    """One of ``choices`` (texts, as scikit-learn's ``StrOptions``, or other values), matched
    by type and value: an instance of the choice's type equal to it, a bool only for a bool
    (``True`` is not ``1``). Described as "one of [...]" in the order given, or as the one
    choice's repr."""

    def __init__(self, choices: Sequence[object], *, description: str | None = None) -> None:
        self.choices = tuple(choices)
        if not self.choices:
            raise ValueError("choices = () is invalid: expected at least one choice")
        generic = (repr(self.choices[0]) if len(self.choices) == 1
                   else f"one of {list(self.choices)}")
        self.description = description or generic

    def is_satisfied_by(self, value: object) -> bool:
        flag = isinstance(value, (bool, np.bool_))
        return any(isinstance(value, type(choice)) and flag == isinstance(choice, bool)
                   and bool(value == choice) for choice in self.choices)


class Predicate(Constraint):
    """What ``test(value)`` accepts, described by ``description`` (a tuple of layer widths, a
    learner object, ...)."""

    def __init__(self, test: Callable[[Any], bool], description: str) -> None:
        self.test, self.description = test, description

    def is_satisfied_by(self, value: object) -> bool:
        return bool(self.test(value))


class AnyOf(Constraint):
    """What any of ``constraints`` accepts, ``None`` among them standing for the value None
    (a list in ``_parameter_constraints`` is one). Described as "A, B or C" from theirs,
    unless ``description`` is given."""

    def __init__(self, *constraints: Constraint | None, description: str | None = None) -> None:
        if not constraints:
            raise ValueError("constraints = () is invalid: expected at least one constraint")
        self.constraints = constraints
        names = ["None" if c is None else c.description for c in constraints]
        generic = names[0] if len(names) == 1 else f"{', '.join(names[:-1])} or {names[-1]}"
        self.description = description or generic

    def is_satisfied_by(self, value: object) -> bool:
        return any(value is None if c is None else c.is_satisfied_by(value)
                   for c in self.constraints)


class CheckedBy(Constraint):
    """A value that ``check(value)``, the check function of the module owning the concept
    (e.g. :func:`~uavirl_edu.sim.observations.check_observation`), accepts: that function
    raises the ValueError, with its own message naming the parameter."""

    def __init__(self, check: Callable[[Any], object], description: str | None = None) -> None:
        self.function = check
        self.description = description or f"a value {check.__name__} accepts"

    def is_satisfied_by(self, value: object) -> bool:
        try:
            self.function(value)
        except ValueError:
            return False
        return True

    def check(self, name: str, value: object) -> None:
        self.function(value)


BOOLEAN = Predicate(lambda value: isinstance(value, (bool, np.bool_)), "True or False")
"""``True`` or ``False`` (a Python or NumPy bool; not 0 or 1)."""

ConstraintLike: TypeAlias = "Constraint | list[Constraint | None]"
"""A constraint, or a list of them (with None for the value None) as :class:`AnyOf`."""


@dataclass(frozen=True)
class Relation:
    """A rule over the parameters ``names``, checked once each meets its own constraint:
    ``test(*values)`` in the order of ``names``; else ValueError ``message``, formatted with
    the values by name (``"l2 = {l2!r} is invalid: ..."``)."""

    names: tuple[str, ...]
    test: Callable[..., bool]
    message: str

    def check(self, values: Mapping[str, object]) -> None:
        """ValueError ``message`` unless the test accepts ``values[name]`` of each name."""
        chosen = {name: values[name] for name in self.names}
        if not self.test(*chosen.values()):
            raise ValueError(self.message.format(**chosen))


def check_value(name: str, value: object, constraint: ConstraintLike) -> None:
    """ValueError ``<name> = <value!r> is invalid: expected <description>`` unless ``value``
    meets ``constraint`` (a list as :class:`AnyOf`)."""
    (AnyOf(*constraint) if isinstance(constraint, list) else constraint).check(name, value)


def validate_params(owner: object, constraints: Mapping[str, ConstraintLike],
                    relations: Sequence[Relation] = ()) -> None:
    """Check each parameter ``name`` of ``constraints`` (in their order), then each relation.

    The values are the attributes ``owner.<name>`` of an estimator, or ``owner[name]`` when
    ``owner`` is a mapping (the arguments of a function). Raises the ValueError of the first
    value that breaks its constraint (:func:`check_value`), then of the first broken
    relation."""
    def value(name: str) -> object:
        return owner[name] if isinstance(owner, Mapping) else getattr(owner, name)

    for name, constraint in constraints.items():
        check_value(name, value(name), constraint)
    for relation in relations:
        relation.check({name: value(name) for name in relation.names})


class ValidatedParams:
    """An estimator whose parameters are declared once: ``_parameter_constraints`` maps each
    parameter to its constraint, ``_parameter_relations`` lists the rules over several, and
    :meth:`_validate_params` (called at the start of ``fit``, and by the file loaders on the
    parameters they read) checks them all.

    Put it before ``sklearn.base.BaseEstimator`` among the bases: its ``_validate_params``
    replaces scikit-learn's, which reads scikit-learn's own constraint objects."""

    _parameter_constraints: ClassVar[Mapping[str, ConstraintLike]] = {}
    _parameter_relations: ClassVar[tuple[Relation, ...]] = ()

    def _validate_params(self) -> None:
        """ValueError naming the first parameter (in declaration order) that breaks its
        constraint, then the first broken relation (:func:`validate_params`)."""
        validate_params(self, self._parameter_constraints, self._parameter_relations)
