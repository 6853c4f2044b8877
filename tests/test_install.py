"""The README's offline route: a wheelhouse built through the lock, a non-editable install from
it with no index and no network, and a chapter run from outside the clone."""

import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import nbformat
import pytest

ROOT = Path(__file__).resolve().parents[1]
README = (ROOT / "README.md").read_text(encoding="utf-8")
OFFLINE = README.split("\n## Lab machines: offline installs", 1)[1].split("\n## ", 1)[0]
CHAPTER = "07_behavioral_cloning.ipynb"  # reads the 25-run results: needs UAVIRL_RESULTS here


def _readme_line(pattern: str) -> str:
    """The one command line of the README's offline section that matches ``pattern``."""
    lines = [line for line in OFFLINE.splitlines() if re.search(pattern, line)]
    assert len(lines) == 1, f"README.md's offline section: {len(lines)} lines match {pattern!r}"
    return lines[0]


def _isolated_env() -> dict[str, str]:
    """The environment with no pip configuration at all (no find-links, no extra index)."""
    env = {key: value for key, value in os.environ.items()
           if not key.startswith("PIP_") and key not in ("UAVIRL_FAST", "UAVIRL_RESULTS")}
    env["PIP_CONFIG_FILE"] = os.devnull  # pip then reads no configuration file
    return env


def _without_network(command: str) -> list[str]:
    """``command`` in a shell in a network namespace of its own: loopback (a kernel's ports)
    and nothing else."""
    shell = ["bash", "-euo", "pipefail", "-c", f"ip link set lo up && {command}"]
    if shutil.which("unshare") and shutil.which("ip") and subprocess.run(
            ["unshare", "-n", "true"], capture_output=True).returncode == 0:
        return ["unshare", "-n", *shell]
    pytest.skip("no network namespace here (unshare -n): cannot prove the install is offline")


def _source_copy(target: Path) -> Path:
    """A copy of the clone's sources, so that the build leaves nothing in the clone."""
    ignored = shutil.ignore_patterns(".git", ".venv", "build", "*.egg-info", "__pycache__",
                                     "figures", "notebooks", "tests")
    shutil.copytree(ROOT, target, ignore=ignored)
    return target


@pytest.mark.skipif(sys.platform != "linux", reason="the lab machines' route is tested on Linux")
def test_a_non_editable_install_from_a_wheelhouse_with_no_network_runs_a_chapter(tmp_path):
    source = _source_copy(tmp_path / "uavirl_edu_copy")
    download = _readme_line(r"pip download .*-r environment\.txt")
    subprocess.run(["bash", "-euo", "pipefail", "-c", download], cwd=source, check=True,
                   capture_output=True)  # the machine's own pip configuration and index
    wheels = list((source / "wheelhouse").glob("*.whl"))
    assert any(w.name.startswith("torch-2.13.0") for w in wheels) and len(wheels) > 100

    install = _readme_line(r'pip install --no-index [^"]*environment\.txt "\.\[test\]"$')
    done = subprocess.run(_without_network(install), cwd=source, env=_isolated_env(),
                          capture_output=True, text=True)
    assert done.returncode == 0, done.stderr[-3000:]
    python = source / ".venv" / "bin" / "python"

    elsewhere = tmp_path / "lab"
    elsewhere.mkdir()
    shutil.copy(ROOT / "notebooks" / CHAPTER, elsewhere / CHAPTER)
    where = subprocess.run([python, "-c", "import uavirl_edu; print(uavirl_edu.__file__)"],
                           cwd=elsewhere, capture_output=True, text=True, check=True)
    assert "site-packages" in where.stdout  # the copy, not the clone

    env = _isolated_env()
    missing = subprocess.run(
        [python, "-c", "from uavirl_edu.lab.experiment_file import load_results; "
         "load_results()"], cwd=elsewhere, env=env, capture_output=True, text=True)
    assert missing.returncode == 1
    assert "ValueError: path = None is invalid here" in missing.stderr
    assert "set the environment variable UAVIRL_RESULTS" in missing.stderr

    env["UAVIRL_RESULTS"] = str(ROOT / "figures" / "results.json")
    env["PATH"] = f"{python.parent}{os.pathsep}{env.get('PATH', '')}"  # the venv's kernel
    run = subprocess.run(_without_network(
        f"'{python}' -m nbconvert --to notebook --execute --output executed.ipynb {CHAPTER}"),
        cwd=elsewhere, env=env, capture_output=True, text=True)
    assert run.returncode == 0, run.stderr[-3000:]
    executed = nbformat.read(elsewhere / "executed.ipynb", as_version=4)
    errors = [output for cell in executed.cells if cell.cell_type == "code"
              for output in cell.get("outputs", []) if output.output_type == "error"]
    assert errors == [] and sum(cell.cell_type == "code" for cell in executed.cells) > 5
