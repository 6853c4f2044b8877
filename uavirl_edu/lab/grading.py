"""Grading submitted chapters: ``python -m uavirl_edu lab grade DIR``, as nbgrader's
``autograde`` does it.

Each submitted notebook (``DIR/**/NN_name.ipynb``) is matched by its file name to the
instructor's chapter. Its test cells (nbgrader's locked, graded cells, found by their
``grade_id``) get the instructor's source back, hidden tests included; the notebook then runs
top to bottom in a fresh kernel with a time limit, errors allowed, and every verdict of
:func:`~uavirl_edu.lab.checker.check` is read from the log it writes
(:data:`~uavirl_edu.lab.checker.GRADE_LOG`). The gradebook has one row per check: the public
check and, where the chapter has them, the hidden checks of each exercise (1 point when
correct), and one per written answer (graded by hand). The submitted files are not changed.
"""

from __future__ import annotations

import csv
import io
import json
import os
import re
import tempfile
import time
from collections.abc import Sequence
from dataclasses import astuple, dataclass, fields
from pathlib import Path
from typing import Any

import nbformat

from .._internal.atomic_files import atomic_write
from .checker import CHECK_CALL, CORRECT, GRADE_LOG
from .student import default_notebooks_dir

__all__ = ["GradeRow", "grade_submissions", "write_gradebook", "NOT_RUN", "TIMED_OUT",
           "KERNEL_DIED", "BY_HAND", "NOT_A_CHAPTER", "DEFAULT_TIMEOUT_S"]

NOT_RUN, TIMED_OUT, KERNEL_DIED = "not run", "timed out", "kernel died"
BY_HAND, NOT_A_CHAPTER = "to grade by hand", "not a chapter: skipped"
DEFAULT_TIMEOUT_S = 300
"""Seconds a submitted notebook may run, by default."""
_HIDDEN = re.compile(r"\bhidden\s*=\s*True\b")


@dataclass(frozen=True)
class GradeRow:
    """One line of the gradebook: the submission (relative to the graded folder), the
    exercise key (or a written answer's ``grade_id``), which check (``public``, ``hidden``
    or ``written``), the verdict, the points earned (None until graded by hand) and the
    points possible."""

    student_file: str
    exercise: str
    check: str
    verdict: str
    points: int | None
    max_points: int


@dataclass(frozen=True)
class _Check:
    exercise: str
    check: str


def _checks(chapter: nbformat.NotebookNode) -> list[_Check]:
    """The instructor's checks in the order the chapter runs them: every exercise's public
    check, its hidden checks when the chapter runs them, and every written answer."""
    found: list[_Check] = []
    for cell in chapter.cells:
        meta = cell.metadata.get("nbgrader", {})
        if cell.cell_type == "markdown" and meta.get("solution") and meta.get("grade"):
            found.append(_Check(meta["grade_id"], "written"))
            continue
        if cell.cell_type != "code":
            continue
        calls = list(CHECK_CALL.finditer(cell.source))
        for call, following in zip(calls, calls[1:] + [None]):
            arguments = cell.source[call.end():following.start() if following else None]
            key, kind = call.group(1), "hidden" if _HIDDEN.search(arguments) else "public"
            if _Check(key, kind) not in found:
                found.append(_Check(key, kind))
    return found


def _keys(cell: nbformat.NotebookNode) -> frozenset[str]:
    return frozenset(CHECK_CALL.findall(cell.source)) if cell.cell_type == "code" else frozenset()


def _grading_copy(submission: nbformat.NotebookNode, chapter: nbformat.NotebookNode
                  ) -> nbformat.NotebookNode:
    """``submission`` with each of its test cells replaced by the chapter's test cell that
    checks the same exercises (the hidden tests back in): the cell of the same ``grade_id``
    when it checks what the submitted cell checks (or the student deleted the check), else
    the chapter's test cell of the same exercises, so a chapter edited since the student
    versions were written still grades each exercise by its own test."""
    tests = [cell for cell in chapter.cells if cell.metadata.get("nbgrader", {}).get("locked")]
    by_id = {cell.metadata["nbgrader"]["grade_id"]: cell for cell in tests}
    by_keys = {_keys(cell): cell for cell in tests if _keys(cell)}
    copy = nbformat.from_dict(submission)
    for cell in copy.cells:
        meta = cell.metadata.get("nbgrader", {})
        if not meta.get("locked"):
            continue
        keys, same_id = _keys(cell), by_id.get(meta.get("grade_id"))
        test = same_id if same_id is not None and keys in (frozenset(), _keys(same_id)) \
            else by_keys.get(keys)
        if test is not None:
            cell.source, cell.cell_type = test.source, test.cell_type
    return copy


def _run(notebook: nbformat.NotebookNode, folder: Path, timeout_s: float,
         log: Path) -> str | None:
    """Run ``notebook`` in a fresh kernel in ``folder``, verdicts logged to ``log``; None when
    it finished, else why not (:data:`TIMED_OUT` past ``timeout_s`` seconds,
    :data:`KERNEL_DIED`)."""
    from nbclient import NotebookClient
    from nbclient.exceptions import CellTimeoutError, DeadKernelError

    deadline: list[float] = []

    def remaining(cell: Any) -> int:
        if not deadline:
            deadline.append(time.monotonic() + timeout_s)
        return max(1, int(deadline[0] - time.monotonic()))

    saved = os.environ.get(GRADE_LOG)
    os.environ[GRADE_LOG] = str(log)  # the kernel inherits this process's environment
    try:
        NotebookClient(notebook, timeout_func=remaining, allow_errors=True,
                       kernel_name="python3",
                       resources={"metadata": {"path": str(folder)}}).execute()
        return None
    except CellTimeoutError:
        return TIMED_OUT
    except DeadKernelError:
        return KERNEL_DIED
    finally:
        if saved is None:
            os.environ.pop(GRADE_LOG, None)
        else:
            os.environ[GRADE_LOG] = saved


def _verdicts(log: Path) -> dict[_Check, str]:
    verdicts: dict[_Check, str] = {}
    if log.exists():
        for line in log.read_text(encoding="utf-8").splitlines():
            entry = json.loads(line)
            kind = "hidden" if entry["hidden"] else "public"
            verdicts[_Check(entry["key"], kind)] = entry["status"]
    return verdicts


def _submissions(folder: Path) -> list[Path]:
    if not folder.is_dir():
        raise ValueError(f"submissions = '{folder}' is invalid: expected a folder holding the "
                         "submitted chapters (*.ipynb)")
    found = sorted(p for p in folder.rglob("*.ipynb") if ".ipynb_checkpoints" not in p.parts)
    if not found:
        raise ValueError(f"submissions = '{folder}' is invalid: it holds no notebook "
                         "(expected submitted chapters, e.g. 03_features_and_expert.ipynb)")
    return found


def grade_submissions(submissions: str | os.PathLike, notebooks: str | os.PathLike | None = None,
                      timeout_s: float = DEFAULT_TIMEOUT_S) -> list[GradeRow]:
    """Grade every submitted chapter under ``submissions`` against the instructor's chapters
    in ``notebooks`` (default: this clone's), each run in a fresh kernel for at most
    ``timeout_s`` seconds. Returns the gradebook's rows, submission by submission.

    A notebook whose name is not a chapter's gets one row, :data:`NOT_A_CHAPTER`. Raises
    ValueError, before anything runs, for a folder without notebooks, one none of whose
    notebooks is a chapter, or a time limit that is not a positive number.
    """
    if isinstance(timeout_s, bool) or not isinstance(timeout_s, (int, float)) or not (
            0 < timeout_s < float("inf")):
        raise ValueError(f"timeout_s = {timeout_s!r} is invalid: expected a number of seconds "
                         "> 0")
    source = Path(notebooks) if notebooks is not None else default_notebooks_dir()
    chapters = {p.name: p for p in sorted(source.glob("*.ipynb"))}
    if not chapters:
        raise ValueError(f"notebooks = '{source}' is invalid: expected a folder holding the "
                         "chapters (*.ipynb)")
    folder = Path(submissions)
    found = _submissions(folder)
    if not any(path.name in chapters for path in found):
        raise ValueError(f"submissions = '{folder}' is invalid: none of its notebooks is a "
                         f"chapter (expected file names of the chapters: "
                         f"{', '.join(sorted(chapters))})")
    rows: list[GradeRow] = []
    for path in found:
        name = str(path.relative_to(folder))
        if path.name not in chapters:
            rows.append(GradeRow(name, "-", "none", NOT_A_CHAPTER, None, 0))
            continue
        chapter = nbformat.read(chapters[path.name], as_version=4)
        try:
            submission = nbformat.read(path, as_version=4)
        except Exception as error:  # an unreadable submission is a verdict, not a crash
            rows += [GradeRow(name, c.exercise, c.check, f"unreadable: {type(error).__name__}",
                              0, 1) for c in _checks(chapter)]
            continue
        with tempfile.TemporaryDirectory(prefix="uavirl-grade-") as scratch:
            log = Path(scratch) / "verdicts.jsonl"
            stopped = _run(_grading_copy(submission, chapter), path.parent, timeout_s, log)
            verdicts = _verdicts(log)
        missing = stopped or NOT_RUN
        for item in _checks(chapter):
            if item.check == "written":
                rows.append(GradeRow(name, item.exercise, item.check, BY_HAND, None, 1))
                continue
            verdict = verdicts.get(item, missing)
            rows.append(GradeRow(name, item.exercise, item.check, verdict,
                                 int(verdict == CORRECT), 1))
    return rows


def write_gradebook(rows: Sequence[GradeRow], path: str | os.PathLike) -> Path:
    """Write ``rows`` to ``path`` as CSV (a header, then one row each; atomically)."""
    text = io.StringIO()
    writer = csv.writer(text, lineterminator="\n")
    writer.writerow([f.name for f in fields(GradeRow)])
    for row in rows:
        writer.writerow(["" if value is None else value for value in astuple(row)])
    return atomic_write(path, lambda handle: handle.write(text.getvalue().encode("utf-8")))
