"""reproduce.transfer_report and ``python -m uavirl_edu transfer``: the counts, verdicts and
files of the transfer experiment, written all or none."""

import json

import pytest

from uavirl_edu.cli.main import main
from uavirl_edu.cli.parser import _FAMILIES
from uavirl_edu.evaluation.budgets import Budget
from uavirl_edu.evaluation.transfer import TransferConfig, run_transfer
from uavirl_edu.evaluation.transfer_records import Flight, WorldRecord
from uavirl_edu.reproduce import transfer_report
from uavirl_edu.reproduce.counts import count_verdict
from uavirl_edu.reproduce.transfer_report import (TRANSFER_FILES, load_transfer_summary,
                                                  transfer_markdown, transfer_summary,
                                                  write_transfer)
from uavirl_edu.sim.world_families import FAMILIES

TINY = TransferConfig.fast(families=("endpoints",), n_worlds=2, n_learner_worlds=1, seeds=(0, 1),
                           budget=Budget(dqn_episodes=20, qlearning_episodes=20,
                                         maxent_iterations=30, bc_demonstrations=20))


@pytest.fixture(scope="module")
def result():
    return run_transfer(TINY)


def _flight(method, seed, gap, arrived):
    return Flight(method, seed, gap, arrived, 1.0, 0.1, (0, 1))


def test_the_verdicts_count_the_pairs_that_differ(result):
    """Hand-made worlds: the reward beats BC in 3 of the 4 pairs whose gaps differ (one tie
    left out), and arrives where BC does not in 1 of the 2 pairs where exactly one arrives
    (the world where the expert does not arrive is left out)."""
    config = result.worlds[0].config
    worlds = (
        WorldRecord("endpoints", 0, config, 3, (
            _flight("expert", None, 0.0, True), _flight("irl_planner", 0, 0.1, True),
            _flight("bc", 0, 0.5, False), _flight("irl_planner", 1, 0.2, True),
            _flight("bc", 1, 0.2, True))),
        WorldRecord("endpoints", 1, config, 3, (
            _flight("expert", None, 0.0, True), _flight("irl_planner", 0, 0.7, False),
            _flight("bc", 0, 0.3, True), _flight("irl_planner", 1, 0.1, True),
            _flight("bc", 1, 0.4, True))),
        WorldRecord("endpoints", 2, config, 3, (
            _flight("expert", None, 0.0, False), _flight("irl_planner", 0, 0.0, True),
            _flight("bc", 0, 0.9, False))))
    comparison = transfer_report._comparison(worlds, "irl_planner")
    assert comparison["pairs"] == 5
    beats, arrives = comparison["beats_bc"], comparison["arrives_where_bc_does_not"]
    assert (beats["k"], beats["n"]) == (3, 4)
    assert beats["verdict"] == count_verdict(3, 4)
    assert (arrives["k"], arrives["n"]) == (1, 2)
    assert arrives["verdict"] == "undecided"


def test_the_summary_counts_every_flight(result):
    summary = transfer_summary(result)
    assert "scheduler" not in summary["config"]
    family = summary["families"]["endpoints"]
    assert family["worlds"] == 2 and family["learner_worlds"] == 1
    for method, entry in family["methods"].items():
        flown = [f for w in result.worlds for f in w.of(method)]
        assert entry["flights"] == len(flown) and entry["gaps"] == [round(f.gap, 6)
                                                                     for f in flown]
        assert entry["arrived"]["k"] == sum(f.arrived for f in flown)
    assert family["methods"]["expert"]["gap"]["median"] == 0.0
    assert set(family["against_bc"]) == set(transfer_report.REWARD_METHODS)
    assert family["against_bc"]["irl_dqn_markov"]["pairs"] == 2  # one learner world, 2 seeds
    assert family["against_bc"]["irl_planner"]["pairs"] == 4


def test_the_markdown_states_the_rule_and_every_number_from_the_summary(result):
    summary = transfer_summary(result)
    text = transfer_markdown(summary, "python -m uavirl_edu transfer --fast")
    assert "`python -m uavirl_edu transfer --fast`" in text
    assert summary["verdict_rule"] in text and "## endpoints" in text
    median = summary["families"]["endpoints"]["methods"]["bc"]["gap"]["median"]
    assert f"against BC's {transfer_report.fmt_number(median, 3)}" in text


def test_write_transfer_writes_plain_json_and_pngs(result, tmp_path):
    written = write_transfer(result, tmp_path)
    assert sorted(p.name for p in written) == sorted(TRANSFER_FILES)
    assert load_transfer_summary(tmp_path / "transfer.json") == json.loads(
        json.dumps(transfer_summary(result)))
    for name in ("transfer_gaps.png", "transfer_world.png"):
        assert (tmp_path / name).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    (tmp_path / "other.json").write_text("[1]")
    with pytest.raises(ValueError, match=r"path = '.*other.json' is invalid: expected a "
                       r"transfer.json"):
        load_transfer_summary(tmp_path / "other.json")


def test_the_command_writes_its_files_and_prints_the_verdicts(tmp_path, capsys):
    out = tmp_path / "out"
    assert main(["transfer", "--fast", "--quiet", "--families", "ue_layouts", "--worlds", "2",
                 "--learner-worlds", "1", "--seeds", "1", "--out", str(out)]) == 0
    assert sorted(p.name for p in out.iterdir()) == sorted(TRANSFER_FILES)
    summary = load_transfer_summary(out / "transfer.json")
    assert summary["config"]["n_worlds"] == 2 and summary["config"]["seeds"] == [0]
    assert "`python -m uavirl_edu transfer --fast --worlds 2 --learner-worlds 1 --seeds 1 " \
           "--families ue_layouts`" in (out / "transfer.md").read_text()
    printed = capsys.readouterr().out
    assert f"into {out}/" in printed and "ue_layouts  irl_planner" in printed


def test_an_interrupted_transfer_leaves_out_as_it_was(tmp_path, monkeypatch, capsys):
    out = tmp_path / "out"
    out.mkdir()
    (out / "transfer.md").write_text("old")

    def interrupted(*args, **kwargs):
        raise KeyboardInterrupt

    monkeypatch.setattr(transfer_report, "write_transfer", interrupted)
    assert main(["transfer", "--fast", "--quiet", "--families", "ue_layouts", "--worlds", "1",
                 "--learner-worlds", "0", "--seeds", "1", "--out", str(out)]) == 130
    assert [p.name for p in out.iterdir()] == ["transfer.md"]
    assert (out / "transfer.md").read_text() == "old"
    assert "is as it was" in capsys.readouterr().err


@pytest.mark.parametrize("argv, expected", [
    (["--families", "ue_layouts,moon"], "argument --families: 'ue_layouts,moon' is invalid: "
                                        "expected distinct families from ue_layouts,"),
    (["--worlds", "0"], "argument --worlds: '0' is invalid: expected an integer >= 1"),
    (["--seeds", "x"], "argument --seeds: 'x' is invalid: expected an integer >= 1"),
    (["--scheduler", "127.0.0.1:8786"], "argument --scheduler: '127.0.0.1:8786' is invalid: "
                                        "expected a Dask scheduler's address"),
    (["--worlds", "2", "--learner-worlds", "3"],
     "n_learner_worlds = 3 is invalid: expected at most n_worlds = 2"),
])
def test_bad_arguments_are_one_line_before_any_work(argv, expected, capsys, tmp_path):
    assert _exit_code(["transfer", *argv, "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err
    assert expected in err and len(err.strip().splitlines()) == 1
    assert not (tmp_path / "o").exists()


def test_a_bad_out_fails_before_any_work(tmp_path, capsys):
    target = tmp_path / "file"
    target.write_text("x")
    assert main(["transfer", "--quiet", "--out", str(target)]) == 2
    assert "--out = " in capsys.readouterr().err


def test_the_parser_names_every_family():
    assert _FAMILIES == FAMILIES


def _exit_code(argv):
    try:
        return main(argv)
    except SystemExit as stop:
        return stop.code
