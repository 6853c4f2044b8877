"""The lab kit: the checker's verdicts, the student versions and the `lab` command."""

from __future__ import annotations

import json
import math
import re
from pathlib import Path

import nbformat
import numpy as np
import pytest

from uavirl_edu import lab
from uavirl_edu.sim.channel import los_probability
from uavirl_edu.cli.main import main
from uavirl_edu.lab.checker import (CORRECT, MALFORMED, NOT_SOLVED, WRONG, Exercise, close, equal,
                                    register)
from uavirl_edu.lab.student import student_guide, student_notebook, write_student_versions

NOTEBOOKS = Path(__file__).resolve().parents[2] / "notebooks"


def _eq3(theta: float, c1: float, c2: float) -> float:
    return 1.0 / (1.0 + c1 * np.exp(-c2 * (theta - c1)))


def test_a_right_function_is_correct(capsys: pytest.CaptureFixture[str]) -> None:
    verdict = lab.check("02-los-probability", _eq3)
    assert verdict.solved and verdict.status == CORRECT
    assert "[correct]" in capsys.readouterr().out


@pytest.mark.parametrize("answer, status, says", [
    (lambda t, c1, c2: 1.0 / (1.0 + c1 * np.exp(-c2 * t)), WRONG, "not the reference value"),
    (lambda t, c1, c2: "high", MALFORMED, "expected a real number, got str"),
    (lambda t, c1, c2: [0.1, 0.2], MALFORMED, "got shape (2,)"),
    (lambda t: t, MALFORMED, "raised TypeError"),
    (lambda t, c1, c2: t / 0.0 if False else 1 / 0, MALFORMED, "raised ZeroDivisionError"),
    (0.5, MALFORMED, "expected a function, got float"),
    (None, NOT_SOLVED, "not solved yet"),
    (..., NOT_SOLVED, "not solved yet"),
])
def test_a_wrong_or_malformed_answer_gets_a_verdict_and_a_hint(
        answer: object, status: str, says: str, capsys: pytest.CaptureFixture[str]) -> None:
    verdict = lab.check("02-los-probability", answer)
    printed = capsys.readouterr().out
    assert verdict.status == status and not verdict.solved
    assert says in printed and "Traceback" not in printed
    if status in (WRONG, MALFORMED):
        assert "Hint:" in printed


def test_a_stub_that_raises_not_implemented_is_not_solved_yet() -> None:
    def stub(theta: float, c1: float, c2: float) -> float:
        raise NotImplementedError()
    assert lab.check("02-los-probability", stub).status == NOT_SOLVED


class _Hostile:
    """An answer whose conversions and repr all raise."""

    def __array__(self, *args, **kwargs):
        raise RuntimeError("no array")

    def __float__(self):
        raise RuntimeError("no float")

    def __repr__(self):
        raise RuntimeError("no repr")


@pytest.mark.parametrize("answer", [np.array([[8, 4], [8, 4]]), np.array(5), _Hostile()],
                         ids=["2-d array", "0-d array", "hostile object"])
def test_an_answer_that_cannot_be_compared_is_malformed_not_a_traceback(answer) -> None:
    from uavirl_edu.sim.env import UAVEnv
    assert lab.check("01-always-north", answer, env=UAVEnv()).status == MALFORMED
    if isinstance(answer, _Hostile):
        assert lab.check("02-los-probability", lambda *args: answer).status == MALFORMED


@pytest.mark.parametrize("kind", ["complex", "numeric string", "masked", "bool"])
def test_close_is_not_fooled_by_type(kind: str) -> None:
    def answer(angle: float, c1: float, c2: float):
        right = float(los_probability(angle, c1, c2))
        return {"complex": complex(right, 0.0), "numeric string": str(right),
                "masked": np.ma.masked_all(()), "bool": right > 0.5}[kind]
    assert lab.check("02-los-probability", answer).status == MALFORMED
    assert lab.check("02-los-probability", lambda a, c1, c2: float(los_probability(a, c1, c2))
                     ).status == CORRECT


def test_value_answers_compare_shape_and_entries() -> None:
    exercise = register(Exercise(
        key="99-test-array", title="an array", hint="it is eq. (3) on a grid",
        reference=lambda grid: los_probability(grid, 9.61, 0.16), inputs=("grid",)))
    grid = np.linspace(0, 90, 7)
    right = los_probability(grid, 9.61, 0.16)
    assert lab.check(exercise.key, right, grid=grid).solved
    off = right.copy()
    off[3] += 0.1
    verdict = lab.check(exercise.key, off, grid=grid)
    assert verdict.status == WRONG and "index (3,)" in verdict.message
    assert lab.check(exercise.key, right[:3], grid=grid).status == MALFORMED
    assert lab.check(exercise.key, "abc", grid=grid).status == MALFORMED
    nan = right.copy()
    nan[0] = np.nan
    assert "NaN" in lab.check(exercise.key, nan, grid=grid).message


def test_equal_compares_integers_and_sequences() -> None:
    compare = equal()
    assert compare(3, 3) is None and compare(np.int64(3), 3) is None
    assert compare(4, 3)[0] == WRONG
    assert compare(True, 1)[0] == MALFORMED
    assert compare("3", 3)[0] == MALFORMED
    assert compare([0, 1, 2], [0, 1, 2]) is None
    assert compare([0, 2, 2], [0, 1, 2]) == (WRONG, "item 1 differs: you have 2")
    assert compare([0, 1], [0, 1, 2])[0] == MALFORMED
    assert compare(5, [0, 1])[0] == MALFORMED
    assert close()(1.0 + 1e-12, 1.0) is None


def test_unknown_keys_and_missing_inputs_name_what_is_allowed() -> None:
    with pytest.raises(ValueError, match=r"key = 'no-such'.*02-los"):
        lab.check("no-such", 1)
    register(Exercise(key="99-test-inputs", title="t", hint="h", reference=lambda mdp: 1,
                      inputs=("mdp",)))
    with pytest.raises(ValueError, match=r"missing mdp"):
        lab.check("99-test-inputs", 1)
    with pytest.raises(ValueError, match=r"key = 'bad'"):
        register(Exercise(key="bad", title="t", hint="h", reference=lambda: 1))
    with pytest.raises(ValueError, match=r"already registered"):
        register(Exercise(key="02-los-probability", title="t", hint="h", reference=lambda: 1))


def _notebook(*sources: str, markdown: str = "") -> nbformat.NotebookNode:
    cells = [nbformat.v4.new_code_cell(s) for s in sources]
    if markdown:
        cells.append(nbformat.v4.new_markdown_cell(markdown))
    for cell in cells:
        if cell.cell_type == "code":
            cell.outputs = [nbformat.v4.new_output("stream", text="stored")]
            cell.execution_count = 3
    return nbformat.v4.new_notebook(cells=cells)


def test_the_student_version_removes_solutions_and_hidden_tests() -> None:
    source = _notebook(
        "x = None\n### BEGIN SOLUTION\nx = 42\n### END SOLUTION",
        "def f(t):\n    ### BEGIN SOLUTION\n    return 2 * t\n    ### END SOLUTION",
        'v = check(x)\n"""# BEGIN HIDDEN TESTS"""\nassert v.solved\n"""# END HIDDEN TESTS"""',
        markdown="Why?\n\n### BEGIN SOLUTION\nBecause.\n### END SOLUTION")
    student = student_notebook(source)
    code = [cell.source for cell in student.cells]
    assert code[0] == "x = None\n# YOUR CODE HERE"
    assert code[1] == "def f(t):\n    # YOUR CODE HERE\n    raise NotImplementedError()"
    assert code[2] == "v = check(x)"
    assert code[3] == "Why?\n\nYOUR ANSWER HERE"
    assert all(not c.get("outputs") and c.get("execution_count") is None
               for c in student.cells if c.cell_type == "code")
    assert source.cells[0].source.endswith("### END SOLUTION")  # the original is untouched
    source.metadata["widgets"] = {"state": "of the solved run"}
    assert "widgets" not in student_notebook(source).metadata


@pytest.mark.parametrize("source, problem", [
    ("### BEGIN SOLUTION\nx = 1", "never closed"),
    ("x = 1\n### END SOLUTION", "without"),
    ("### BEGIN SOLUTION\n### BEGIN SOLUTION\n### END SOLUTION", "inside another"),
    ("# between `### BEGIN SOLUTION` and `### END SOLUTION`", "nbgrader would take it"),
    ("x = 1  ### END SOLUTION", "alone"),
])
def test_unbalanced_markers_name_the_notebook_and_cell(source: str, problem: str) -> None:
    with pytest.raises(ValueError, match=rf"ch\.ipynb, cell 0.*{problem}"):
        student_notebook(_notebook(source), "ch.ipynb")


def test_write_student_versions_writes_every_chapter_or_nothing(tmp_path: Path) -> None:
    written = write_student_versions(tmp_path / "student")
    chapters = sorted(p.name for p in NOTEBOOKS.glob("*.ipynb"))
    assert sorted(p.name for p in written) == chapters
    markers = {"### BEGIN SOLUTION", "### END SOLUTION", '"""# BEGIN HIDDEN TESTS"""',
               '"""# END HIDDEN TESTS"""'}
    for path in written:
        for cell in nbformat.read(path, as_version=4).cells:
            assert not markers & {line.strip() for line in cell.source.splitlines()}
    broken = tmp_path / "broken"
    broken.mkdir()
    nbformat.write(_notebook("### BEGIN SOLUTION"), broken / "01_x.ipynb")
    with pytest.raises(ValueError, match="never closed"):
        write_student_versions(tmp_path / "out", broken)
    assert not (tmp_path / "out").exists()
    with pytest.raises(ValueError, match=r"notebooks = .*folder.*\*\.ipynb"):
        write_student_versions(tmp_path / "out", tmp_path / "missing")


def test_the_students_guide_leaves_out_the_instructors_sections(tmp_path: Path) -> None:
    text = ("# Guide\nintro\n## Before the lab (instructor)\nsecret 1\n### detail\nsecret 2\n"
            "## Paths\nshared\n## Notes (Instructor)\nsecret 3\n")
    assert student_guide(text) == "# Guide\nintro\n## Paths\nshared\n"
    guide = (NOTEBOOKS / "README.md").read_text(encoding="utf-8")
    instructor = [line for line in guide.splitlines()
                  if line.startswith("## ") and "(instructor)" in line.lower()]
    assert instructor, "the lab guide has no instructor section"
    write_student_versions(tmp_path / "lab")
    copy = (tmp_path / "lab" / "README.md").read_text(encoding="utf-8")
    assert copy == student_guide(guide)
    assert not any(line in copy for line in instructor)


def test_a_second_write_never_replaces_a_students_notebook(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "lab"
    write_student_versions(out)
    edited = out / "03_features_and_expert.ipynb"
    edited.write_text(edited.read_text() + " ")  # the student's work
    before = edited.read_bytes()
    with pytest.raises(ValueError, match=r"out = .* already holds 00_overview.ipynb, .*"
                                         r"03_features_and_expert.ipynb.*force"):
        write_student_versions(out)
    assert edited.read_bytes() == before
    assert main(["lab", "student", "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert "--out = " in err and "--force" in err and len(err.strip().splitlines()) == 1
    assert edited.read_bytes() == before
    assert main(["lab", "student", "--out", str(out), "--force"]) == 0
    assert edited.read_bytes() != before


def test_the_lab_command(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["lab", "student", "--out", str(tmp_path / "s")]) == 0
    assert "student notebooks" in capsys.readouterr().out
    assert (tmp_path / "s" / "00_overview.ipynb").exists()
    assert main(["lab", "list"]) == 0
    listed = capsys.readouterr().out
    assert all(key in listed for key in lab.exercises())
    assert main(["lab", "data", "--only", "nothing-like-this"]) == 2
    assert "only = 'nothing-like-this' is invalid" in capsys.readouterr().err
    (tmp_path / "file").write_text("x")
    assert main(["lab", "student", "--out", str(tmp_path / "file")]) == 2
    assert "--out" in capsys.readouterr().err


def test_stored_results_are_json_and_name_their_rebuild_command(tmp_path: Path) -> None:
    from uavirl_edu.lab.stored import STORED_DIR, build_stored, load_stored, stored_builders
    for path in sorted(STORED_DIR.glob("*.json")):
        assert path.stem in stored_builders(), f"{path.name} has no builder"
        json.loads(path.read_text(encoding="utf-8"))
    with pytest.raises(ValueError, match=r"lab data --only 99-none"):
        load_stored("99-none")
    for name in ("../../../etc/evil", "05-x/../../y", "05-X", None, 123, "05-a.json"):
        with pytest.raises(ValueError, match=rf"name = {re.escape(repr(name))} is invalid"):
            load_stored(name)
    with pytest.raises(ValueError, match=r"only = '99-none' is invalid"):
        build_stored("99-none", tmp_path)


def test_every_key_a_chapter_checks_is_registered_and_every_exercise_is_checked() -> None:
    checked: dict[str, str] = {}
    for path in sorted(NOTEBOOKS.glob("*.ipynb")):
        for cell in nbformat.read(path, as_version=4).cells:
            for key in re.findall(r"lab\.check\(\s*\"([^\"]+)\"", cell.source):
                checked[key] = path.name
    registered = {k for k in lab.exercises() if not k.startswith("99-")}
    assert set(checked) == registered
    for key, name in checked.items():
        assert name.startswith(key[:2]), f"{key} is checked in {name}"


def test_lab_time_runs_a_chapter_and_refuses_an_unknown_one(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    nbformat.write(_notebook("x = 1 + 1", markdown="three words here"), tmp_path / "01_a.ipynb")
    assert main(["lab", "time", "01", "--notebooks", str(tmp_path)]) == 0
    row = [c.strip() for c in capsys.readouterr().out.splitlines()[2].strip("|").split("|")]
    assert row[0] == "[01_a](01_a.ipynb)" and float(row[1]) >= 0 and row[2:] == [
        "3", "1", "0", str(1 + max(1, math.ceil(float(row[1]) / 60)))]
    assert main(["lab", "time", "77", "--notebooks", str(tmp_path)]) == 2
    assert "names = ['77'] is invalid" in capsys.readouterr().err
