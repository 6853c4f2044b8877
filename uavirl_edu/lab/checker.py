"""The exercise checker: ``check(key, answer, **inputs)`` compares a student's answer with the
package's reference and prints a verdict and a hint, never a traceback for a wrong answer.

An :class:`Exercise` holds a ``reference`` that computes the right answer from the inputs
the chapter passes to :func:`check`, and a ``compare`` that says how an answer differs from
it. When ``cases`` is given the answer is a function: it is called on each case and its
results are compared with the reference's on the same arguments.

Public and hidden checks, as in nbgrader: a student's copy runs ``check(key, answer, ...)``
(the exercise's ``cases``); the instructor's copy adds, between the hidden-test markers,
``check(key, answer, hidden=True, ...)``, which runs the ``hidden_cases`` as well, and only
``python -m uavirl_edu lab grade`` runs it on a submission. When the environment variable
:data:`GRADE_LOG` names a file, every verdict is appended to it as one JSON line (the
gradebook reads them); when :data:`LOG_ANSWERS` is set too, each line also holds
:func:`answer_texts`, what would give the answer away if a cell printed it before the check.
"""

from __future__ import annotations

import copy
import importlib
import json
import os
import pkgutil
import re
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any, Literal

import numpy as np

__all__ = ["Exercise", "Verdict", "check", "exercises", "register", "close", "equal", "pair",
           "same_list", "answer_texts", "NOT_SOLVED", "CORRECT", "WRONG", "MALFORMED", "STATUSES",
           "GRADE_LOG", "LOG_ANSWERS", "BUILDING_MINUTES", "CHECK_CALL"]

CORRECT, WRONG, MALFORMED, NOT_SOLVED = "correct", "not yet right", "malformed", "not solved yet"
Status = Literal["correct", "not yet right", "malformed", "not solved yet"]
STATUSES: tuple[str, ...] = (CORRECT, WRONG, MALFORMED, NOT_SOLVED)
CHECK_CALL = re.compile(r"lab\.check\(\s*\"([^\"]+)\"")
"""A chapter's call of :func:`check` in a cell's source; group 1 is the exercise's key."""
GRADE_LOG = "UAVIRL_GRADE_LOG"
"""The environment variable naming the file :func:`check` appends its verdicts to."""
BUILDING_MINUTES = 15
"""The minutes the lab guide plans for a building exercise (the default is 5)."""
LOG_ANSWERS = "UAVIRL_LOG_ANSWERS"
"""The environment variable that adds :func:`answer_texts` to the logged verdicts."""

Comparison = Callable[[Any, Any], "tuple[Status, str] | None"]
"""``compare(answer, expected)``: None when the answer is right, else (status, what differs)."""


def close(rtol: float = 1e-6, atol: float = 1e-9) -> Comparison:
    """Numbers or arrays equal to the reference within ``rtol`` and ``atol`` (NumPy's
    ``allclose``), of the reference's shape: real numbers, not text, complex numbers or
    masked entries."""
    def compare(answer: Any, expected: Any) -> tuple[Status, str] | None:
        want = np.asarray(expected, dtype=float)
        try:
            raw = np.asarray(answer)
            if raw.dtype.kind not in "iuf" or np.ma.is_masked(answer):
                raise TypeError(f"{raw.dtype} entries")
            got = raw.astype(float)
        except (TypeError, ValueError):
            what = ("a real number" if want.ndim == 0
                    else f"an array of real numbers of shape {want.shape}")
            return MALFORMED, f"expected {what}, got {type(answer).__name__} {_short(answer)}"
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


def same_list(what: str) -> Comparison:
    """A list of ints equal to the reference, judged without saying how long the reference is
    or where it differs (both would give a predicted list away); ``what`` names the list in the
    verdict."""
    def compare(answer: Any, expected: Any) -> tuple[Status, str] | None:
        if not isinstance(answer, (list, tuple, np.ndarray)) or not all(
                isinstance(item, (int, np.integer)) and not isinstance(item, bool)
                for item in answer):
            return MALFORMED, f"expected {what} as a list of ints, got {type(answer).__name__}"
        if [int(item) for item in answer] == list(expected):
            return None
        return WRONG, f"that is not {what} (your list has {len(answer)} items)"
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
    ``cases`` (argument tuples, or a function of the inputs returning them) the answer is a
    function called on each case; ``reference`` then takes the same arguments, plus the inputs
    as keywords. ``hidden_cases`` (the same kinds) are checked only with ``hidden=True``, after
    the public ones; without ``cases``, each hidden case gives ``compare(answer,
    reference(*case, **inputs))``, for a function answer that ``compare`` runs itself.
    ``reveals`` names the package's functions that compute the answer: a chapter does not use
    them before the exercise's check. ``minutes`` is the time the lab guide plans for it (a
    building exercise, which writes a piece of an algorithm, takes longer than a computation
    by hand).
    """

    key: str
    title: str
    reference: Callable[..., Any]
    hint: str
    compare: Comparison = field(default_factory=close)
    cases: Sequence[tuple[Any, ...]] | Callable[..., Sequence[tuple[Any, ...]]] | None = None
    inputs: tuple[str, ...] = ()
    hidden_cases: (Sequence[tuple[Any, ...]] | Callable[..., Sequence[tuple[Any, ...]]]
                   | None) = None
    reveals: tuple[str, ...] = ()
    minutes: int = 5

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
    hidden: bool = False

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


def check(key: str, answer: Any, hidden: bool = False, **inputs: Any) -> Verdict:
    """Compare ``answer`` with the reference of exercise ``key``; print and return the verdict.

    ``inputs`` are the chapter's objects the reference needs (the exercise names them). An
    answer still ``None``, ``...`` or a function that raises ``NotImplementedError`` is "not
    solved yet"; a function that raises anything else, or an answer of the wrong type or shape,
    is "malformed", with what was expected. ``hidden=True`` (the grading copy's hidden tests)
    also runs the exercise's ``hidden_cases``; it raises ValueError for an exercise without
    them.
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
    if hidden and exercise.hidden_cases is None:
        raise ValueError(f"hidden = True is invalid for {key!r}: the exercise has no hidden "
                         "cases (expected hidden = False)")
    try:
        status, detail = _judge(exercise, answer, inputs, hidden)
    except Exception as error:  # an answer that cannot even be compared is a verdict too
        status, detail = MALFORMED, (f"your answer could not be compared with the reference "
                                     f"({type(error).__name__}: {_safe(error)})")
    label = f"{key} (hidden checks)" if hidden else key
    message = {
        CORRECT: f"[correct] {label}: {exercise.title}. Well done.",
        NOT_SOLVED: f"[not solved yet] {label}: {exercise.title}. Write your answer in the "
                    "cell above, then run this cell again.",
    }.get(status, f"[{status}] {label}: {detail}. Hint: {exercise.hint}")
    print(message)
    _log(exercise, status, hidden, inputs)
    return Verdict(key, status, message, hidden)


def answer_texts(exercise: Exercise, inputs: Mapping[str, Any]) -> dict[str, list[str]]:
    """What would give the answer of ``exercise`` away: ``"printed"``, the ways an output
    would show a value answer (an integer, a string, a number to 3 or 4 significant digits,
    each item of a pair, a longer sequence as a whole; an array answer gives none), and
    ``"names"``, the functions that compute it (the reference and ``reveals``)."""
    names = [exercise.reference.__name__, *exercise.reveals]
    if exercise.cases is not None:
        return {"printed": [], "names": names}
    expected = exercise.reference(**inputs)
    if isinstance(expected, (list, tuple)) and len(expected) > 2:
        items = [item.item() if isinstance(item, np.generic) else item for item in expected]
        return {"printed": [str(items), ", ".join(map(str, items))], "names": names}
    printed: list[str] = []
    for item in expected if isinstance(expected, (list, tuple)) else [expected]:
        if isinstance(item, np.generic):
            item = item.item()
        if isinstance(item, (bool, str)) or (isinstance(item, int) and not isinstance(item, bool)):
            printed.append(str(item))
        elif isinstance(item, float) and np.isfinite(item):
            printed += sorted({f"{item:.3g}", f"{item:.4g}"})
    return {"printed": printed, "names": names}


def _log(exercise: Exercise, status: str, hidden: bool, inputs: Mapping[str, Any]) -> None:
    """Append the verdict to the file named by :data:`GRADE_LOG`, when it is set."""
    path = os.environ.get(GRADE_LOG)
    if path:
        entry: dict[str, Any] = {"key": exercise.key, "status": status, "hidden": hidden}
        if os.environ.get(LOG_ANSWERS):
            entry.update(answer_texts(exercise, inputs))
        with open(path, "a", encoding="utf-8") as log:
            log.write(json.dumps(entry) + "\n")


def _cases(cases: Any, inputs: Mapping[str, Any]) -> Sequence[tuple[Any, ...]]:
    return cases(**inputs) if callable(cases) else cases


def _judge(exercise: Exercise, answer: Any, inputs: Mapping[str, Any],
           hidden: bool = False) -> tuple[Status, str]:
    if answer is None or answer is Ellipsis:
        return NOT_SOLVED, ""
    if exercise.cases is None:  # a value, or a function judged by its behaviour in compare
        found = exercise.compare(answer, exercise.reference(**inputs))
        for args in _cases(exercise.hidden_cases, inputs) if hidden else ():
            if found is not None:
                break
            found = exercise.compare(answer, exercise.reference(*args, **inputs))
        return (CORRECT, "") if found is None else found
    if not callable(answer):
        return MALFORMED, (f"expected a function, got {type(answer).__name__} "
                           f"{_short(answer)}")
    cases = list(_cases(exercise.cases, inputs)) if exercise.cases is not None else []
    if hidden:
        cases += list(_cases(exercise.hidden_cases, inputs))
    for args in cases:
        try:
            got = answer(*copy.deepcopy(args))  # an answer that edits its inputs edits a copy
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


def _safe(value: Any) -> str:
    try:
        return str(value)
    except Exception:  # a student's object whose __str__ raises
        return f"a {type(value).__name__}"


def _short(value: Any, limit: int = 60) -> str:
    try:
        text = repr(value)
    except Exception:  # a student's object whose __repr__ raises
        text = f"<a {type(value).__name__}>"
    return text if len(text) <= limit else text[:limit - 3] + "..."
