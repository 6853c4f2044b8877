"""The lock, ``environment.txt``: complete for ``pyproject.toml``, honest about this environment,
and used by both of the README's Quick start commands (and so by ``.ci/run``)."""

from __future__ import annotations

import re
import subprocess
import sys
import tomllib
from importlib import metadata
from pathlib import Path

import pytest
from packaging.markers import default_environment
from packaging.requirements import Requirement
from packaging.utils import canonicalize_name
from packaging.version import Version

ROOT = Path(__file__).resolve().parents[1]
LOCK = ROOT / "environment.txt"
PYPROJECT = ROOT / "pyproject.toml"


def _lock() -> dict[str, Version]:
    """The lock's pins, by canonical name; every line that is not a comment is ``name==version``."""
    pins: dict[str, Version] = {}
    for number, line in enumerate(LOCK.read_text().splitlines(), start=1):
        if not line.strip() or line.startswith("#"):
            continue
        match = re.fullmatch(r"([A-Za-z0-9][A-Za-z0-9._-]*)==([^\s;#]+)", line.strip())
        assert match, f"environment.txt line {number} is not name==version: {line!r}"
        name = canonicalize_name(match[1])
        assert name not in pins, f"environment.txt pins {name} twice"
        pins[name] = Version(match[2])
    return pins


def _project() -> dict:
    return tomllib.loads(PYPROJECT.read_text())["project"]


def _requirements() -> dict[str, list[Requirement]]:
    """pyproject.toml's requirements: ``""`` for the dependencies, then one list per extra."""
    project = _project()
    groups = {"": project["dependencies"], **project.get("optional-dependencies", {})}
    return {group: [Requirement(text) for text in texts] for group, texts in groups.items()}


def _installed_version(name: str) -> Version | None:
    try:
        return Version(metadata.version(name))
    except metadata.PackageNotFoundError:
        return None


def _public(version: Version) -> Version:
    """``2.13.0+cpu`` -> ``2.13.0``: the lock pins public versions."""
    return Version(version.public)


def test_every_requirement_of_pyproject_is_pinned_in_the_lock_within_its_range() -> None:
    pins = _lock()
    for group, requirements in _requirements().items():
        for requirement in requirements:
            name = canonicalize_name(requirement.name)
            where = f"pyproject.toml's {'dependencies' if not group else f'extra {group!r}'}"
            assert name in pins, f"{requirement.name} ({where}) is not in environment.txt"
            assert requirement.specifier.contains(pins[name], prereleases=True), (
                f"environment.txt pins {name}=={pins[name]}, outside {where}' {requirement}")


def test_torch_is_pinned_exactly_in_both_files() -> None:
    """A range, or a local label such as ``+cpu``, would pull another build than the CPU one."""
    torch = [str(requirement) for requirement in _requirements()[""]
             if canonicalize_name(requirement.name) == "torch"]
    assert torch == ["torch==2.13.0"]
    assert re.search(r"^torch==2\.13\.0$", LOCK.read_text(), re.MULTILINE)


def _applies(requirement: Requirement, extras: set[str]) -> bool:
    """Whether ``requirement`` holds on this machine for a distribution installed with one of
    ``extras`` (``""``: with none)."""
    if requirement.marker is None:
        return True
    environment = default_environment()
    return any(requirement.marker.evaluate({**environment, "extra": extra}) for extra in extras)


def _needed_here() -> tuple[dict[str, str], list[str]]:
    """Every distribution that pyproject.toml's dependencies and extras need on this machine,
    found through the installed metadata (canonical name -> who first asked for it), and the
    needed ones that are not installed."""
    needed: dict[str, str] = {}
    missing: list[str] = []
    seen: set[tuple[str, str]] = set()
    pending = [(requirement, f"pyproject.toml [{group or 'dependencies'}]")
               for group, requirements in _requirements().items() for requirement in requirements]
    while pending:
        requirement, asker = pending.pop()
        name = canonicalize_name(requirement.name)
        new_extras = {extra for extra in {"", *requirement.extras} if (name, extra) not in seen}
        if not new_extras:
            continue
        seen.update((name, extra) for extra in new_extras)
        needed.setdefault(name, asker)
        try:
            distribution = metadata.distribution(name)
        except metadata.PackageNotFoundError:
            missing.append(f"{name} (asked for by {asker})")
            continue
        for text in distribution.requires or []:
            if _applies(Requirement(text), new_extras):
                pending.append((Requirement(text), name))
    return needed, missing


def test_the_lock_is_exactly_what_the_project_installs_here() -> None:
    """The lock holds the packages that pyproject.toml's dependencies and extras need, each at the
    version this environment runs (the README's test command installs through the lock): no
    stale entry, none that nothing requires, none missing."""
    pins = _lock()
    needed, missing = _needed_here()
    assert missing == [], (f"not installed here, so the lock cannot be checked: {missing}; "
                           "install every extra through the lock")
    needed.pop(canonicalize_name(_project()["name"]), None)
    assert sorted(set(pins) - set(needed)) == [], "in environment.txt, but nothing requires it"
    assert sorted(set(needed) - set(pins)) == [], "required, but not in environment.txt"
    drifted = {name: (str(pins[name]), str(_installed_version(name))) for name in pins
               if _public(_installed_version(name)) != pins[name]}
    assert drifted == {}, "installed here at another version than the lock's (lock, installed)"


def test_pip_check_finds_no_broken_requirement() -> None:
    result = subprocess.run([sys.executable, "-m", "pip", "check"], capture_output=True,
                            text=True, timeout=120)
    assert result.returncode == 0, result.stdout + result.stderr


def _quick_start() -> list[str]:
    readme = (ROOT / "README.md").read_text()
    section = readme.split("\n## Quick start\n", 1)[1].split("\n## ", 1)[0]
    return re.findall(r"```bash\n(.*?)\n```", section, re.DOTALL)


def test_the_readme_quick_start_is_two_one_line_commands_that_install_through_the_lock() -> None:
    main_job, tests = _quick_start()
    for command in (main_job, tests):
        assert "\n" not in command
        installs = re.findall(r"pip install ([^&]*)", command)
        assert installs and all(arguments.startswith("-c environment.txt ")
                                for arguments in installs), command
    assert "uavirl_edu reproduce" in main_job
    assert "UAVIRL_FAST=1" in tests and "-m pytest" in tests and '".[test]"' in tests


def test_ci_runs_the_readme_test_command() -> None:
    """``.ci/run`` reads its command out of the README, so the two cannot drift apart."""
    script = (ROOT / ".ci" / "run").read_text()
    result = subprocess.run(["bash", "-c", script.split("# the command\n", 1)[1]
                             .split("\n# run it\n", 1)[0] + '\nprintf "%s" "$command"'],
                            capture_output=True, text=True, cwd=ROOT, timeout=60)
    assert result.returncode == 0, result.stderr
    assert result.stdout == _quick_start()[1]


@pytest.mark.parametrize("name", ["refresh-lock", "run"])
def test_the_ci_scripts_are_executable_bash(name: str) -> None:
    script = ROOT / ".ci" / name
    assert script.read_text().startswith("#!/usr/bin/env bash\n")
    result = subprocess.run(["bash", "-n", str(script)], capture_output=True, text=True)
    assert result.returncode == 0, result.stderr
