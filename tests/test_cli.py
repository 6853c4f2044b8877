"""cli.py: ``python -m uavirl_edu demo``, ``bench`` and ``reproduce``'s arguments."""

import json
import os
import subprocess
import sys

import pytest

from uavirl_edu import bench
from uavirl_edu import reproduce as reproduce_module
from uavirl_edu.bench import bench_env_steps
from uavirl_edu.cli import check_out_dir, main


def test_demo_writes_the_map_and_prints_a_six_step_table(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    assert main(["demo"]) == 0
    target = tmp_path / "figures" / "demo_map.png"
    assert target.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert not list(target.parent.glob(".*.tmp"))  # the atomic write left no temp file
    lines = capsys.readouterr().out.splitlines()
    assert lines[0].split()[:2] == ["step", "cell"]
    rows = [line.split() for line in lines[1:-1]]
    assert [int(r[0]) for r in rows] == [1, 2, 3, 4, 5, 6]
    assert [int(r[1]) for r in rows] == [6, 11, 17, 22, 23, 24]  # fewest turns: NE x4, N x2
    assert [int(r[-1]) for r in rows] == [5, 4, 3, 2, 1, 0]
    assert all(50 <= float(r[2]) <= 200 for r in rows)
    assert lines[-1] == f"wrote {target.relative_to(tmp_path)}"


def test_demo_is_seeded(tmp_path, capsys):
    outputs = []
    for _ in range(2):
        main(["demo", "--out", str(tmp_path), "--seed", "3"])
        outputs.append(capsys.readouterr().out)
    assert outputs[0] == outputs[1]


def test_bench_fast_json(capsys, monkeypatch):
    # only the environment benchmark: the others belong to their own modules' tests
    monkeypatch.setattr(bench, "BENCHMARKS", [bench_env_steps])
    assert main(["bench", "--fast", "--json"]) == 0
    results = json.loads(capsys.readouterr().out)
    assert results["env_steps_per_s"] > 0 and results["peak_memory_mib"] > 0


def test_bench_env_steps_reports_a_rate():
    assert bench_env_steps(fast=True)["env_steps_per_s"] > 0


def test_module_entry_point_and_usage_error():
    done = subprocess.run([sys.executable, "-m", "uavirl_edu", "--help"], capture_output=True,
                          text=True, check=True)
    assert "demo" in done.stdout and "bench" in done.stdout
    with pytest.raises(SystemExit):
        main(["fly"])


@pytest.fixture
def no_experiment(monkeypatch):
    """Fail the test if reproduce gets as far as training."""
    def forbidden(config, progress=True):
        raise AssertionError("the experiment started")
    monkeypatch.setattr(reproduce_module, "run_experiment", forbidden)


def _one_line_error(capsys) -> str:
    captured = capsys.readouterr()
    lines = captured.err.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in captured.err and captured.out == ""
    return lines[0]


def test_out_that_is_a_file_fails_before_training(tmp_path, capsys, no_experiment):
    target = tmp_path / "results.txt"
    target.write_text("keep me")
    assert main(["reproduce", "--fast", "--quiet", "--out", str(target)]) == 2
    line = _one_line_error(capsys)
    assert line.startswith("python -m uavirl_edu reproduce: error: --out = ")
    assert f"'{target}'" in line and "existing file" in line
    assert "expected a writable folder, or a new path inside one" in line
    assert target.read_text() == "keep me"


def test_out_below_a_file_fails_before_training(tmp_path, capsys, no_experiment):
    blocker = tmp_path / "a_file"
    blocker.write_text("")
    out = blocker / "figures" / "deeper"
    assert main(["reproduce", "--quiet", "--out", str(out)]) == 2
    line = _one_line_error(capsys)
    assert f"--out = '{out}' is invalid: '{blocker}' is a file" in line
    assert not (tmp_path / "figures").exists()


@pytest.mark.skipif(os.name != "posix" or os.geteuid() == 0,
                    reason="root writes into read-only folders")
def test_out_in_a_read_only_folder_fails_before_training(tmp_path, capsys, no_experiment):
    locked = tmp_path / "locked"
    locked.mkdir()
    locked.chmod(0o500)
    try:
        assert main(["reproduce", "--quiet", "--out", str(locked / "figures")]) == 2
        assert "not writable" in _one_line_error(capsys)
    finally:
        locked.chmod(0o700)


def test_check_out_dir_allows_new_and_existing_folders(tmp_path):
    assert check_out_dir(tmp_path) is None
    assert check_out_dir(tmp_path / "new" / "deeper") is None
    assert not (tmp_path / "new").exists()  # checking creates nothing


def test_ctrl_c_exits_130_with_one_line(tmp_path, capsys, monkeypatch):
    seen = {}

    def interrupted(config, progress=True):
        seen["config"] = config
        raise KeyboardInterrupt
    monkeypatch.setattr(reproduce_module, "run_experiment", interrupted)
    assert main(["reproduce", "--fast", "--quiet", "--out", str(tmp_path / "out")]) == 130
    line = _one_line_error(capsys)
    assert line.startswith("interrupted: the files already in ") and "complete" in line
    assert seen["config"].paper_methods == ("irl_qlearning_paper",)
    assert not (tmp_path / "out").exists()


def test_paper_dqn_flag_adds_the_paper_dqn(tmp_path, capsys, monkeypatch):
    monkeypatch.delenv("UAVIRL_FAST", raising=False)  # the full budget, never run here
    seen = {}

    def interrupted(config, progress=True):
        seen["config"] = config
        raise KeyboardInterrupt
    monkeypatch.setattr(reproduce_module, "run_experiment", interrupted)
    assert main(["reproduce", "--paper-dqn", "--quiet", "--dqn-episodes", "7",
                 "--out", str(tmp_path)]) == 130
    config = seen["config"]
    assert config.paper_methods == ("irl_qlearning_paper", "irl_dqn_paper")
    assert config.learners[-1] == "irl_dqn_paper" and config.dqn_episodes == 7
    assert config.n_runs == 25 and config.qlfa_episodes == 10_000


def test_reproduce_help_names_the_budgets():
    done = subprocess.run([sys.executable, "-m", "uavirl_edu", "reproduce", "--help"],
                          capture_output=True, text=True, check=True)
    text = " ".join(done.stdout.split())
    assert "DQN episodes per IRL iteration (default 1e4, the paper's budget)" in text
    assert "--paper-dqn" in text and "Algorithm 3 with Table 2's values" in text
