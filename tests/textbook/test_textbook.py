"""The textbook files: short, and free of the batched engine (also through what they import)."""

from __future__ import annotations

import ast
import importlib
import inspect

import pytest

ENGINE = ("uavirl_edu.irl", "uavirl_edu.irl.weights", "uavirl_edu.irl.mixture",
          "uavirl_edu.learners")
LINES = {"algorithm_1": 150, "algorithm_2": 150, "algorithm_3": 170}
"""At most about 150 lines with the docstring; Algorithm 3's docstring prints its 20-line
pseudo-code in two columns."""


def _imports(module_name: str) -> set[str]:
    """Every uavirl_edu module ``module_name`` imports, by absolute name."""
    module = importlib.import_module(module_name)
    found = set()
    for node in ast.walk(ast.parse(inspect.getsource(module))):
        if isinstance(node, ast.ImportFrom):
            base = importlib.util.resolve_name("." * node.level + (node.module or ""),
                                               module.__package__) if node.level else node.module
            found.add(base)
        elif isinstance(node, ast.Import):
            found |= {alias.name for alias in node.names}
    return {name for name in found if name and name.startswith("uavirl_edu")}


@pytest.mark.parametrize("name", sorted(LINES))
def test_each_textbook_file_is_short_and_imports_nothing_from_the_engine(name: str) -> None:
    module = f"uavirl_edu.textbook.{name}"
    assert len(inspect.getsource(importlib.import_module(module)).splitlines()) <= LINES[name]
    seen, todo = set(), [module]
    while todo:  # the textbook's own helpers count too
        current = todo.pop()
        seen.add(current)
        for imported in _imports(current):
            assert not imported.startswith(ENGINE), f"{current} imports {imported}"
            if imported.startswith("uavirl_edu.textbook") and imported not in seen:
                todo.append(imported)
