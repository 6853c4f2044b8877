"""cli.py: ``python -m uavirl_edu demo`` and ``bench``."""

import json
import subprocess
import sys

import pytest

from uavirl_edu import bench
from uavirl_edu.bench import bench_env_steps
from uavirl_edu.cli import main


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
