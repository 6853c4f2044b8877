"""The exercise checker: ``check(key, answer, **inputs)`` compares a student's answer with the
package's reference and prints a verdict and a hint, never a traceback for a wrong answer.

An :class:`Exercise` holds a ``reference`` that computes the right answer from the inputs
the chapter passes to :func:`check`, and a ``compare`` that says how an answer differs from
it. When ``cases`` is given the answer is a function: it is called on each case and its
results are compared with the reference's on the same arguments.
"""

from __future__ import annotations

import importlib
import pkgutil
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any, Literal

import numpy as np

__all__ = ["Exercise", "Verdict", "check", "exercises", "register", "close", "equal", "pair",
           "NOT_SOLVED", "CORRECT", "WRONG", "MALFORMED"]

CORRECT, WRONG, MALFORMED, NOT_SOLVED = "correct", "not yet right", "malformed", "not solved yet"
Status = Literal["correct", "not yet right", "malformed", "not solved yet"]

Comparison = Callable[[Any, Any], "tuple[Status, str] | None"]
"""``compare(answer, expected)``: None when the answer is right, else (status, what differs)."""


def close(rtol: float = 1e-6, atol: float = 1e-9) -> Comparison:
    """Numbers or arrays equal to the reference within ``rtol`` and ``atol`` (NumPy's
    ``allclose``), of the reference's shape."""
    def compare(answer: Any, expected: Any) -> tuple[Status, str] | None:
        want = np.asarray(expected, dtype=float)
        try:
            got = np.asarray(answer, dtype=float)
        except (TypeError, ValueError):
            return MALFORMED, (f"expected {_describe(want)}, got {type(answer).__name__} "
                               f"{_short(answer)}")
        if got.shape != want.shape:
            return MALFORMED, f"expected {_describe(want)}, got shape {got.shape}"
        if not np.all(np.isfinite(got)) and np.all(np.isfinite(want)):
            return WRONG, "your answer holds NaN or infinity; the reference is finite"
        if np.allclose(got, want, rtol=rtol, atol=atol):
            return None
        if want.ndim == 0:
            return WRONG, f"you have {float(got):.6g}; that is not the reference value"
        bad = np.flatnonzero(~np.isclose(got, want, rtol=rtol, atol=atol).ravel())
        where = np.unravel_index(bad[0], want.shape)
        return WRONG, (f"{bad.size} of {want.size} entries differ, the first at index "
                       f"{tuple(int(i) for i in where)}: you have {got[where]:.6g}")
    return compare


def equal() -> Comparison:
    """An answer equal to the reference: integers, strings, or sequences of them."""
    def compare(answer: Any, expected: Any) -> tuple[Status, str] | None:
        if isinstance(expected, (list, tuple)):
            if not isinstance(answer, (list, tuple, np.ndarray)):
                return MALFORMED, (f"expected a sequence of {len(expected)} items, got "
                                   f"{type(answer).__name__} {_short(answer)}")
            answer = [a.item() if isinstance(a, np.generic) else a for a in answer]
            if len(answer) != len(expected):
                return MALFORMED, f"expected {len(expected)} items, got {len(answer)}"
            if list(answer) == list(expected):
                return None
            first = next(i for i, (a, b) in enumerate(zip(answer, expected)) if a != b)
            return WRONG, f"item {first} differs: you have {answer[first]!r}"
        if isinstance(answer, np.generic):
            answer = answer.item()
        if type(answer) is bool and type(expected) is not bool:
            return MALFORMED, f"expected {type(expected).__name__}, got a bool"
        if isinstance(expected, (int, str, bool)) and not isinstance(answer, type(expected)):
            return MALFORMED, (f"expected {type(expected).__name__}, got "
                               f"{type(answer).__name__} {_short(answer)}")
        return None if answer == expected else (WRONG, f"you have {answer!r}")
    return compare


def pair(first: str, second: str, compare: Comparison | None = None) -> Comparison:
    """Compare a 2-tuple answer ``(first, second)`` with a 2-tuple reference, item by item
    (each with ``compare``, default :func:`close`)."""
    item = compare if compare is not None else close()

    def compare_pair(answer: Any, expected: Any) -> tuple[Status, str] | None:
        if not isinstance(answer, (tuple, list)) or len(answer) != 2:
            return MALFORMED, (f"expected a pair ({first}, {second}), got "
                               f"{type(answer).__name__}")
        for name, got, want in zip((first, second), answer, expected):
            found = item(got, want)
            if found is not None:
                return found[0], f"{name}: {found[1]}"
        return None
    return compare_pair


@dataclass(frozen=True)
class Exercise:
    """One exercise of a chapter.

    ``key`` is ``"NN-short-name"`` (NN the chapter), ``reference(**inputs)`` computes the right
    answer, ``compare`` says how an answer differs, ``hint`` is shown when it does. With
    ``cases`` (argument tuples) the answer is a function called on each case; ``reference``
    then takes the same arguments, plus the inputs as keywords.
    """

    key: str
    title: str
    reference: Callable[..., Any]
    hint: str
    compare: Comparison = field(default_factory=close)
    cases: Sequence[tuple[Any, ...]] | None = None
    inputs: tuple[str, ...] = ()

    @property
    def chapter(self) -> int:
        return int(self.key.split("-", 1)[0])


@dataclass(frozen=True)
class Verdict:
    """What :func:`check` found: ``status`` is one of correct, not yet right, malformed,
    not solved yet; ``message`` is what it printed."""

    key: str
    status: Status
    message: str

    @property
    def solved(self) -> bool:
        return self.status == CORRECT

    def __repr__(self) -> str:
        return f"Verdict({self.key!r}, {self.status!r})"


_REGISTRY: dict[str, Exercise] = {}


def register(exercise: Exercise) -> Exercise:
    """Add ``exercise`` to the checker (a chapter module does this at import)."""
    if not (exercise.key[:2].isdigit() and exercise.key[2:3] == "-"):
        raise ValueError(f"key = {exercise.key!r} is invalid: expected 'NN-name', NN the "
                         "chapter's two digits")
    if exercise.key in _REGISTRY and _REGISTRY[exercise.key] is not exercise:
        raise ValueError(f"key = {exercise.key!r} is invalid: it is already registered")
    _REGISTRY[exercise.key] = exercise
    return exercise


def exercises() -> Mapping[str, Exercise]:
    """Every exercise of every chapter, by key (the chapter modules are imported here)."""
    from . import chapters
    for module in pkgutil.iter_modules(chapters.__path__):
        importlib.import_module(f"{chapters.__name__}.{module.name}")
    return dict(sorted(_REGISTRY.items()))


def check(key: str, answer: Any, **inputs: Any) -> Verdict:
    """Compare ``answer`` with the reference of exercise ``key``; print and return the verdict.

    ``inputs`` are the chapter's objects the reference needs (the exercise names them). An
    answer still ``None``, ``...`` or a function that raises ``NotImplementedError`` is "not
    solved yet"; a function that raises anything else, or an answer of the wrong type or shape,
    is "malformed", with what was expected.
    """
    known = exercises()
    if key not in known:
        raise ValueError(f"key = {key!r} is invalid: expected one of {', '.join(known)}")
    exercise = known[key]
    missing = [name for name in exercise.inputs if name not in inputs]
    if missing:
        raise ValueError(f"inputs = {sorted(inputs)} is invalid for {key!r}: expected the "
                         f"keyword inputs {', '.join(exercise.inputs)} (missing "
                         f"{', '.join(missing)})")
    status, detail = _judge(exercise, answer, inputs)
    message = {
        CORRECT: f"[correct] {key}: {exercise.title}. Well done.",
        NOT_SOLVED: f"[not solved yet] {key}: {exercise.title}. Write your answer in the cell "
                    "above, then run this cell again.",
    }.get(status, f"[{status}] {key}: {detail}. Hint: {exercise.hint}")
    print(message)
    return Verdict(key, status, message)


def _judge(exercise: Exercise, answer: Any, inputs: Mapping[str, Any]) -> tuple[Status, str]:
    if answer is None or answer is Ellipsis:
        return NOT_SOLVED, ""
    if exercise.cases is None:
        found = exercise.compare(answer, exercise.reference(**inputs))
        return (CORRECT, "") if found is None else found
    if not callable(answer):
        return MALFORMED, (f"expected a function, got {type(answer).__name__} "
                           f"{_short(answer)}")
    for args in exercise.cases:
        try:
            got = answer(*args)
        except NotImplementedError:
            return NOT_SOLVED, ""
        except Exception as error:  # a student's function: its failure is a verdict
            return MALFORMED, (f"your function raised {type(error).__name__}: {error} "
                               f"(called with {_short(args)})")
        found = exercise.compare(got, exercise.reference(*args, **inputs))
        if found is not None:
            return found[0], f"called with {_short(args)}: {found[1]}"
    return CORRECT, ""


def _describe(want: np.ndarray) -> str:
    return "a number" if want.ndim == 0 else f"an array of shape {want.shape}"


def _short(value: Any, limit: int = 60) -> str:
    text = repr(value)
    return text if len(text) <= limit else text[:limit - 3] + "..."
