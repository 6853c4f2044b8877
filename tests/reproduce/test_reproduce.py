"""reproduce: ``python -m uavirl_edu reproduce --fast`` writes every figure and every claim."""

import json
import math
from dataclasses import asdict, replace

import numpy as np
import pytest
from matplotlib.figure import Figure

from uavirl_edu import reproduce as reproduce_module
from uavirl_edu.reproduce.gust_section import _verdict
from uavirl_edu.cli.main import main
from uavirl_edu.evaluation import METHOD_LABELS, run_experiment
from uavirl_edu.plots import plot_regret
from uavirl_edu.reproduce import (CLAIM_IDS, FIGURES, _clean, arrival_summary, claims, count_text,
                                  reproduce, reproduce_config, results_markdown, wilson_interval,
                                  write_results)
from uavirl_edu.reproduce.counts import AGREE, DIFFER, UNDECIDED, VERDICTS
from uavirl_edu.reproduce.claim_checks import MAIN_LEARNERS
from uavirl_edu.reproduce.claims import VERDICT_RULE, claims_summary, stored_claims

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
        assert claim["verdict"] in VERDICTS
        assert claim["paper"] and claim["measured"] and claim["reason"]
    by_id = {c["id"]: c for c in data["claims"]}
    # 6 hops from cell 0, always; but 2/2 [0.34-1.00] contains one half
    assert by_id["nominal_shortest_path_step"]["verdict"] == UNDECIDED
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
    assert ("| # | claim | paper | verdict measured on | ours | ours, LoS channel | verdict | "
            "reason |") in text
    # a claim about one channel says which: the LoS training row is measured on the LoS channel
    assert "| training, LoS channel: " in text
    los_row = next(line for line in text.splitlines() if "| training, LoS channel: " in line)
    assert "| LoS channel |" in los_row and "| probabilistic channel |" not in los_row
    rows = json.loads((out_dir / "results.json").read_text())["claims"]
    for claim in rows:
        assert claim["claim"] in text
    assert "89.08 %" in text and "D = 0.057" in text
    assert text.count(VERDICT_RULE) == 1
    assert claims_summary(stored_claims({"claims": rows})) in text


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
    assert data["config"]["paper_methods"] == ["irl_qlearning_paper", "irl_dqn_paper"]
    assert "n_jobs" not in data["config"]
    for channel in ("probabilistic", "los"):
        irl = data["channels"][channel]["irl"]
        assert set(irl) == {"irl_qlearning", "irl_dqn", "irl_qlearning_markov", "irl_dqn_markov",
                            "irl_planner", "irl_qlearning_paper", "irl_dqn_paper"}
        assert irl["irl_planner"]["episodes_per_iteration"] == 0
        assert all(r == 0.0 for runs in irl["irl_planner"]["regrets"] for r in runs)
        scenarios = data["channels"][channel]["scenarios"]
        for learner, entry in irl.items():
            assert len(entry["regrets"]) == 2 and len(entry["mean_regrets"]) == 2
            for run in range(2):
                n_iter, best = entry["n_iterations"][run], entry["returned_iteration"][run]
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
    assert methods == ["irl_qlearning", "irl_dqn", "irl_qlearning_markov", "irl_dqn_markov",
                       "irl_planner", "maxent_dqn", "maxent_planner", "bc"]  # registry order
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
    lines = text.splitlines()
    for row in beyond["pairings"]:  # each pairing judged against the paper's claim for it
        expected = reproduce_module.expected_to_arrive(row["method"])
        line = next(x for x in lines if x.startswith(f"| {row['family']}, {row['executor']} | ")
                    and x.count("|") == 6)
        verdict = reproduce_module.claim_verdict(row["arrives_after_gust"], expected)
        assert line.endswith(f"| {reproduce_module.claim_text(expected)} | {verdict} |")


def test_results_md_says_what_each_q_function_reads(out_dir):
    from uavirl_edu.lab.stored import load_stored

    text = (out_dir / "results.md").read_text()
    section = text.split("## What the Q-function reads, probabilistic channel\n", 1)[1]
    section = section.split("\n## ", 1)[0]
    assert "read the five features of eq. (11)" in section
    study = load_stored("06-observation")
    for setting in study["settings"].values():  # the stored study, as stored
        k = sum(r <= 0.01 for r in setting["regrets"])
        assert (f"| {setting['learner']} | {setting['observation']} | "
                f"{count_text(k, len(setting['regrets']))} |") in section
    data = json.loads((out_dir / "results.json").read_text())
    scenarios = data["channels"]["probabilistic"]["scenarios"]
    for method, label in (("irl_dqn_markov", "IRL + DQN, reads the cell"),
                          ("irl_qlearning_markov", "IRL + Q-learning, reads the cell"),
                          ("irl_dqn", "IRL + DQN")):
        nominal = scenarios["nominal"][method]["arrivals"]["k"]
        row = next(line for line in section.splitlines() if line.startswith(f"| {label} | "))
        assert f"| {count_text(nominal, 2)} |" in row
    assert "IRL + DQN, reads the cell: " in section and "(cell 5 at hop 0" in section
    assert "IRL + DQN, reads the cell (package defaults, reading the Markov observation)" in text


def test_theclaim_verdict_of_a_pairing():
    verdict = reproduce_module.claim_verdict
    assert verdict("yes", expected_to_arrive=True) == AGREE
    assert verdict("no", expected_to_arrive=True) == DIFFER
    assert verdict("yes", expected_to_arrive=False) == DIFFER  # BC arrives
    assert verdict("no", expected_to_arrive=False) == AGREE
    assert verdict("undecided", expected_to_arrive=False) == UNDECIDED
    assert verdict("yes", expected_to_arrive=None) == reproduce_module.NO_CLAIM
    with pytest.raises(ValueError, match="arrives = 'maybe' is invalid"):
        verdict("maybe", expected_to_arrive=True)
    # section 4.6's claim per learner: the DQN arrives, Q-learning and BC do not (the same
    # claims as wind_dqn_step, wind_qlearning_fails and wind_bc_fails); nothing for the rest
    expected = reproduce_module.expected_to_arrive
    assert [expected(m) for m in ("irl_dqn", "irl_qlearning", "bc")] == [True, False, False]
    assert expected("irl_planner") is None and expected("maxent_planner") is None
    assert verdict("yes", expected("irl_qlearning")) == DIFFER  # as wind_qlearning_fails
    assert _verdict(25, 25) == "yes"
    assert _verdict(0, 25) == "no"
    assert _verdict(13, 25) == "undecided"


def test_count_claims_carry_their_interval(out_dir):
    data = json.loads((out_dir / "results.json").read_text())
    by_id = {c["id"]: c for c in data["claims"]}
    for learner in MAIN_LEARNERS:
        entry = data["channels"]["probabilistic"]["irl"][learner]
        at_10 = sum(c and i == 10 for i, c in zip(entry["n_iterations"], entry["converged"]))
        assert by_id[f"{learner}_stops"]["measured"].startswith(
            f"{count_text(at_10, 2)} runs stop with D < 0.1 at iteration 10")
        assert by_id[f"{learner}_stops_within_10"]["measured"].startswith(
            f"{count_text(entry['stopped']['k'], 2)} runs stop with D < 0.1 within 10 iterations")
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
    assert "IRL + DQN (paper's Algorithm 3) (Table 2's values)" in text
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


def _runs(result, n=25, stops=None, arrivals=None):
    """``result`` with ``n`` runs, each the first run's but for: IRL learner ``learner`` of run r
    runs ``stops[learner][r] = (iterations, converged)`` iterations and stops with D < 0.1
    (``converged``) or not; ``method`` arrives in ``scenario`` at step
    ``arrivals[scenario, method][r]`` (None: never). At most 10 IRL iterations."""
    stops, arrivals = stops or {}, arrivals or {}

    def irl(run, r):
        return {learner: replace(old, converged=stops[learner][r][1],
                                 hyper_distances=np.linspace(
                                     1.0, 0.05 if stops[learner][r][1] else 0.5,
                                     stops[learner][r][0]))
                if learner in stops else old for learner, old in run.irl.items()}

    def episodes(run, r):
        return {scenario: {method: replace(e, arrival_step=arrivals[scenario, method][r])
                           if (scenario, method) in arrivals else e
                           for method, e in flown.items()}
                for scenario, flown in run.episodes.items()}

    runs = {channel: [replace(run_list[0], irl=irl(run_list[0], r),
                              episodes=episodes(run_list[0], r)) for r in range(n)]
            for channel, run_list in result.runs.items()}
    return replace(result, config=result.config.replace(irl_max_iter=10), runs=runs)


def test_stops_at_iteration_10_as_written_and_within_10(result):
    stops = {"irl_qlearning": [(10, True)] * 21 + [(3, True)] * 4,
             "irl_dqn": [(10, True)] * 4 + [(4, True)] * 11 + [(10, False)] * 10}
    by_id = {c.id: c for c in claims(_runs(result, stops=stops))}
    q, q_10 = by_id["irl_qlearning_stops"], by_id["irl_qlearning_stops_within_10"]
    d, d_10 = by_id["irl_dqn_stops"], by_id["irl_dqn_stops_within_10"]
    # as written: only the runs that stop at iteration 10 exactly
    assert q.measured.startswith("21/25 [0.65-0.94] runs stop with D < 0.1 at iteration 10")
    assert q.verdict == AGREE
    assert d.measured.startswith("4/25 [0.06-0.35] runs stop with D < 0.1 at iteration 10")
    assert d.verdict == DIFFER  # the 10 runs that ran 10 iterations without stopping do not count
    # read as a bound: every run that stops
    assert q_10.measured.startswith("25/25 [0.87-1.00] runs stop with D < 0.1 within 10")
    assert q_10.verdict == AGREE
    assert d_10.measured.startswith("15/25 [0.41-0.77] runs stop with D < 0.1 within 10")
    assert d_10.verdict == UNDECIDED and "contains one half" in d_10.reason
    assert q.paper == d.paper == q_10.paper == "stops at iteration 10"


def test_arrival_claims_count_the_claimed_outcome_not_the_mode(result):
    arrivals = {("nominal", "irl_dqn"): [7] * 12 + [8] * 5 + [6] * 4 + [None] * 4,
                ("wind", "bc"): [None] * 10 + [6] * 8 + [7] * 7,
                ("wind", "irl_qlearning"): [None] * 21 + [8] * 4,
                ("nominal", "bc"): [6] * 4 + [7] * 21}
    by_id = {c.id: c for c in claims(_runs(result, arrivals=arrivals))}
    dqn = by_id["nominal_dqn_step"]  # step 7 is the most common outcome, in 12 of 25 runs
    assert dqn.measured == ("step 7 in 12/25 runs, step 8 in 5/25 runs, step 6 in 4/25 runs, "
                            "never in 4/25 runs; the claimed outcome (step 7): 12/25 [0.30-0.67]")
    assert dqn.verdict == UNDECIDED and "most often arrives at step 7" in dqn.reason
    assert by_id["wind_bc_fails"].verdict == UNDECIDED  # never: 10/25, the most common
    assert by_id["wind_qlearning_fails"].verdict == AGREE  # never: 21/25 [0.65-0.94]
    assert by_id["nominal_bc_step"].verdict == DIFFER  # step 6: 4/25 [0.06-0.35]


def test_stored_claims_read_back_and_judge_an_older_file_again(result):
    many = _runs(result, stops={"irl_qlearning": [(10, True)] * 20 + [(2, True)] * 5,
                                "irl_dqn": [(3, True)] * 15 + [(10, False)] * 10},
                 arrivals={("wind", "bc"): [None] * 13 + [6] * 12})
    rows = claims(many)
    data = {"claims": _clean([asdict(c) for c in rows])}
    assert stored_claims(data) == rows
    # a file written when a claim had agree: true / false, without the within-10 rows
    cfg = many.config
    channels = {channel: {
        "irl": {learner: {"n_iterations": [r.n_iterations for r in many.irl_records(channel,
                                                                                   learner)],
                          "converged": [r.converged for r in many.irl_records(channel, learner)],
                          "episodes_per_iteration": 100, "label": METHOD_LABELS[learner]}
                for learner in MAIN_LEARNERS},
        "scenarios": {s: {m: {"arrival_steps": many.arrival_steps(channel, s, m)}
                          for m in cfg.methods} for s in ("nominal", "wind")}}
        for channel in many.runs}
    legacy = [{k: v for k, v in asdict(c).items() if k != "verdict"} | {"agree": True}
              for c in rows if not c.id.endswith("_within_10")]
    old = {"config": {"irl_epsilon": 0.1, "budget": {"irl_max_iter": 10}}, "channels": channels,
           "claims": legacy}
    again = stored_claims(old)
    assert [c.id for c in again] == [c.id for c in rows]
    for new, read in zip(rows, again):
        if new.id.startswith(("irl_", "nominal_", "wind_")) and new.id != "irl_final_distance":
            assert (read.verdict, read.measured, read.measured_los) == (
                new.verdict, new.measured, new.measured_los)  # judged again
        else:
            assert read.verdict == AGREE  # a value claim keeps its stored verdict
    by_id = {c.id: c.verdict for c in again}
    assert by_id["irl_qlearning_stops"] == AGREE  # 20/25 at iteration 10
    assert by_id["irl_dqn_stops"] == DIFFER and by_id["irl_dqn_stops_within_10"] == UNDECIDED
    with pytest.raises(ValueError, match="neither a verdict nor an agree flag"):
        stored_claims(old | {"claims": [{"id": "bc_depth", "measured": "9"}]})


def test_results_md_states_the_rule_once_and_counts_every_verdict(result):
    many = _runs(result, stops={"irl_dqn": [(4, True)] * 15 + [(10, False)] * 10})
    text = results_markdown(many)
    assert text.count(VERDICT_RULE) == 1
    assert claims_summary(claims(many)) in text
    assert "| undecided |" in text  # IRL + DQN within 10 iterations: 15/25


@pytest.mark.parametrize("kwargs, command", [
    ({}, "python -m uavirl_edu reproduce"),
    ({"fast": True, "n_runs": 3, "paper_dqn": True},
     "python -m uavirl_edu reproduce --fast --runs 3"),
    ({"fast": True, "paper_dqn": False}, "python -m uavirl_edu reproduce --fast --no-paper-dqn"),
    ({"fast": True, "qlearning_episodes": 50, "dqn_episodes": np.int64(20),
      "train_per_channel": True},
     "python -m uavirl_edu reproduce --fast --qlearning-episodes 50 --dqn-episodes 20 "
     "--train-per-channel"),
    ({"n_runs": 2, "dqn_episodes": 1000, "train_per_channel": False},
     "python -m uavirl_edu reproduce --runs 2 --dqn-episodes 1000"),
    ({"fast": True, "irl_max_iter": np.int64(2)},  # no flag: the Python call
     "uavirl_edu.reproduce.reproduce(fast=True, irl_max_iter=2)"),
])
def test_produced_by_names_every_flag_given(kwargs, command):
    from uavirl_edu.reproduce.report import reproduce_command_line
    assert reproduce_command_line(**kwargs) == command


def test_the_settings_name_the_paper_dqn_when_it_did_not_run():
    from uavirl_edu.evaluation.budgets import reproduce_config
    from uavirl_edu.reproduce.report import _settings_text

    without = _settings_text(reproduce_config(fast=True, paper_dqn=False))
    assert "IRL + DQN (paper's Algorithm 3): not run; drop --no-paper-dqn." in without
    assert "not run" not in _settings_text(reproduce_config(fast=True))


def test_the_phase_times_line_holds_every_phase_of_timings_json():
    from uavirl_edu.reproduce import phase_times

    line = phase_times({"irl_dqn_s": 170.1, "experiment_s": 532.7, "irl_dqn_paper_s": 514.7,
                        "writing_s": 6.9, "bc_s": 0.6})
    assert line == ("phase times (timings.json): experiment_s 533 s, writing_s 7 s; training, "
                    "process time: irl_dqn_paper_s 515 s, irl_dqn_s 170 s, bc_s 1 s")


def test_the_command_prints_the_phase_times_it_keeps_in_timings_json(out_dir, tmp_path,
                                                                      capsys, monkeypatch,
                                                                      result):
    from uavirl_edu.reproduce import phase_times

    data = json.loads((out_dir / "timings.json").read_text())
    assert set(data) >= {"experiment_s", "writing_s", "irl_dqn_paper_s", "irl_dqn_s"}
    monkeypatch.setattr(reproduce_module, "reproduce", lambda *args, **kwargs: result)
    assert main(["reproduce", "--fast", "--runs", "2", "--out", str(tmp_path), "--quiet"]) == 0
    assert phase_times(result.seconds) in capsys.readouterr().out.splitlines()
