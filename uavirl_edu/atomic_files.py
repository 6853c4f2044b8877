"""Safe files: atomic writes (temp file or folder, then rename) and pickle-free loading."""

from __future__ import annotations

import contextlib
import os
import shutil
import signal
import tempfile
import threading
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import BinaryIO

__all__ = ["atomic_write", "atomic_folder", "exit_on_sigterm"]


@contextlib.contextmanager
def exit_on_sigterm() -> Iterator[None]:
    """Inside the block, SIGTERM raises ``SystemExit(143)`` instead of killing the process,
    so ``finally`` blocks and temp-file cleanups run before it ends.

    Only in the main thread and only where SIGTERM still has its default action (a kernel or
    server that handles it keeps its handler); nested blocks leave the outer one in charge.
    """
    if (threading.current_thread() is not threading.main_thread()
            or signal.getsignal(signal.SIGTERM) is not signal.SIG_DFL):
        yield
        return

    def terminate(signum: int, frame: object) -> None:
        raise SystemExit(128 + signum)

    signal.signal(signal.SIGTERM, terminate)
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, signal.SIG_DFL)


def atomic_write(path: str | os.PathLike, write: Callable[[BinaryIO], None]) -> Path:
    """Call ``write(file)`` on a temp file beside ``path``, then rename it onto ``path``.

    Either the whole new file ends up under ``path`` or, if ``write`` raises (or the process
    gets SIGTERM, see :func:`exit_on_sigterm`), nothing changes there and the temp file is
    removed.
    """
    target = Path(path)
    target.parent.mkdir(parents=True, exist_ok=True)
    with exit_on_sigterm():
        fd, tmp_name = tempfile.mkstemp(prefix=f".{target.name}.", suffix=".tmp",
                                        dir=target.parent)
        try:
            os.chmod(tmp_name, 0o666 & ~_umask())  # mkstemp makes 0600; give the usual mode
            with os.fdopen(fd, "wb") as handle:
                write(handle)
                handle.flush()
                os.fsync(handle.fileno())
            os.replace(tmp_name, target)
        except BaseException:
            Path(tmp_name).unlink(missing_ok=True)
            raise
    return target


@contextlib.contextmanager
def atomic_folder(path: str | os.PathLike) -> Iterator[Path]:
    """Yield an empty temp folder beside ``path`` to write into; when the block ends without
    an exception, that folder becomes ``path``.

    Entries of an existing ``path`` that the new folder does not hold are copied into it
    first, so files written by others survive. If the block raises (Ctrl-C, SIGTERM, an
    error), the temp folder is removed and ``path`` is left as it was.
    """
    target = Path(path)
    if target.exists() and not target.is_dir():
        raise ValueError(f"path = '{target}' is invalid: it is an existing file; expected a "
                         "folder or a new path")
    target.parent.mkdir(parents=True, exist_ok=True)
    with exit_on_sigterm():
        staging = Path(tempfile.mkdtemp(prefix=f".{target.name}.", suffix=".partial",
                                        dir=target.parent))
        retired: Path | None = None
        try:
            os.chmod(staging, 0o777 & ~_umask())  # mkdtemp makes 0700; give the usual mode
            yield staging
            if target.is_dir():
                for entry in target.iterdir():
                    kept = staging / entry.name
                    if kept.exists():
                        continue
                    if entry.is_dir() and not entry.is_symlink():
                        shutil.copytree(entry, kept, symlinks=True)
                    else:
                        shutil.copy2(entry, kept, follow_symlinks=False)
                retired = Path(tempfile.mkdtemp(prefix=f".{target.name}.", suffix=".old",
                                                dir=target.parent))
                os.replace(target, retired / target.name)
            os.replace(staging, target)
        except BaseException:
            if retired is not None and (retired / target.name).exists() and not target.exists():
                os.replace(retired / target.name, target)  # put the old folder back
            shutil.rmtree(staging, ignore_errors=True)
            raise
        finally:
            if retired is not None:
                shutil.rmtree(retired, ignore_errors=True)


def _umask() -> int:
    """The process's file-creation mask (read by setting and restoring it)."""
    mask = os.umask(0o022)
    os.umask(mask)
    return mask
