"""lab.experiment_file.load_results: a file that is not a results.json is a ValueError naming
it."""

import json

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
