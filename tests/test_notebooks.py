"""The chapters as a lab kit: objectives, checked exercises, student versions that run,
stored outputs that need no internet and show a picture where widgets cannot run."""

from __future__ import annotations

import json
import os
import re
from pathlib import Path

import nbformat
import pytest
from nbclient import NotebookClient

from uavirl_edu.lab.checker import CHECK_CALL, GRADE_LOG, LOG_ANSWERS
from uavirl_edu.lab.student import (BEGIN_HIDDEN, BEGIN_SOLUTION, tag_for_nbgrader,
                                    write_student_versions)

NOTEBOOKS = Path(__file__).resolve().parents[1] / "notebooks"
CHAPTERS = sorted(NOTEBOOKS.glob("*.ipynb"))
WIDGET = "application/vnd.jupyter.widget-view+json"
CHECK = CHECK_CALL


def _cells(path: Path) -> list[nbformat.NotebookNode]:
    return nbformat.read(path, as_version=4).cells


@pytest.mark.parametrize("path", CHAPTERS, ids=lambda p: p.stem)
def test_each_chapter_states_objectives_and_prerequisites(path: Path) -> None:
    top = "\n".join(cell.source for cell in _cells(path)[:3] if cell.cell_type == "markdown")
    assert "Learning objectives" in top and "Prerequisites" in top
    objectives = top.split("Learning objectives", 1)[1].split("Prerequisites", 1)[0]
    assert 3 <= len(re.findall(r"^\s*(?:[-*]|\d+\.) ", objectives, flags=re.MULTILINE)) <= 5


@pytest.mark.parametrize("path", [p for p in CHAPTERS if 1 <= int(p.name[:2]) <= 9],
                         ids=lambda p: p.stem)
def test_chapters_01_to_09_hold_2_to_4_checked_exercises(path: Path) -> None:
    keys = [key for cell in _cells(path) for key in CHECK.findall(cell.source)]
    assert 2 <= len(set(keys)) <= 4, keys


@pytest.mark.parametrize("path", CHAPTERS, ids=lambda p: p.stem)
def test_every_check_has_a_solution_above_it_and_a_hidden_test(path: Path) -> None:
    cells = _cells(path)
    for index, cell in enumerate(cells):
        if cell.cell_type != "code" or not CHECK.search(cell.source):
            continue
        assert BEGIN_HIDDEN in cell.source and "assert verdict.solved" in cell.source, (
            f"cell {index}: the check has no hidden test")
        since_last_check = []
        for previous in reversed(cells[:index]):
            if previous.cell_type == "code" and CHECK.search(previous.source):
                break
            since_last_check.append(previous.source)
        assert any(BEGIN_SOLUTION in source for source in since_last_check), (
            f"cell {index}: no solution region between the previous check and this one")


def test_every_exercise_with_hidden_cases_runs_them_in_its_hidden_test_asserted() -> None:
    from uavirl_edu.lab import exercises
    sources = {key: cell.source for path in CHAPTERS for cell in _cells(path)
               if cell.cell_type == "code" for key in CHECK.findall(cell.source)}
    for key, exercise in exercises().items():
        if exercise.hidden_cases is None or key.startswith("99-"):
            continue
        source = sources[key]
        hidden = source.split(BEGIN_HIDDEN, 1)[1]
        assert re.search(rf"hidden_verdict = lab\.check\(\s*\"{key}\".*hidden=True", hidden,
                         flags=re.DOTALL), key
        assert "assert hidden_verdict.solved" in hidden, key


@pytest.mark.parametrize("path", CHAPTERS, ids=lambda p: p.stem)
def test_solution_and_check_cells_carry_nbgraders_metadata(path: Path) -> None:
    stored = nbformat.read(path, as_version=4)
    tagged = nbformat.read(path, as_version=4)
    tag_for_nbgrader(tagged, path.stem)
    assert [c.metadata.get("nbgrader") for c in stored.cells] == [
        c.metadata.get("nbgrader") for c in tagged.cells], (
        "run uavirl_edu.lab.student.tag_for_nbgrader on the chapter")


def test_tagging_marks_solutions_tests_and_written_answers() -> None:
    notebook = nbformat.v4.new_notebook(cells=[
        nbformat.v4.new_code_cell("x = None\n### BEGIN SOLUTION\nx = 1\n### END SOLUTION"),
        nbformat.v4.new_code_cell('v = 1\n"""# BEGIN HIDDEN TESTS"""\nassert v\n'
                                  '"""# END HIDDEN TESTS""";'),
        nbformat.v4.new_markdown_cell("### BEGIN SOLUTION\nBecause.\n### END SOLUTION"),
        nbformat.v4.new_markdown_cell("Plain prose."),
    ])
    assert tag_for_nbgrader(notebook, "ch") == 3
    meta = [c.metadata.get("nbgrader") for c in notebook.cells]
    assert meta[0]["solution"] and not meta[0]["grade"] and not meta[0]["locked"]
    assert meta[1]["grade"] and meta[1]["locked"] and meta[1]["points"] == 1
    assert meta[2]["solution"] and meta[2]["grade"] and meta[3] is None
    assert len({m["grade_id"] for m in meta[:3]}) == 3


def _output_urls(output: nbformat.NotebookNode) -> list[str]:
    urls = []
    for mime, data in output.get("data", {}).items():
        if mime.startswith("image/") or mime == "text/plain":
            continue
        text = data if isinstance(data, str) else str(data)
        text = re.sub(r"<a\s[^>]*href=\"https?://[^\"]*\"", "", text)  # a link in text
        text = re.sub(r"\]\(https?://[^)]*\)", "]", text)  # a markdown link
        urls += re.findall(r"https?://[^\s\"'<>)]+", text)
    return urls


@pytest.mark.parametrize("path", CHAPTERS, ids=lambda p: p.stem)
def test_stored_outputs_load_nothing_from_the_internet(path: Path) -> None:
    urls = [url for cell in _cells(path) if cell.cell_type == "code"
            for output in cell.outputs for url in _output_urls(output)]
    assert urls == []


@pytest.mark.parametrize("path", CHAPTERS, ids=lambda p: p.stem)
def test_every_stored_widget_carries_a_picture_for_static_viewers(path: Path) -> None:
    for index, cell in enumerate(_cells(path)):
        for output in cell.get("outputs", []):
            if WIDGET in output.get("data", {}):
                assert "image/png" in output["data"], f"cell {index}: a widget without picture"


@pytest.fixture(scope="module")
def student_folder(tmp_path_factory: pytest.TempPathFactory) -> Path:
    folder = tmp_path_factory.mktemp("student") / "lab"
    write_student_versions(folder)
    return folder


def _shown(cell: nbformat.NotebookNode) -> str:
    """Everything a code cell's outputs show: streams, text, markdown and HTML."""
    parts = []
    for output in cell.get("outputs", []):
        parts.append(output.get("text", ""))
        data = output.get("data", {})
        parts += [str(data.get(kind, "")) for kind in ("text/plain", "text/markdown",
                                                        "text/html")]
    return "\n".join(parts)


def _spoilers(notebook: nbformat.NotebookNode, log: list[dict]) -> list[str]:
    """Each place where a cell before an exercise's check shows its answer or uses the
    function that computes it: outputs since the previous check, code since the start."""
    checks = [i for i, cell in enumerate(notebook.cells)
              if cell.cell_type == "code" and CHECK.search(cell.source)]
    public = [entry for entry in log if not entry["hidden"]]
    found, previous = [], -1
    for index, entry in zip(checks, public):
        for before in range(index):
            cell = notebook.cells[before]
            if cell.cell_type != "code":
                continue
            for name in entry["names"]:
                if re.search(rf"\b{re.escape(name)}\b", cell.source):
                    found.append(f"{entry['key']}: cell {before} uses {name}")
            if before > previous:
                for text in entry["printed"]:
                    if re.search(rf"(?<![\w.]){re.escape(text)}(?![\w]|\.\d)", _shown(cell)):
                        found.append(f"{entry['key']}: cell {before} shows {text!r}")
        previous = index
    return found


@pytest.mark.parametrize("name", [p.name for p in CHAPTERS], ids=lambda n: n[:-6])
def test_the_student_version_runs_every_check_is_not_solved_yet_and_no_answer_shows_early(
        name: str, student_folder: Path, monkeypatch: pytest.MonkeyPatch,
        tmp_path: Path) -> None:
    monkeypatch.setenv("UAVIRL_FAST", os.environ.get("UAVIRL_FAST", "1"))
    log = tmp_path / "verdicts.jsonl"
    monkeypatch.setenv(GRADE_LOG, str(log))
    monkeypatch.setenv(LOG_ANSWERS, "1")
    notebook = nbformat.read(student_folder / name, as_version=4)
    NotebookClient(notebook, timeout=900, kernel_name="python3",
                   resources={"metadata": {"path": str(student_folder)}}).execute()
    for index, cell in enumerate(notebook.cells):
        if cell.cell_type == "code" and CHECK.search(cell.source):
            printed = "".join(o.get("text", "") for o in cell.outputs
                              if o.get("output_type") == "stream")
            assert printed.count("[not solved yet]") == len(CHECK.findall(cell.source)), (
                f"cell {index}: {printed!r}")
    entries = [json.loads(line) for line in log.read_text().splitlines()] if log.exists() else []
    assert _spoilers(notebook, entries) == []
