"""cli.py: ``python -m uavirl_edu demo``, ``bench`` and ``reproduce``'s arguments."""

import errno
import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path
from types import SimpleNamespace

import pytest

from uavirl_edu.cli import bench
from uavirl_edu import reproduce as reproduce_module
from uavirl_edu.cli.bench import bench_env_steps
from uavirl_edu.cli.main import check_out_dir, main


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


@pytest.fixture
def seen_config(monkeypatch):
    """The config reproduce would train, captured; the experiment stops there (Ctrl-C)."""
    seen = {}

    def interrupted(config, progress=True):
        seen["config"] = config
        raise KeyboardInterrupt
    monkeypatch.setattr(reproduce_module, "run_experiment", interrupted)
    return seen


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


@pytest.mark.parametrize("command", [["reproduce", "--fast", "--quiet"], ["lab", "student"],
                                     ["demo"]])
@pytest.mark.parametrize("out, what", [(".", "the current folder"), ("", "the current folder"),
                                       ("..", "which holds the current folder")])
def test_out_that_is_or_holds_the_current_folder_fails_before_any_work(
        command, out, what, tmp_path, capsys, monkeypatch, no_experiment):
    from uavirl_edu.lab import student

    def forbidden(*args, **kwargs):
        raise AssertionError("the work started")
    monkeypatch.setattr(student, "write_student_versions", forbidden)
    monkeypatch.setattr("uavirl_edu.cli.main.demo", forbidden)
    work = tmp_path / "work"
    work.mkdir()
    monkeypatch.chdir(work)
    assert main([*command, "--out", out]) == 2
    line = _one_line_error(capsys)
    assert f"--out = '{out or '.'}' is invalid: it is " in line and what in line  # '' is '.'
    assert "of its own, such as 'figures'" in line
    assert list(work.iterdir()) == [] and sorted(p.name for p in tmp_path.iterdir()) == ["work"]
    assert check_out_dir(Path(out), own_folder=False) is None  # one file (a gradebook) may


def test_check_out_dir_names_what_the_file_system_refuses(tmp_path):
    long_name = tmp_path / ("x" * 300)
    problem = check_out_dir(long_name)
    assert problem == (f"--out = '{long_name}' is invalid: file name too long; expected a "
                       "writable folder, or a new path inside one")
    assert check_out_dir(tmp_path / ("x" * 250)) is None  # legal: the temp folder fits too
    dangling = tmp_path / "linkfig"
    dangling.symlink_to(tmp_path / "gone", target_is_directory=True)
    assert check_out_dir(dangling) == (f"--out = '{dangling}' is invalid: it is a symlink to a "
                                       "missing folder; expected a writable folder, or a new "
                                       "path inside one")
    (tmp_path / "gone").mkdir()
    assert check_out_dir(dangling) is None


def test_demo_on_a_full_disk_leaves_no_folder_behind(tmp_path, capsys, monkeypatch):
    from matplotlib.figure import Figure

    def disk_full(self, handle, **kwargs):
        handle.write(b"\x89PNG")
        raise OSError(errno.ENOSPC, "No space left on device")
    monkeypatch.setattr(Figure, "savefig", disk_full)
    out = tmp_path / "new" / "figures"
    assert main(["demo", "--out", str(out)]) == 2
    assert capsys.readouterr().err.strip() == ("python -m uavirl_edu demo: error: [Errno 28] "
                                               "No space left on device")
    assert list(tmp_path.iterdir()) == []


def test_ctrl_c_exits_130_with_one_line(tmp_path, capsys, monkeypatch):
    seen = {}

    def interrupted(config, progress=True):
        seen["config"] = config
        raise KeyboardInterrupt
    monkeypatch.setattr(reproduce_module, "run_experiment", interrupted)
    assert main(["reproduce", "--fast", "--quiet", "--out", str(tmp_path / "out")]) == 130
    line = _one_line_error(capsys)
    assert line.startswith("interrupted: ") and "is as it was" in line
    assert seen["config"].paper_methods == ("irl_qlearning_paper", "irl_dqn_paper")
    assert not (tmp_path / "out").exists()


def test_reproduce_trains_the_paper_dqn_unless_told_not_to(tmp_path, capsys, monkeypatch,
                                                            seen_config):
    monkeypatch.delenv("UAVIRL_FAST", raising=False)  # the full budget, never run here
    seen = seen_config
    assert main(["reproduce", "--quiet", "--dqn-episodes", "7", "--out", str(tmp_path)]) == 130
    config = seen["config"]
    assert config.paper_methods == ("irl_qlearning_paper", "irl_dqn_paper")
    assert config.learners[-1] == "irl_dqn_paper" and config.budget.dqn_episodes == 7
    assert config.n_runs == 25 and config.budget.qlearning_episodes == 10_000
    assert main(["reproduce", "--no-paper-dqn", "--quiet", "--out", str(tmp_path)]) == 130
    assert seen["config"].paper_methods == ("irl_qlearning_paper",)


def test_scheduler_reaches_the_experiment_and_not_the_command_line(tmp_path, capsys,
                                                                   seen_config):
    seen = seen_config
    assert main(["reproduce", "--fast", "--quiet", "--scheduler", "tcp://127.0.0.1:8786",
                 "--out", str(tmp_path)]) == 130
    assert seen["config"].scheduler == "tcp://127.0.0.1:8786"
    assert "scheduler" not in reproduce_module.reproduce_command_line(fast=True)


def test_reproduce_help_names_the_budgets():
    done = subprocess.run([sys.executable, "-m", "uavirl_edu", "reproduce", "--help"],
                          capture_output=True, text=True, check=True)
    text = " ".join(done.stdout.split())
    assert "DQN episodes per IRL iteration (default 1e4, the paper's budget)" in text
    assert "--no-paper-dqn" in text and "Algorithm 3 with Table 2's values" in text


@pytest.mark.parametrize("argv, expected", [
    (["demo", "--seed", "-5"], "argument --seed: '-5' is invalid: expected an integer >= 0"),
    (["demo", "--seed", "x"], "argument --seed: 'x' is invalid: expected an integer >= 0"),
    (["reproduce", "--runs", "two"], "argument --runs: 'two' is invalid: expected an integer >= 1"),
    (["fly"], "argument command: invalid choice: 'fly'"),
])
def test_bad_arguments_are_one_line_and_exit_2(argv, expected, capsys):
    with pytest.raises(SystemExit) as stop:
        main(argv)
    assert stop.value.code == 2
    line = _one_line_error(capsys)
    assert line.startswith("python -m uavirl_edu") and expected in line


def test_demo_out_that_is_a_file_is_one_line(tmp_path, capsys):
    target = tmp_path / "taken"
    target.write_text("keep me")
    assert main(["demo", "--out", str(target)]) == 2
    line = _one_line_error(capsys)
    assert line.startswith("python -m uavirl_edu demo: error: --out = ") and "existing file" in line
    assert target.read_text() == "keep me"


def test_an_unexpected_value_error_is_one_line_unless_debug(tmp_path, capsys, monkeypatch):
    from uavirl_edu.cli import main as cli

    def broken(out_dir, seed=0):
        raise ValueError("SimConfig.hop_limit = 0 is invalid: expected an integer >= 1")
    monkeypatch.setattr(cli, "demo", broken)
    assert main(["demo", "--out", str(tmp_path)]) == 2
    assert _one_line_error(capsys) == ("python -m uavirl_edu demo: error: SimConfig.hop_limit = 0 "
                                       "is invalid: expected an integer >= 1")
    with pytest.raises(ValueError, match="hop_limit"):
        main(["demo", "--debug", "--out", str(tmp_path)])


def test_ctrl_c_outside_reproduce_is_one_line_and_exits_130(tmp_path, capsys, monkeypatch):
    from uavirl_edu.cli import main as cli

    def interrupted(out_dir, seed=0):
        raise KeyboardInterrupt
    monkeypatch.setattr(cli, "demo", interrupted)
    assert main(["demo", "--out", str(tmp_path)]) == 130
    assert _one_line_error(capsys) == "python -m uavirl_edu demo: interrupted"


def test_an_interrupted_reproduce_leaves_out_as_it_was(tmp_path, capsys, monkeypatch):
    # the experiment is done and half the files are written when the process is stopped
    out = tmp_path / "figures"
    out.mkdir()
    (out / "results.json").write_text("the previous run")

    def write_then_stop(result, out_dir, command=""):
        (out_dir / "results.json").write_text("half of a new run")
        raise SystemExit(128 + 15)  # what SIGTERM raises inside exit_on_sigterm
    monkeypatch.setattr(reproduce_module, "write_results", write_then_stop)
    monkeypatch.setattr(reproduce_module, "run_experiment",
                        lambda config, progress=True: SimpleNamespace(seconds={}))
    with pytest.raises(SystemExit) as stop:
        main(["reproduce", "--fast", "--quiet", "--out", str(out)])
    assert stop.value.code == 143
    assert capsys.readouterr().err.strip() == "python -m uavirl_edu reproduce: terminated"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["figures"]  # no temp folder left
    assert sorted(p.name for p in out.iterdir()) == ["results.json"]
    assert (out / "results.json").read_text() == "the previous run"


def test_sigterm_stops_a_real_reproduce_cleanly(tmp_path):
    out = tmp_path / "figures"
    out.mkdir()
    (out / "results.md").write_text("the previous run")
    env = {**os.environ, "UAVIRL_FAST": "1"}
    process = subprocess.Popen([sys.executable, "-m", "uavirl_edu", "reproduce", "--out",
                                str(out)], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                               text=True, env=env)
    try:
        time.sleep(4)  # importing and training
        process.send_signal(signal.SIGTERM)
        _, err = process.communicate(timeout=30)
    finally:
        process.kill()
    assert process.returncode == 143
    assert err.strip().splitlines()[-1] == "python -m uavirl_edu reproduce: terminated"
    assert "Traceback" not in err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["figures"]
    assert (out / "results.md").read_text() == "the previous run"


def _worker_pids(parent: int) -> list[int]:
    """The joblib (loky) worker processes whose parent is ``parent``."""
    pids = []
    for stat in Path("/proc").glob("[0-9]*/stat"):
        try:
            fields = stat.read_text().rsplit(")", 1)[1].split()
            cmdline = (stat.parent / "cmdline").read_bytes()
        except OSError:
            continue
        if int(fields[1]) == parent and b"popen_loky_posix" in cmdline:
            pids.append(int(stat.parent.name))
    return pids


@pytest.mark.skipif(not Path("/proc").is_dir(), reason="reads the process table in /proc")
def test_ctrl_c_while_the_workers_train_prints_one_line(tmp_path):
    # Ctrl-C in a terminal signals the whole process group: the main process and its workers;
    # pressed again and again from the moment the first worker exists
    env = {**os.environ, "UAVIRL_FAST": "1"}
    process = subprocess.Popen([sys.executable, "-m", "uavirl_edu", "reproduce",  # with bars
                                "--out", str(tmp_path / "figures")], stdout=subprocess.PIPE,
                               stderr=subprocess.PIPE, text=True, env=env,
                               start_new_session=True)
    try:
        deadline = time.monotonic() + 60
        while not _worker_pids(process.pid) and time.monotonic() < deadline:
            time.sleep(0.02)
        assert _worker_pids(process.pid), "the workers never started"
        while _worker_pids(process.pid) and time.monotonic() < deadline:
            os.killpg(process.pid, signal.SIGINT)  # while the workers start, then train
            time.sleep(0.2)
        _, err = process.communicate(timeout=60)
    finally:
        process.kill()
    assert process.returncode == 130, err[-2000:]
    err = "\n".join(line for line in err.replace("\r", "\n").splitlines()
                    if line.strip() and "it/s]" not in line and "s/it]" not in line)  # bars
    assert err.splitlines() == [f"interrupted: {tmp_path / 'figures'}/ is as it was (the new "
                                "files are written into a temporary folder and moved in only "
                                "when complete)"]


@pytest.mark.parametrize("argv", [["--debug", "demo"], ["demo", "--debug"]])
def test_debug_before_or_after_the_command_shows_the_traceback(argv, tmp_path, monkeypatch):
    from uavirl_edu.cli import main as cli

    def broken(out_dir, seed=0):
        raise ValueError("SimConfig.hop_limit = 0 is invalid: expected an integer >= 1")
    monkeypatch.setattr(cli, "demo", broken)
    with pytest.raises(ValueError, match="hop_limit"):
        main([*argv, "--out", str(tmp_path)])


@pytest.mark.parametrize("argv, debug", [
    (["--debug", "lab", "list"], True), (["lab", "--debug", "list"], True),
    (["lab", "list", "--debug"], True), (["lab", "list"], False), (["methods"], False)])
def test_debug_is_read_at_every_level(argv, debug):
    from uavirl_edu.cli.parser import build_parser
    assert build_parser().parse_args(argv).debug is debug


def test_a_closed_pipe_on_stdout_exits_quietly_with_141():
    read_end, write_end = os.pipe()
    os.close(read_end)  # the reader has gone before anything is written (``| head -0``)
    try:
        done = subprocess.run([sys.executable, "-m", "uavirl_edu", "methods"], stdout=write_end,
                              stderr=subprocess.PIPE, text=True, timeout=120)
    finally:
        os.close(write_end)
    assert (done.returncode, done.stderr) == (141, "")


def test_methods_into_a_reader_that_stops_early_is_quiet():
    process = subprocess.Popen([sys.executable, "-m", "uavirl_edu", "methods"],
                               stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        assert process.stdout.readline().split()[0] == "name"
        process.stdout.close()  # ``| head -1``
        err = process.stderr.read()
        process.wait(timeout=120)
    finally:
        process.kill()
    assert process.returncode in (0, 141) and err == ""


def test_a_broken_pipe_that_is_not_stdout_is_an_error(capsys, monkeypatch):
    from uavirl_edu.cli import main as cli

    def broken():
        raise BrokenPipeError(32, "Broken pipe")
    monkeypatch.setattr(cli, "list_methods", broken)
    assert main(["methods"]) == 2
    assert _one_line_error(capsys) == "python -m uavirl_edu methods: error: [Errno 32] Broken pipe"
