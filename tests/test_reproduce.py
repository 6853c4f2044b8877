"""reproduce: ``python -m uavirl_edu reproduce --fast`` writes every figure and every claim."""

import json

import numpy as np
import pytest

from uavirl_edu.cli import main
from uavirl_edu.reproduce import (CLAIM_IDS, FIGURES, _clean, arrival_summary, reproduce,
                                  reproduce_config)

PNG_MAGIC = b"\x89PNG\r\n\x1a\n"


@pytest.fixture(scope="module")
def out_dir(tmp_path_factory):
    out = tmp_path_factory.mktemp("figures")
    assert main(["reproduce", "--fast", "--runs", "2", "--out", str(out), "--quiet"]) == 0
    return out


def test_reproduce_writes_every_figure(out_dir):
    for stem in FIGURES:
        assert (out_dir / f"{stem}.png").read_bytes()[:8] == PNG_MAGIC
    assert not list(out_dir.glob(".*.tmp"))  # atomic writes leave no temp files


def test_results_json_covers_every_claim(out_dir):
    data = json.loads((out_dir / "results.json").read_text())
    assert data["format"] == "uavirl_edu.results" and data["config"]["n_runs"] == 2
    assert [c["id"] for c in data["claims"]] == list(CLAIM_IDS)
    for claim in data["claims"]:
        assert isinstance(claim["agree"], bool)
        assert claim["paper"] and claim["measured"] and claim["reason"]
    by_id = {c["id"]: c for c in data["claims"]}
    assert by_id["nominal_shortest_path_step"]["agree"]  # 6 hops from cell 0, always
    assert by_id["nominal_shortest_path_step"]["measured"] == "step 6 in 2/2 runs"
    for channel in ("probabilistic", "los"):
        scenarios = data["channels"][channel]["scenarios"]
        assert set(scenarios) == {"nominal", "wind"}
        for scenario in scenarios.values():
            assert scenario["expert"]["optimality_gap"]["per_run"] == [0.0, 0.0]
            assert len(scenario["random"]["steps"]["throughput_bps"]["mean"]) == 8
    assert "seconds" not in (out_dir / "results.json").read_text()


def test_results_md_has_the_claims_table(out_dir):
    text = (out_dir / "results.md").read_text()
    assert "| # | claim | paper | ours (probabilistic) | ours (LoS) | verdict | reason |" in text
    for claim in json.loads((out_dir / "results.json").read_text())["claims"]:
        assert claim["claim"] in text
    assert "89.08 %" in text and "D = 0.057" in text


def test_timings_are_kept_apart(out_dir):
    timings = json.loads((out_dir / "timings.json").read_text())
    assert timings["experiment_s"] > 0 and timings["irl_dqn_s"] > 0


def test_same_seeds_give_the_same_results_json(out_dir, tmp_path):
    reproduce(tmp_path, fast=True, n_runs=2, progress=False)
    assert (tmp_path / "results.json").read_bytes() == (out_dir / "results.json").read_bytes()
    assert (tmp_path / "results.md").read_bytes() == (out_dir / "results.md").read_bytes()


def test_reproduce_config_budgets():
    full = reproduce_config()
    assert full.n_runs == 25 and full.seeds == list(range(25))
    assert full.qlfa_episodes == 10_000 and full.channels == ("probabilistic", "los")
    fast = reproduce_config(fast=True)
    assert fast.dqn_episodes < full.dqn_episodes and fast.qlfa_episodes < full.qlfa_episodes
    assert reproduce_config(n_runs=4, dqn_episodes=10_000).n_runs == 4
    assert reproduce_config(dqn_episodes=10_000).dqn_episodes == 10_000


def test_cli_rejects_a_bad_run_count(capsys):
    with pytest.raises(SystemExit):
        main(["reproduce", "--runs", "0"])
    assert "'0' is invalid: expected an integer >= 1" in capsys.readouterr().err


def test_arrival_summary_orders_outcomes_by_frequency():
    assert arrival_summary([6, 6, None, 7, 6]) == (6, "step 6 in 3/5 runs, step 7 in 1/5 runs, "
                                                      "never in 1/5 runs")
    assert arrival_summary([None, None, 6]) == (None, "never in 2/3 runs, step 6 in 1/3 runs")
    assert arrival_summary([7, 6]) == (6, "step 6 in 1/2 runs, step 7 in 1/2 runs")


def test_clean_makes_plain_json():
    cleaned = _clean({"a": np.float64(1 / 3), "b": [np.nan, np.inf, 2], "c": np.arange(2),
                      "d": np.bool_(True), 3: (np.int64(4),)})
    assert cleaned == {"a": 0.333333, "b": [None, None, 2], "c": [0, 1], "d": True, "3": [4]}
    json.dumps(cleaned, allow_nan=False)
