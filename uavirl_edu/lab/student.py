'''Student versions of the chapters, with nbgrader's markers (nbformat only).

In a code cell, the lines from ``### BEGIN SOLUTION`` to ``### END SOLUTION`` become
``# YOUR CODE HERE`` at the marker's indentation; inside a function body (an indented marker)
``raise NotImplementedError()`` follows, as nbgrader writes it, and the checker reads that
as "not solved yet". A top-level solution sets names that the cell has set to ``None``
before the marker, so a student version runs top to bottom. The lines from
``"""# BEGIN HIDDEN TESTS"""`` to ``"""# END HIDDEN TESTS"""`` (or ``...""";``, which
IPython does not echo) are removed. In a markdown
cell a solution region becomes ``YOUR ANSWER HERE``. Outputs, execution counts and the saved
widget state are cleared. As in nbgrader, any line holding a marker's text is a marker: one
that is not the marker line alone (prose that mentions it) is refused.

The chapters' other files (the lab guide) are copied without the sections meant for the
instructor: a level-2 heading that holds "(instructor)" starts one, the next level-2 heading
ends it.
'''

from __future__ import annotations

from pathlib import Path

import nbformat

from .._internal.atomic_files import atomic_folder

__all__ = ["student_notebook", "student_guide", "write_student_versions", "default_notebooks_dir",
           "tag_for_nbgrader", "INSTRUCTOR",
           "BEGIN_SOLUTION", "END_SOLUTION", "BEGIN_HIDDEN", "END_HIDDEN"]

BEGIN_SOLUTION, END_SOLUTION = "### BEGIN SOLUTION", "### END SOLUTION"
BEGIN_HIDDEN, END_HIDDEN = '"""# BEGIN HIDDEN TESTS"""', '"""# END HIDDEN TESTS"""'
_TEXT = {BEGIN_SOLUTION: "BEGIN SOLUTION", END_SOLUTION: "END SOLUTION",
         BEGIN_HIDDEN: "BEGIN HIDDEN TESTS", END_HIDDEN: "END HIDDEN TESTS"}
"""The text nbgrader looks for: any line holding it is a marker to nbgrader."""


INSTRUCTOR = "(instructor)"
"""The mark of a lab-guide section the student versions leave out (in its ``## `` heading)."""


def student_guide(text: str) -> str:
    """The markdown ``text`` without its instructor sections (level-2 headings holding
    :data:`INSTRUCTOR`, each up to the next level-2 heading)."""
    kept, skipping = [], False
    for line in text.splitlines(keepends=True):
        if line.startswith("## "):
            skipping = INSTRUCTOR in line.lower()
        if not skipping:
            kept.append(line)
    return "".join(kept)


def default_notebooks_dir() -> Path:
    """The ``notebooks/`` folder of this clone (the package installed from a clone)."""
    return Path(__file__).resolve().parents[2] / "notebooks"


def _strip(source: str, begin: str, end: str, stub: list[str] | None, where: str) -> str:
    lines, out, inside, indent = source.splitlines(), [], False, ""
    for number, line in enumerate(lines, start=1):
        if _TEXT[begin] in line:
            if line.strip().rstrip(";").rstrip() != begin:
                raise ValueError(f"{where}, line {number}: {line.strip()!r} holds the marker "
                                 f"text {_TEXT[begin]!r}; nbgrader would take it for a marker, "
                                 f"so write the marker line as {begin!r} alone (a \";\" may "
                                 "follow) and reword prose that mentions it")
        if _TEXT[end] in line and line.strip().rstrip(";").rstrip() != end:
            raise ValueError(f"{where}, line {number}: {line.strip()!r} holds the marker text "
                             f"{_TEXT[end]!r}; write the marker line as {end!r} alone")
        marker = line.strip().rstrip(";").rstrip()  # a ";" keeps a closing string unshown
        if marker == begin:
            if inside:
                raise ValueError(f"{where}, line {number}: {begin!r} inside another one")
            inside, indent = True, line[:len(line) - len(line.lstrip())]
            if stub is not None:
                out.extend(indent + text for text in (stub if indent else stub[:1]))
        elif marker == end:
            if not inside:
                raise ValueError(f"{where}, line {number}: {end!r} without {begin!r}")
            inside = False
        elif not inside:
            out.append(line)
    if inside:
        raise ValueError(f"{where}: {begin!r} is never closed by {end!r}")
    return "\n".join(out)


def _has_marker(source: str, marker: str) -> bool:
    return any(_TEXT[marker] in line for line in source.splitlines())


def tag_for_nbgrader(notebook: nbformat.NotebookNode, name: str) -> int:
    """Give each solution cell and each check cell with hidden tests nbgrader's cell metadata
    (schema 3), so ``nbgrader generate_assignment`` takes the chapter as it is: a code cell
    with a solution region is a solution cell, a markdown one a manually graded answer (1
    point), a code cell with hidden tests an autograder test (1 point). Returns the cells
    tagged; ids are ``<name>-cell-<index>``."""
    tagged = 0
    for index, cell in enumerate(notebook.cells):
        solution = _has_marker(cell.source, BEGIN_SOLUTION)
        test = cell.cell_type == "code" and _has_marker(cell.source, BEGIN_HIDDEN)
        if not (solution or test):
            cell.metadata.pop("nbgrader", None)
            continue
        graded = test or cell.cell_type == "markdown"
        cell.metadata["nbgrader"] = {
            "grade": graded, "grade_id": f"{name}-cell-{index}", "locked": test,
            "schema_version": 3, "solution": solution, "task": False,
            **({"points": 1} if graded else {})}
        tagged += 1
    return tagged


def student_notebook(notebook: nbformat.NotebookNode, name: str = "notebook"
                     ) -> nbformat.NotebookNode:
    """A copy of ``notebook`` with the solutions and hidden tests removed, outputs cleared.

    Unbalanced markers raise ``ValueError`` naming the notebook and the cell.
    """
    student = nbformat.from_dict(notebook)
    student.metadata.pop("widgets", None)  # the saved widget state of the solved run
    for index, cell in enumerate(student.cells):
        where = f"{name}, cell {index}"
        if cell.cell_type == "code":
            source = _strip(cell.source, BEGIN_HIDDEN, END_HIDDEN, None, where)
            cell.source = _strip(source, BEGIN_SOLUTION, END_SOLUTION,
                                 ["# YOUR CODE HERE", "raise NotImplementedError()"], where)
            cell.outputs, cell.execution_count = [], None
        elif cell.cell_type == "markdown":
            cell.source = _strip(cell.source, BEGIN_SOLUTION, END_SOLUTION,
                                 ["YOUR ANSWER HERE"], where)
    return student


def write_student_versions(out: str | Path, notebooks: str | Path | None = None, *,
                           force: bool = False) -> list[Path]:
    """Write the student version of every chapter of ``notebooks`` (default: this clone's)
    into ``out``, with the chapters' other files (the lab guide, its instructor sections
    left out: :func:`student_guide`); all or nothing
    (:func:`~uavirl_edu._internal.atomic_files.atomic_folder`). Returns the notebooks written.

    A student's work is never replaced by accident: when ``out`` already holds a file this
    would write, it raises ValueError naming the files, before anything is written, unless
    ``force`` is True. Other files in ``out`` are kept.
    """
    source = Path(notebooks) if notebooks is not None else default_notebooks_dir()
    chapters = sorted(source.glob("*.ipynb")) if source.is_dir() else []
    if not chapters:
        raise ValueError(f"notebooks = '{source}' is invalid: expected a folder holding the "
                         "chapters (*.ipynb)")
    guides = sorted(source.glob("*.md"))
    present = sorted(path.name for path in (*chapters, *guides)
                     if (Path(out) / path.name).exists())
    if present and not force:
        raise ValueError(f"out = '{out}' is invalid: it already holds {', '.join(present)}, "
                         "which a student may have edited (expected a new folder, or "
                         "force = True / --force to replace them)")
    student_versions = {path.name: student_notebook(nbformat.read(path, as_version=4),
                                                   path.name) for path in chapters}
    written = []
    with atomic_folder(out) as staging:
        for other in guides:
            (staging / other.name).write_text(student_guide(other.read_text(encoding="utf-8")),
                                              encoding="utf-8")
        for file_name, notebook in student_versions.items():
            nbformat.write(notebook, staging / file_name)
            written.append(Path(out) / file_name)
    return written
