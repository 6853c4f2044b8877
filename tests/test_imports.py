"""The package's import graph has no cycle: every ``import`` counts, at the top of a module,
inside a function or under ``TYPE_CHECKING``."""

from __future__ import annotations

import ast
from pathlib import Path

PACKAGE = Path(__file__).resolve().parents[1] / "uavirl_edu"


def _module_name(path: Path, root: Path) -> str:
    parts = list(path.relative_to(root.parent).with_suffix("").parts)
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def import_graph(root: Path) -> dict[str, set[str]]:
    """Module -> the package's modules it imports (an import of ``pkg.mod.name`` counts as one
    of ``pkg.mod``; a module's imports of its own parent packages are left out, as
    ``from .. import x`` names the module ``x``)."""
    modules = {_module_name(p, root): p for p in root.rglob("*.py")}
    graph: dict[str, set[str]] = {name: set() for name in modules}
    for name, path in modules.items():
        package = name if path.name == "__init__.py" else name.rpartition(".")[0]
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if isinstance(node, ast.Import):
                targets = [alias.name for alias in node.names]
            elif isinstance(node, ast.ImportFrom):
                base = node.module or ""
                if node.level:
                    anchor = package.split(".")[:len(package.split(".")) - node.level + 1]
                    base = ".".join(anchor + ([node.module] if node.module else []))
                targets = [base] + [f"{base}.{alias.name}" for alias in node.names]
            else:
                continue
            for target in targets:
                while target and target not in modules:
                    target = target.rpartition(".")[0]
                if target and target != name and not name.startswith(target + "."):
                    graph[name].add(target)
    return graph


def cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """The strongly connected components of more than one module (Tarjan)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    found: list[list[str]] = []

    def visit(node: str) -> None:
        index[node] = low[node] = len(index)
        stack.append(node)
        for other in sorted(graph[node]):
            if other not in index:
                visit(other)
                low[node] = min(low[node], low[other])
            elif other in stack:
                low[node] = min(low[node], index[other])
        if low[node] == index[node]:
            component = []
            while True:
                member = stack.pop()
                component.append(member)
                if member == node:
                    break
            if len(component) > 1:
                found.append(sorted(component))

    for node in sorted(graph):
        if node not in index:
            visit(node)
    return found


def test_the_package_has_no_import_cycle() -> None:
    graph = import_graph(PACKAGE)
    assert "uavirl_edu.sim.models" in graph["uavirl_edu.sim.world"]  # the graph is read
    assert cycles(graph) == []


def test_a_cycle_through_a_function_level_import_is_found(tmp_path: Path) -> None:
    package = tmp_path / "pkg"
    (package / "sub").mkdir(parents=True)
    (package / "__init__.py").write_text("")
    (package / "sub" / "__init__.py").write_text("")
    (package / "a.py").write_text("from .sub import b\n")
    (package / "sub" / "b.py").write_text("def f():\n    from ..c import g\n")
    (package / "c.py").write_text("from typing import TYPE_CHECKING\nif TYPE_CHECKING:\n"
                                  "    import pkg.a\n")
    (package / "d.py").write_text("from . import c\n")
    assert cycles(import_graph(package)) == [["pkg.a", "pkg.c", "pkg.sub.b"]]


LAYERS = (
    ("_internal",),
    ("sim",),
    ("expert", "regret", "policy_tables", "bc", "baselines"),
    ("learners", "textbook"),
    ("irl",),
    ("evaluation",),
    ("plots",),
    ("reproduce",),
    ("widgets",),
    ("lab",),
    ("cli", "__main__"),
)
"""The rooms from the bottom up: the plumbing, the simulator (section 2), the expert and the
tables every method is scored by, the learners (sections 3.3-3.4), IRL (sections 3.1-3.2),
the evaluation and figures (section 4), and the controls, the lab kit and the command line."""


def layer_of(module: str) -> int | None:
    """The rank in ``LAYERS`` of a module of the package; ``None`` for the package root."""
    parts = module.split(".")
    if len(parts) == 1:
        return None
    for rank, rooms in enumerate(LAYERS):
        if parts[1] in rooms:
            return rank
    raise AssertionError(f"{module} is in no layer of LAYERS")


def imports_back_up(graph: dict[str, set[str]]) -> list[tuple[str, str]]:
    """The imports from a module to one of a higher layer (the package root left out)."""
    upward = []
    for module, targets in sorted(graph.items()):
        for target in sorted(targets):
            low, high = layer_of(module), layer_of(target)
            if low is not None and high is not None and high > low:
                upward.append((module, target))
    return upward


def test_fewer_than_five_imports_run_back_up_the_layers() -> None:
    graph = import_graph(PACKAGE)
    upward = imports_back_up(graph)
    assert ("uavirl_edu.cli.main", "uavirl_edu.reproduce") not in upward  # downward is allowed
    assert len(upward) < 5, upward


def test_an_import_back_up_is_counted(tmp_path: Path) -> None:
    package = tmp_path / "uavirl_edu"
    (package / "sim").mkdir(parents=True)
    (package / "__init__.py").write_text("")
    (package / "sim" / "__init__.py").write_text("")
    (package / "sim" / "env.py").write_text("def f():\n    from ..plots import world\n")
    (package / "plots.py").write_text("from .sim import env\n")
    assert imports_back_up(import_graph(package)) == [("uavirl_edu.sim.env", "uavirl_edu.plots")]


def _defined_names(tree: ast.Module) -> set[str]:
    """The names a module binds itself at its top level: functions, classes, assignments."""
    names: set[str] = set()
    for node in tree.body:
        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef)):
            names.add(node.name)
        elif isinstance(node, (ast.Assign, ast.AnnAssign, ast.AugAssign)):
            targets = node.targets if isinstance(node, ast.Assign) else [node.target]
            for target in targets:
                names.update(n.id for n in ast.walk(target) if isinstance(n, ast.Name))
        elif isinstance(node, (ast.If, ast.Try)):
            names.update(_defined_names(ast.Module(body=node.body, type_ignores=[])))
    return names


def borrowed_names(root: Path) -> list[str]:
    """Every ``from uavirl_edu.X import name`` (absolute or relative, in the package, its tests
    and notebooks' library) that reaches ``name`` through an ordinary module X which does not
    define it: a re-export. Packages (rooms' ``__init__``) may gather their modules' names."""
    modules = {_module_name(p, root): p for p in root.rglob("*.py")}
    defined = {name: _defined_names(ast.parse(path.read_text(encoding="utf-8")))
               for name, path in modules.items()}
    found = []
    for name, path in sorted(modules.items()):
        package = name if path.name == "__init__.py" else name.rpartition(".")[0]
        for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
            if not isinstance(node, ast.ImportFrom):
                continue
            base = node.module or ""
            if node.level:
                anchor = package.split(".")[:len(package.split(".")) - node.level + 1]
                base = ".".join(anchor + ([node.module] if node.module else []))
            if base not in modules or modules[base].name == "__init__.py":
                continue
            for alias in node.names:
                if f"{base}.{alias.name}" not in modules and alias.name not in defined[base]:
                    found.append(f"{name}: from {base} import {alias.name}")
    return found


def test_no_ordinary_module_re_exports_another_modules_name() -> None:
    assert borrowed_names(PACKAGE) == []


def test_a_re_export_is_found(tmp_path: Path) -> None:
    package = tmp_path / "pkg"
    package.mkdir()
    (package / "__init__.py").write_text("")
    (package / "a.py").write_text("def f():\n    pass\n")
    (package / "b.py").write_text("from .a import f\n")
    (package / "c.py").write_text("from .b import f\n")
    assert borrowed_names(package) == ["pkg.c: from pkg.b import f"]
