"""How long each chapter takes: run it top to bottom in a fresh kernel, at its defaults, and
time it (the lab guide's minutes; an instructor re-measures them on the lab's machines)."""

from __future__ import annotations

import os
import time
from collections.abc import Sequence
from pathlib import Path

import nbformat

from .student import default_notebooks_dir

__all__ = ["time_chapter", "time_chapters", "words_in"]


def words_in(notebook: nbformat.NotebookNode) -> int:
    """The words of the notebook's markdown cells (what a student reads)."""
    return sum(len(cell.source.split()) for cell in notebook.cells
               if cell.cell_type == "markdown")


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
