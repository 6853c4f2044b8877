"""lab.experiment_file.load_results: a file that is not a results.json is a ValueError naming
it."""

import json
from pathlib import Path

import pytest

from uavirl_edu.lab.experiment_file import load_results

VALID = {"format": "uavirl_edu.results", "version": 1, "config": {}, "claims": [],
         "channels": {}}


def write(tmp_path, text: str):
    path = tmp_path / "results.json"
    path.write_text(text, encoding="utf-8")
    return path


def test_a_results_document_loads(tmp_path):
    assert load_results(write(tmp_path, json.dumps(VALID))) == VALID


@pytest.mark.parametrize("text, message", [
    ("[1, 2]", "got a JSON array instead of an object"),
    ('"x"', "got a JSON string instead of an object"),
    ("3", "got a JSON number instead of an object"),
    ("null", "got a JSON null instead of an object"),
    (json.dumps({"format": "uavirl_edu.results"}),
     "whose field 'config' is a JSON object \\(it is missing\\)"),
    (json.dumps({**VALID, "claims": {}}),
     "whose field 'claims' is a JSON array \\(it is a JSON object\\)"),
    (json.dumps({**VALID, "channels": None}),
     "whose field 'channels' is a JSON object \\(it is a JSON null\\)"),
    (json.dumps({**VALID, "format": ["uavirl_edu.results"]}), "got format a JSON array"),
    (json.dumps({**VALID, "format": "other"}), "got format 'other'"),
])
def test_a_document_that_is_not_a_results_json_is_a_value_error_naming_the_file(
        tmp_path, text, message):
    path = write(tmp_path, text)
    with pytest.raises(ValueError, match=f"path = '{path}' is invalid: expected a results.json "
                       f"written by `python -m uavirl_edu reproduce`, {message}"):
        load_results(path)


@pytest.mark.parametrize("text", ["[" * 3000 + "]" * 3000, '{"format": ' + "[" * 3000 + "]" * 3000
                                  + "}", "{not json"])
def test_json_too_deep_or_broken_is_a_value_error_naming_the_file(tmp_path, text):
    path = write(tmp_path, text)
    with pytest.raises(ValueError, match=f"path = '{path}' cannot be read"):
        load_results(path)


@pytest.mark.parametrize("path", [123, 1.5, b"results.json", ["results.json"]])
def test_a_path_that_is_not_a_path_is_a_value_error_naming_it(path):
    with pytest.raises(ValueError, match=r"path = .* is invalid: expected None \(the default "
                       r"results.json\) or a file path"):
        load_results(path)


def test_an_install_that_is_not_a_clone_is_told_how_to_point_at_the_results(
        tmp_path, monkeypatch) -> None:
    """``pip install .`` carries no figures/: the default path then names the variable that
    points the chapters at a results.json, and the variable is read."""
    from uavirl_edu.lab import experiment_file

    monkeypatch.delenv(experiment_file.RESULTS_ENV, raising=False)
    monkeypatch.setattr(experiment_file, "RESULTS_PATH", tmp_path / "figures" / "results.json")
    with pytest.raises(ValueError, match=r"path = None is invalid here: .* UAVIRL_RESULTS"):
        experiment_file.load_results()
    copied = tmp_path / "elsewhere.json"
    clone_results = Path(__file__).resolve().parents[2] / "figures" / "results.json"
    copied.write_text(clone_results.read_text(encoding="utf-8"), encoding="utf-8")
    monkeypatch.setenv(experiment_file.RESULTS_ENV, str(copied))
    assert experiment_file.results_path() == copied
    assert experiment_file.load_results()["config"]
