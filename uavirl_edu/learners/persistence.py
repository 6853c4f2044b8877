"""Saving and loading the policy learners: one file layout, signed, written atomically.

A learner's file holds ``format`` (what it is), ``version`` (of the layout), ``params`` (the
estimator's parameters), the fitted arrays and ``sha256``, the
:func:`~uavirl_edu._internal.loading.digest` of all the others. :class:`ModelFile` names one
learner's layout; :meth:`ModelFile.write` signs and writes it, :meth:`ModelFile.check_header` checks
the format and the version a file says it has before anything else is read.
"""

from __future__ import annotations

import os
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import IO, Any, TypeVar

from sklearn.base import BaseEstimator

from .._internal.atomic_files import atomic_write
from .._internal.loading import FileCheck, digest, short_repr

__all__ = ["ModelFile", "Estimator"]

Estimator = TypeVar("Estimator", bound=BaseEstimator)
"""The learner class a loader returns a fitted instance of."""


@dataclass(frozen=True)
class ModelFile:
    """The layout of one learner's files: ``format`` (e.g. ``"uavirl_edu.DQN"``), its
    ``version``, the names of its ``fields`` and ``what`` the errors call it (``"DQN"``)."""

    format: str
    version: int
    fields: tuple[str, ...]
    what: str

    def checker(self, path: str | os.PathLike) -> FileCheck:
        """The :class:`~uavirl_edu._internal.loading.FileCheck` of a file of this layout at
        ``path``."""
        return FileCheck(path, self.what)

    def write(self, path: str | os.PathLike, fields: dict[str, Any],
              write: Callable[[IO[bytes], dict[str, Any]], None],
              as_read: Callable[[dict[str, Any]], Mapping[str, Any]] | None = None,
              stored: Callable[[str], Any] = str) -> Path:
        """Sign ``fields`` (everything but ``sha256``) and write them with ``write(handle,
        fields)``, atomically; returns the path. ``sha256`` is ``stored(digest)`` of
        ``fields``, or of ``as_read(fields)``, the fields as the loader reads them back
        (tensors as arrays)."""
        fields["sha256"] = stored(digest(fields if as_read is None else as_read(fields)))
        return atomic_write(path, lambda handle: write(handle, fields))

    def check_header(self, check: FileCheck, fmt: object, version: object) -> None:
        """The ``format`` and ``version`` a file says it has: this layout's, or a
        ``ValueError`` naming the file and the field."""
        if not (isinstance(fmt, str) and fmt == self.format):
            raise check.error(f"holds {short_repr(fmt)}: not a {self.what} file (expected "
                              f"{self.format!r})", "format")
        if not (type(version) is int and version == self.version):
            raise check.error(f"says format version {short_repr(version)}, which is not "
                              f"supported: this version of uavirl_edu reads version "
                              f"{self.version}", "version")
