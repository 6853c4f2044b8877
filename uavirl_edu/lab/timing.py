"""How long each chapter takes: run it top to bottom in a fresh kernel, at its defaults, and
time it (the lab guide's minutes; an instructor re-measures them on the lab's machines).

The lab guide's plan is computed from these measurements: a chapter's minutes are its reading
(its markdown words at :data:`WORDS_PER_MINUTE`), its run time, and the minutes of its
exercises (each checked exercise's ``minutes``, :data:`WRITTEN_MINUTES` for each written
answer); a lab path that does some parts and some exercises of a chapter plans the reading of
those parts (with the chapter's introduction and its unnumbered sections) and those
exercises.
"""

from __future__ import annotations

import math
import os
import re
import time
from collections.abc import Collection, Sequence
from pathlib import Path

import nbformat

from .student import default_notebooks_dir

__all__ = ["time_chapter", "time_chapters", "words_in", "words_by_part", "chapter_exercises",
           "planned_minutes", "WORDS_PER_MINUTE", "WRITTEN_MINUTES"]

WORDS_PER_MINUTE = 150
"""Reading speed of the plan (an estimate, not a measurement)."""
WRITTEN_MINUTES = 15
"""Minutes planned for a written answer (a markdown cell the instructor grades)."""
_PART = re.compile(r"^## (\d+)\. ", re.MULTILINE)


def words_in(notebook: nbformat.NotebookNode) -> int:
    """The words of the notebook's markdown cells (what a student reads)."""
    return sum(len(cell.source.split()) for cell in notebook.cells
               if cell.cell_type == "markdown")


def words_by_part(notebook: nbformat.NotebookNode) -> dict[int | None, int]:
    """The markdown words of each numbered part (``## N. ...`` headings) by N; None holds the
    rest: the introduction before part 1 and unnumbered sections (``## Exercises``)."""
    words: dict[int | None, int] = {None: 0}
    part: int | None = None
    for cell in notebook.cells:
        if cell.cell_type != "markdown":
            continue
        for line in cell.source.splitlines():
            if line.startswith("## "):
                found = _PART.match(line)
                part = int(found.group(1)) if found else None
            words[part] = words.get(part, 0) + len(line.split())
    return words


def chapter_exercises(notebook: nbformat.NotebookNode) -> list[tuple[str, int]]:
    """The chapter's exercises in the order it poses them, each (key, minutes planned): every
    exercise it checks (its ``minutes``) and every written answer (:data:`WRITTEN_MINUTES`,
    keyed by nbgrader's ``grade_id``)."""
    from .checker import CHECK_CALL, exercises

    known = exercises()
    found: list[tuple[str, int]] = []
    for cell in notebook.cells:
        meta = cell.metadata.get("nbgrader", {})
        if cell.cell_type == "markdown" and meta.get("solution") and meta.get("grade"):
            found.append((meta["grade_id"], WRITTEN_MINUTES))
        elif cell.cell_type == "code":
            for key in CHECK_CALL.findall(cell.source):
                if key not in {k for k, _ in found}:
                    found.append((key, known[key].minutes))
    return found


def planned_minutes(notebook: nbformat.NotebookNode, run_s: float,
                    parts: Collection[int] | None = None,
                    exercises: Collection[int] | None = None) -> int:
    """The minutes a lab plans for a chapter that runs in ``run_s`` seconds: reading the parts
    numbered in ``parts`` (None: all) with the introduction and unnumbered sections, running
    it, and doing the exercises numbered (from 1) in ``exercises`` (None: all)."""
    words = words_by_part(notebook)
    read = sum(n for part, n in words.items()
               if part is None or parts is None or part in parts)
    posed = chapter_exercises(notebook)
    done = [m for number, (_, m) in enumerate(posed, start=1)
            if exercises is None or number in exercises]
    return math.ceil(read / WORDS_PER_MINUTE) + math.ceil(run_s / 60) + sum(done)


def time_chapter(path: Path, timeout_s: int = 900) -> float:
    """Wall seconds to run ``path`` in a fresh kernel (its folder as working directory) with
    the environment of this process; the notebook on disk is not changed."""
    from nbclient import NotebookClient

    notebook = nbformat.read(path, as_version=4)
    start = time.perf_counter()
    NotebookClient(notebook, timeout=timeout_s, kernel_name="python3",
                   resources={"metadata": {"path": str(path.parent)}}).execute()
    return time.perf_counter() - start


def time_chapters(names: Sequence[str] = (), notebooks: Path | None = None,
                  timeout_s: int = 900) -> dict[str, float]:
    """Wall seconds of each chapter (all of ``notebooks``, or those whose file name starts
    with one of ``names``), run one after the other. Fast mode is switched off."""
    folder = Path(notebooks) if notebooks is not None else default_notebooks_dir()
    chapters = [p for p in sorted(folder.glob("*.ipynb"))
                if not names or any(p.name.startswith(n) for n in names)]
    if not chapters:
        raise ValueError(f"names = {list(names)!r} is invalid: expected chapter prefixes of "
                         f"the notebooks in '{folder}' (e.g. 05 or 05_qlearning)")
    saved = os.environ.pop("UAVIRL_FAST", None)
    try:
        return {p.name: time_chapter(p, timeout_s) for p in chapters}
    finally:
        if saved is not None:
            os.environ["UAVIRL_FAST"] = saved
