"""reproduce: ``python -m uavirl_edu reproduce --fast`` writes every figure and every claim."""

import json
import math

import numpy as np
import pytest
from matplotlib.figure import Figure

from uavirl_edu import reproduce as reproduce_module
from uavirl_edu.reproduce.report import _verdict
from uavirl_edu.cli import main
from uavirl_edu.evaluation import METHOD_LABELS, run_experiment
from uavirl_edu.reproduce import (CLAIM_IDS, FIGURES, _clean, arrival_summary, count_text,
                                  plot_regret, reproduce, reproduce_config, wilson_interval,
                                  write_results)

PNG_MAGIC = b"\x89PNG\r\n\x1a\n"
PNG_END = b"IEND\xaeB`\x82"


@pytest.fixture(scope="module")
def result():
    return run_experiment(reproduce_config(fast=True, n_runs=2), progress=False)


@pytest.fixture(scope="module")
def out_dir(tmp_path_factory, result):
    """The command line's output, on the experiment of ``result`` (the same config: the CLI
    with ``--fast --runs 2``; test_same_seeds_give_the_same_results_json runs it afresh)."""
    out = tmp_path_factory.mktemp("figures")
    with pytest.MonkeyPatch.context() as patch:
        def same_experiment(config, progress=True):
            assert config == result.config
            return result
        patch.setattr(reproduce_module, "run_experiment", same_experiment)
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
    assert by_id["nominal_shortest_path_step"]["measured"] == (
        "step 6 in 2/2 runs; the claimed outcome (step 6): 2/2 [0.34-1.00]")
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


def test_wilson_interval_known_values():
    # (p + z^2/2n -+ z sqrt(p(1-p)/n + z^2/4n^2)) / (1 + z^2/n), z = 1.96
    assert wilson_interval(0, 25) == pytest.approx((0.0, 0.133196), abs=1e-6)
    assert wilson_interval(25, 25) == pytest.approx((0.866804, 1.0), abs=1e-6)
    assert wilson_interval(12, 25) == pytest.approx((0.300310, 0.665018), abs=1e-6)
    assert wilson_interval(5, 10) == pytest.approx((0.236590, 0.763410), abs=1e-6)
    lo, hi = wilson_interval(3, 7, z=2.576)  # 99 %: wider than 95 %
    assert lo < wilson_interval(3, 7)[0] and hi > wilson_interval(3, 7)[1]
    assert count_text(12, 25) == "12/25 [0.30-0.67]"
    for k, n in ((1, 0), (-1, 5), (6, 5), (True, 5)):
        with pytest.raises(ValueError, match="is invalid"):
            wilson_interval(k, n)


def test_results_json_has_every_learner_with_regrets_and_counts(out_dir):
    data = json.loads((out_dir / "results.json").read_text())
    assert data["config"]["paper_methods"] == ["irl_qlearning_paper"]
    assert "n_jobs" not in data["config"]
    for channel in ("probabilistic", "los"):
        irl = data["channels"][channel]["irl"]
        assert set(irl) == {"irl_qlearning", "irl_dqn", "irl_planner", "irl_qlearning_paper"}
        assert irl["irl_planner"]["episodes_per_iteration"] == 0
        assert all(r == 0.0 for runs in irl["irl_planner"]["regrets"] for r in runs)
        scenarios = data["channels"][channel]["scenarios"]
        for learner, entry in irl.items():
            assert len(entry["regrets"]) == 2 and len(entry["mean_regrets"]) == 2
            for run in range(2):
                n_iter, best = entry["n_iterations"][run], entry["best_iteration"][run]
                assert len(entry["regrets"][run]) == n_iter == len(entry["hyper_distances"][run])
                assert entry["returned_regret"][run] == entry["regrets"][run][best]
                assert entry["returned_mean_regret"][run] == entry["mean_regrets"][run][best]
            assert entry["returned_regret_median"] == pytest.approx(
                float(np.median(entry["returned_regret"])), abs=1e-5)
            stopped = entry["stopped"]
            assert (stopped["k"], stopped["n"]) == (sum(entry["converged"]), 2)
            assert stopped["interval_95"] == pytest.approx(wilson_interval(stopped["k"], 2),
                                                           abs=1e-6)
            for name in ("nominal", "wind"):
                arrived = sum(a is not None for a in scenarios[name][learner]["arrival_steps"])
                assert entry["arrivals"][name]["k"] == arrived
                assert scenarios[name][learner]["arrivals"]["k"] == arrived
                gaps = scenarios[name][learner]["optimality_gap"]["per_run"]
                assert entry["optimality_gap_median"][name] == pytest.approx(
                    float(np.median(gaps)), abs=1e-5)
        assert "irl_qlearning_paper" in scenarios["wind"]


def test_beyond_the_paper_compares_every_pairing_in_json_and_md(out_dir):
    data = json.loads((out_dir / "results.json").read_text())
    beyond = data["channels"]["probabilistic"]["beyond_the_paper"]
    methods = [row["method"] for row in beyond["pairings"]]
    assert methods == ["irl_qlearning", "irl_dqn", "irl_planner", "maxent_dqn",
                       "maxent_planner", "bc"]  # the registry's order
    scenarios = data["channels"]["probabilistic"]["scenarios"]
    for row in beyond["pairings"]:
        k = row["arrivals"]["wind"]["k"]
        assert k == scenarios["wind"][row["method"]]["arrivals"]["k"]
        lo, hi = wilson_interval(k, 2)
        assert row["arrives_after_gust"] == ("yes" if lo > 0.5 else "no" if hi < 0.5
                                             else "undecided")
    assert len(beyond["maxent_weights"]) == 2
    assert all(abs(np.linalg.norm(w) - 1) < 1e-4 for w in beyond["maxent_weights"])
    text = (out_dir / "results.md").read_text()
    assert "## Beyond the paper: who flies the recovered reward, probabilistic channel" in text
    assert "| maximum causal entropy, exact planner, reads the state |" in text


def test_theclaim_verdict_of_a_pairing():
    verdict = reproduce_module.claim_verdict
    assert verdict("yes", expected_to_arrive=True) == "supported"
    assert verdict("no", expected_to_arrive=True) == "contradicted"
    assert verdict("yes", expected_to_arrive=False) == "contradicted"  # BC arrives
    assert verdict("no", expected_to_arrive=False) == "supported"
    assert verdict("undecided", expected_to_arrive=False) == "undecided"
    assert _verdict(25, 25) == "yes"
    assert _verdict(0, 25) == "no"
    assert _verdict(13, 25) == "undecided"


def test_count_claims_carry_their_interval(out_dir):
    data = json.loads((out_dir / "results.json").read_text())
    by_id = {c["id"]: c for c in data["claims"]}
    for cid in ("irl_qlearning_stops", "irl_dqn_stops"):
        k = data["channels"]["probabilistic"]["irl"][cid[:-len("_stops")]]["stopped"]["k"]
        assert by_id[cid]["measured"].startswith(f"{count_text(k, 2)} runs stop with D < 0.1")
    for cid in CLAIM_IDS:
        if cid.startswith(("nominal_", "wind_")):
            assert "; the claimed outcome (" in by_id[cid]["measured"]
            assert "/2 [" in by_id[cid]["measured"].split("; the claimed outcome")[1]


def test_results_md_has_the_learner_table_and_the_settings(out_dir):
    text = (out_dir / "results.md").read_text()
    assert ("| learner | episodes per IRL iteration | runs stopping with D < 0.1 | "
            "nominal: arrives | wind: arrives | median regret of the returned policy | "
            "median optimality gap, nominal / wind |") in text
    data = json.loads((out_dir / "results.json").read_text())
    for learner, entry in data["channels"]["probabilistic"]["irl"].items():
        stopped = count_text(entry["stopped"]["k"], 2)
        nominal = count_text(entry["arrivals"]["nominal"]["k"], 2)
        assert any(f"| {entry['label']} | {episodes} | {stopped} | {nominal} |" in text
                   for episodes in (0, 100, 300))
    assert "IRL + Q-learning (paper's Algorithm 2) (Table 2's values)" in text
    assert "IRL + DQN (paper's Algorithm 3): not run; add --paper-dqn." in text
    assert "| IRL + Q-learning (paper's Algorithm 2) |" in text  # also in the method tables


def test_plot_regret_draws_every_learner(result):
    ax = Figure().subplots()
    artists = plot_regret(ax, result, "probabilistic")
    labels = [line.get_label() for line in ax.get_lines()]
    for learner in result.config.learners:
        label = METHOD_LABELS[learner]
        assert f"{label}, from the source" in labels
        assert f"{label}, mean over start cells" in labels
    record = result.irl_records("probabilistic", "irl_dqn")[0]
    thin = [a for a in artists if getattr(a, "get_alpha", lambda: None)() == 0.2]
    assert len(thin) == 2 * len(result.config.learners)  # one per run and learner
    assert any(np.array_equal(line.get_ydata(), record.regrets) for line in thin)
    assert all(math.isfinite(v) for v in record.regrets)


def test_an_interrupted_write_leaves_only_complete_files(result, tmp_path, monkeypatch):
    real_save = reproduce_module._save_figure
    calls = []

    def save_then_interrupt(fig, path):
        calls.append(path)
        if len(calls) == 1:
            return real_save(fig, path)

        def half_then_ctrl_c(handle):  # Ctrl-C in the middle of the second file
            handle.write(PNG_MAGIC + b"half a figure")
            raise KeyboardInterrupt
        return reproduce_module.atomic_write(path, half_then_ctrl_c)

    monkeypatch.setattr(reproduce_module, "_save_figure", save_then_interrupt)
    with pytest.raises(KeyboardInterrupt):
        write_results(result, tmp_path)
    assert len(calls) == 2
    files = sorted(p.name for p in tmp_path.iterdir())
    assert files == [f"{FIGURES[0]}.png"]  # no temp file, no half figure, no results.json
    data = (tmp_path / files[0]).read_bytes()
    assert data.startswith(PNG_MAGIC) and data.endswith(PNG_END)
