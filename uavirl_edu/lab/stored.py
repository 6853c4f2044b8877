"""Stored results of the chapters' long trainings: JSON files shipped in the package.

A chapter whose default budget trains for minutes loads its curves from here and offers a
control to retrain live. Each stored result has a builder (registered by its chapter's module
in :mod:`uavirl_edu.lab.chapters`) that recomputes it; ``python -m uavirl_edu lab data``
rebuilds them all. Files are plain JSON, written atomically.
"""

from __future__ import annotations

import json
import re
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any

from .._internal.atomic_files import atomic_write

__all__ = ["register_stored", "stored_builders", "load_stored", "build_stored", "STORED_DIR"]

STORED_DIR = Path(__file__).resolve().parents[1] / "data" / "chapters"
_BUILDERS: dict[str, Callable[[], dict[str, Any]]] = {}
_NAME = re.compile(r"\d\d-[a-z0-9][a-z0-9-]*")
"""A stored result's name: ``NN-what``, lower-case letters, digits and dashes (no path)."""


def _check_name(name: Any) -> None:
    if not (isinstance(name, str) and _NAME.fullmatch(name)):
        raise ValueError(f"name = {name!r} is invalid: expected 'NN-what' (NN the chapter, "
                         "then lower-case letters, digits and dashes)")


def register_stored(name: str, builder: Callable[[], dict[str, Any]]) -> None:
    """Register ``builder()``, which returns the JSON-serialisable result stored as
    ``name`` (``"NN-what"``, NN the chapter)."""
    _check_name(name)
    _BUILDERS[name] = builder


def stored_builders() -> Mapping[str, Callable[[], dict[str, Any]]]:
    """Every registered builder by name (the chapter modules are imported here)."""
    from .checker import exercises
    exercises()  # imports every chapter module, which registers its builders
    return dict(sorted(_BUILDERS.items()))


def load_stored(name: str) -> dict[str, Any]:
    """The stored result ``name`` (``"NN-what"``: a name, never a path); a missing or
    unreadable file, or one that does not hold a JSON object, names the command that
    rebuilds it."""
    _check_name(name)
    path = STORED_DIR / f"{name}.json"
    try:
        result = json.loads(path.read_text(encoding="utf-8"))
        if not isinstance(result, dict):
            raise ValueError(f"it holds a JSON {type(result).__name__}, not an object")
        return result
    except (OSError, ValueError, RecursionError) as error:
        raise ValueError(f"name = {name!r}: the stored result '{path}' cannot be read "
                         f"({error}); rebuild it with `python -m uavirl_edu lab data --only "
                         f"{name}`") from None


def build_stored(only: str | None = None, directory: Path = STORED_DIR) -> list[Path]:
    """Run the builders (or just ``only``) and write their JSON files; returns the paths."""
    builders = stored_builders()
    if only is not None and only not in builders:
        raise ValueError(f"only = {only!r} is invalid: expected one of {', '.join(builders)}")
    written = []
    for name, builder in builders.items():
        if only is None or name == only:
            text = json.dumps(builder(), indent=1, sort_keys=True) + "\n"
            written.append(atomic_write(directory / f"{name}.json",
                                        lambda handle: handle.write(text.encode("utf-8"))))
    return written
