"""The lab guide's tables are the chapters' own numbers, and its paths fit their hours."""

from __future__ import annotations

import math
import re
from pathlib import Path

import nbformat
import pytest

from uavirl_edu.lab.timing import WORDS_PER_MINUTE, chapter_exercises, planned_minutes, words_in

NOTEBOOKS = Path(__file__).resolve().parents[2] / "notebooks"
GUIDE = (NOTEBOOKS / "README.md").read_text(encoding="utf-8")
PATHS = {"## A 2-hour lab": (120, 105), "## A 3-hour lab": (180, 160)}
"""Each path's heading: (its minutes, the most its chapters may plan)."""


def _table(heading: str) -> list[list[str]]:
    section = GUIDE.split(heading, 1)[1].split("\n## ", 1)[0]
    rows = [line for line in section.splitlines() if line.startswith("|")]
    return [[cell.strip() for cell in row.strip("|").split("|")] for row in rows[2:]]


def _numbers(text: str) -> set[int] | None:
    """'all' -> None; '1-3, 5' -> {1, 2, 3, 5}; '-' -> set()."""
    if text == "all":
        return None
    found: set[int] = set()
    for item in re.findall(r"\d+(?:-\d+)?", text):
        first, _, last = item.partition("-")
        found |= set(range(int(first), int(last or first) + 1))
    return found


def _chapter(name: str) -> nbformat.NotebookNode:
    (path,) = NOTEBOOKS.glob(f"{name}_*.ipynb")
    return nbformat.read(path, as_version=4)


RUN_S = {row[0].split("]")[0].strip("["): float(row[1])
         for row in _table("## Minutes per chapter")}


def test_the_chapter_table_holds_every_chapter_and_its_own_numbers() -> None:
    rows = _table("## Minutes per chapter")
    assert [row[0] for row in rows] == [f"[{p.stem}]({p.name})"
                                        for p in sorted(NOTEBOOKS.glob("*.ipynb"))]
    for name, run_s, words, read, exercises, total in rows:
        stem = name.split("]")[0].strip("[")
        notebook = nbformat.read(NOTEBOOKS / f"{stem}.ipynb", as_version=4)
        assert int(words.replace(",", "")) == words_in(notebook), stem
        assert int(read) == math.ceil(words_in(notebook) / WORDS_PER_MINUTE), stem
        assert int(exercises) == len(chapter_exercises(notebook)), stem
        assert int(total) == planned_minutes(notebook, float(run_s)), stem
        assert float(run_s) < 60, f"{stem} runs for {run_s} s"


@pytest.mark.parametrize("heading", PATHS)
def test_each_path_plans_its_chapters_within_its_hours(heading: str) -> None:
    length, most = PATHS[heading]
    rows = _table(heading)
    assert rows[0][0].startswith("0-")
    planned_in_all, end = 0, 0
    for slot, chapter, parts, exercises, planned, _skip in rows:
        start, stop = (int(t) for t in slot.split("-"))
        assert start == end, f"{slot} does not follow {end}"
        end = stop
        if not chapter.isdigit():
            assert planned == "", chapter
            continue
        minutes = planned_minutes(_chapter(chapter), RUN_S[next(s for s in RUN_S if
                                                                s.startswith(chapter))],
                                  _numbers(parts), _numbers(exercises))
        assert int(planned) == minutes, f"chapter {chapter}: the plan is {minutes} minutes"
        assert stop - start >= minutes, f"chapter {chapter} needs {minutes} minutes"
        planned_in_all += minutes
    assert end == length and planned_in_all <= most
    stated = re.search(r"The chapters plan (\d+) minutes", GUIDE.split(heading, 1)[1]
                       .split("\n## ", 1)[0])
    assert stated is None or int(stated.group(1)) == planned_in_all
