"""``lab grade``: a gradebook from submitted student copies, hidden tests run only there."""

from __future__ import annotations

import csv
from pathlib import Path

import nbformat
import pytest

from uavirl_edu.cli.main import main
from uavirl_edu.lab import check
from uavirl_edu.lab import checker
from uavirl_edu.lab.checker import CORRECT, NOT_SOLVED, WRONG, Exercise, equal, exercises
from uavirl_edu.lab.grading import (BY_HAND, NOT_A_CHAPTER, NOT_RUN, TIMED_OUT, grade_submissions,
                                    write_gradebook)
from uavirl_edu.lab.student import student_notebook, tag_for_nbgrader

NOTEBOOKS = Path(__file__).resolve().parents[2] / "notebooks"
CHAPTER = "01_simulator.ipynb"


def _student_copy(name: str = CHAPTER) -> nbformat.NotebookNode:
    return student_notebook(nbformat.read(NOTEBOOKS / name, as_version=4), name)


def _solved(student: nbformat.NotebookNode, name: str = CHAPTER) -> nbformat.NotebookNode:
    """The student copy with the instructor's solutions written into its solution cells."""
    solutions = {cell.metadata["nbgrader"]["grade_id"]: cell.source
                 for cell in nbformat.read(NOTEBOOKS / name, as_version=4).cells
                 if cell.metadata.get("nbgrader", {}).get("solution")}
    for cell in student.cells:
        grade_id = cell.metadata.get("nbgrader", {}).get("grade_id")
        if grade_id in solutions:
            cell.source = solutions[grade_id]
    return student


def _keys(chapter: int) -> list[str]:
    return [key for key, exercise in exercises().items() if exercise.chapter == chapter]


@pytest.fixture(scope="module")
def graded(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, list]:
    folder = tmp_path_factory.mktemp("submitted")
    for student, notebook in (("ada", _solved(_student_copy())), ("bob", _student_copy())):
        (folder / student).mkdir()
        nbformat.write(notebook, folder / student / CHAPTER)
    return folder, grade_submissions(folder, timeout_s=120)


def test_a_solved_copy_earns_every_point_and_a_blank_one_none(graded) -> None:
    folder, rows = graded
    by_student: dict[str, dict[tuple[str, str], str]] = {}
    for row in rows:
        by_student.setdefault(row.student_file, {})[(row.exercise, row.check)] = row.verdict
    keys = _keys(1)
    assert set(by_student) == {f"ada/{CHAPTER}", f"bob/{CHAPTER}"}
    for key in keys:
        assert by_student[f"ada/{CHAPTER}"][(key, "public")] == CORRECT
        assert by_student[f"bob/{CHAPTER}"][(key, "public")] == NOT_SOLVED
    hidden = [key for key in keys if exercises()[key].hidden_cases is not None]
    assert hidden and all(by_student[f"ada/{CHAPTER}"][(key, "hidden")] == CORRECT
                          for key in hidden)
    assert sum(r.points for r in rows if r.student_file.startswith("ada")) == len(
        [r for r in rows if r.student_file.startswith("ada")])
    assert sum(r.points for r in rows if r.student_file.startswith("bob")) == 0
    assert all(row.max_points == 1 for row in rows)


def test_the_gradebook_is_a_csv_with_one_row_per_check(graded, tmp_path: Path) -> None:
    _, rows = graded
    path = write_gradebook(rows, tmp_path / "gradebook.csv")
    with open(path, newline="", encoding="utf-8") as handle:
        table = list(csv.DictReader(handle))
    assert list(table[0]) == ["student_file", "exercise", "check", "verdict", "points",
                              "max_points"]
    assert len(table) == len(rows)
    assert {row["points"] for row in table} == {"0", "1"}


def test_a_student_edit_of_a_check_cell_is_undone(tmp_path: Path) -> None:
    student = _student_copy()
    for cell in student.cells:
        if cell.metadata.get("nbgrader", {}).get("locked"):
            cell.source = "verdict = None  # the student replaced the check"
    nbformat.write(student, tmp_path / CHAPTER)
    rows = grade_submissions(tmp_path, timeout_s=120)
    assert {row.verdict for row in rows if row.check == "public"} == {NOT_SOLVED}
    assert {row.verdict for row in rows if row.check == "hidden"} == {NOT_RUN}


def test_a_notebook_past_its_time_limit_is_graded_as_far_as_it_ran(tmp_path: Path) -> None:
    student = _solved(_student_copy())
    first_check = next(i for i, cell in enumerate(student.cells)
                       if cell.metadata.get("nbgrader", {}).get("locked"))
    student.cells.insert(first_check + 1, nbformat.v4.new_code_cell("import time\n"
                                                                   "time.sleep(600)"))
    nbformat.write(student, tmp_path / CHAPTER)
    rows = grade_submissions(tmp_path, timeout_s=20)
    verdicts = [(row.check, row.verdict) for row in rows]
    assert verdicts[:2] == [("public", CORRECT), ("hidden", CORRECT)]  # the first check cell
    assert verdicts[2:] and {verdict for _, verdict in verdicts[2:]} == {TIMED_OUT}


def test_hidden_checks_run_only_when_asked(monkeypatch, capsys) -> None:
    toy = Exercise(key="99-double", title="twice x", reference=lambda x, offset: 2 * x,
                   hint="x + x",
                   cases=[(1,), (2,)], hidden_cases=lambda offset: [(offset + 7,)],
                   inputs=("offset",), compare=equal())
    monkeypatch.setitem(checker._REGISTRY, toy.key, toy)

    def right_on_the_public_cases(x: int) -> int:
        return 2 * x if x < 5 else 0

    assert check("99-double", right_on_the_public_cases, offset=3).solved
    verdict = check("99-double", right_on_the_public_cases, hidden=True, offset=3)
    assert (verdict.status, verdict.hidden) == (WRONG, True)
    assert "[not yet right] 99-double (hidden checks): called with (10,)" in verdict.message
    assert check("99-double", lambda x: x + x, hidden=True, offset=3).solved
    with pytest.raises(ValueError, match="hidden = True is invalid for '02-average-path-loss'"):
        check("02-average-path-loss", lambda *args: 0, hidden=True)


def test_the_verdicts_go_to_the_grade_log(tmp_path: Path, monkeypatch) -> None:
    log = tmp_path / "log.jsonl"
    monkeypatch.setenv("UAVIRL_GRADE_LOG", str(log))
    check("01-joint-action", lambda move, power: -1)
    assert log.read_text().strip() == ('{"key": "01-joint-action", "status": "%s", '
                                       '"hidden": false}' % WRONG)


def test_bad_submissions_are_refused_before_anything_runs(tmp_path: Path) -> None:
    with pytest.raises(ValueError, match="holds no notebook"):
        grade_submissions(tmp_path)
    (tmp_path / "essay.ipynb").write_text("{}")
    with pytest.raises(ValueError, match="none of its notebooks is a chapter"):
        grade_submissions(tmp_path)
    with pytest.raises(ValueError, match="timeout_s = 0 is invalid"):
        grade_submissions(tmp_path, timeout_s=0)
    with pytest.raises(ValueError, match="is invalid: expected a folder holding the submitted"):
        grade_submissions(tmp_path / "missing")


def test_a_stray_notebook_is_skipped_and_a_chapter_edited_since_is_graded_by_its_own_tests(
        tmp_path: Path) -> None:
    instructor = tmp_path / "notebooks"
    instructor.mkdir()
    chapter = nbformat.read(NOTEBOOKS / CHAPTER, as_version=4)
    chapter.cells.insert(1, nbformat.v4.new_markdown_cell("A note added after the hand-out."))
    tag_for_nbgrader(chapter, CHAPTER[:-6])  # every grade_id after the new cell moves by one
    nbformat.write(chapter, instructor / CHAPTER)
    submitted = tmp_path / "submitted"
    submitted.mkdir()
    nbformat.write(_solved(_student_copy()), submitted / CHAPTER)
    nbformat.write(nbformat.v4.new_notebook(), submitted / "Untitled.ipynb")
    rows = grade_submissions(submitted, instructor, timeout_s=120)
    assert [(r.student_file, r.verdict) for r in rows if r.student_file == "Untitled.ipynb"] == [
        ("Untitled.ipynb", NOT_A_CHAPTER)]
    graded = [r for r in rows if r.student_file == CHAPTER]
    assert graded and {r.verdict for r in graded} == {CORRECT}
    assert {r.exercise for r in graded} == set(_keys(1))


def test_a_written_answer_is_left_to_the_instructor(tmp_path: Path) -> None:
    name = "12_capstone.ipynb"
    chapter = nbformat.read(NOTEBOOKS / name, as_version=4)
    written = [c.metadata["nbgrader"]["grade_id"] for c in chapter.cells
               if c.cell_type == "markdown" and c.metadata.get("nbgrader", {}).get("solution")]
    assert written
    blank = nbformat.v4.new_notebook(cells=[nbformat.v4.new_code_cell("pass")])
    nbformat.write(blank, tmp_path / name)
    rows = grade_submissions(tmp_path, timeout_s=60)
    by_hand = [row for row in rows if row.check == "written"]
    assert [row.exercise for row in by_hand] == written
    assert all(row.verdict == BY_HAND and row.points is None for row in by_hand)


def test_the_command_prints_each_total_and_writes_the_gradebook(
        graded, tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    folder, rows = graded
    out = tmp_path / "book.csv"
    assert main(["lab", "grade", str(folder), "--out", str(out), "--timeout", "120"]) == 0
    printed = capsys.readouterr().out
    assert f"ada/{CHAPTER}: {len(rows) // 2}/{len(rows) // 2} points" in printed
    assert f"bob/{CHAPTER}: 0/{len(rows) // 2} points" in printed
    assert out.exists()
