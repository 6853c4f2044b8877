"""Safe files: atomic writes (a temp file or folder, then rename), and SIGTERM turned into a
clean exit so that no temp file is left behind."""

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

__all__ = ["atomic_write", "atomic_folder", "exit_on_sigterm", "interrupt_once"]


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


def interrupt_once() -> None:
    """From now on the first SIGINT (Ctrl-C) raises KeyboardInterrupt and every later one is
    ignored: a command stopping its workers, writing its one line and exiting is not cut short
    by the presses that follow (a terminal signals the whole process group, again at each
    press). Only in the main thread and only over Python's default handler."""
    if (threading.current_thread() is not threading.main_thread()
            or signal.getsignal(signal.SIGINT) is not signal.default_int_handler):
        return

    def interrupt(signum: int, frame: object) -> None:
        signal.signal(signal.SIGINT, signal.SIG_IGN)
        raise KeyboardInterrupt

    signal.signal(signal.SIGINT, interrupt)


def atomic_write(path: str | os.PathLike, write: Callable[[BinaryIO], None]) -> Path:
    """Call ``write(file)`` on a temp file beside ``path``, then rename it onto ``path``.

    Either the whole new file ends up under ``path`` or, if ``write`` raises (or the process
    gets SIGTERM, see :func:`exit_on_sigterm`), nothing changes there: the temp file is
    removed, and so are the folders made for ``path`` (a full disk leaves no empty folder).
    """
    target = Path(path)
    with exit_on_sigterm():
        made = _make_folders(target.parent)
        try:
            fd, tmp_name = tempfile.mkstemp(prefix=_TEMP_PREFIX, suffix=".tmp",
                                            dir=target.parent)
            try:
                os.chmod(tmp_name, 0o666 & ~_umask())  # mkstemp makes 0600: the usual mode
                with os.fdopen(fd, "wb") as handle:
                    write(handle)
                    handle.flush()
                    os.fsync(handle.fileno())
                os.replace(tmp_name, target)
            except BaseException:
                Path(tmp_name).unlink(missing_ok=True)
                raise
        except BaseException:
            _remove_empty(made)
            raise
    return target


@contextlib.contextmanager
def atomic_folder(path: str | os.PathLike) -> Iterator[Path]:
    """Yield an empty temp folder inside ``path`` to write into; when the block ends without
    an exception, each file written there is renamed into ``path``.

    Every file arrives whole (a rename), replacing only the file of the same name: the
    other files of ``path``, and those another writer adds meanwhile, are kept, and a
    symlink ``path`` is written through. If the block raises (Ctrl-C, SIGTERM, an error),
    the temp folder is removed and ``path`` is left as it was (a folder made for it is
    removed too); a rename that fails part-way leaves every file whole, old or new. The
    temp folder lives inside ``path``, so only ``path`` must be writable, and its short name
    fits however long ``path``'s own name is.
    """
    target = Path(path)
    if target.exists() and not target.is_dir():
        raise ValueError(f"path = '{target}' is invalid: it is an existing file; expected a "
                         "folder or a new path")
    with exit_on_sigterm():
        made = _make_folders(target)
        staging: Path | None = None
        try:
            staging = Path(tempfile.mkdtemp(prefix=_TEMP_PREFIX, suffix=".partial",
                                            dir=target))
            os.chmod(staging, 0o777 & ~_umask())  # mkdtemp makes 0700: the usual mode
            yield staging
            _move_into(staging, target)
        except BaseException:
            if staging is not None:
                shutil.rmtree(staging, ignore_errors=True)
            _remove_empty(made)
            raise
        staging.rmdir()


_TEMP_PREFIX = ".uavirl-"
"""The name prefix of every temp file and folder written here."""


def _make_folders(folder: Path) -> list[Path]:
    """Make ``folder`` and its missing parents; the folders made, innermost first."""
    missing = []
    while not folder.exists() and not folder.is_symlink() and folder.parent != folder:
        missing.append(folder)
        folder = folder.parent
    for made in reversed(missing):
        made.mkdir()
    return missing


def _remove_empty(folders: list[Path]) -> None:
    """Remove each of ``folders`` (innermost first) that is still empty."""
    for folder in folders:
        with contextlib.suppress(OSError):
            folder.rmdir()


def _move_into(source: Path, target: Path) -> None:
    """Rename every file under ``source`` to the same place under ``target``, making the
    subfolders ``target`` lacks; a file of ``target`` is replaced only by one of the same
    name."""
    for entry in sorted(source.iterdir()):
        destination = target / entry.name
        if entry.is_dir() and not entry.is_symlink() and destination.is_dir():
            _move_into(entry, destination)
            entry.rmdir()
        else:
            os.replace(entry, destination)


def _umask() -> int:
    """The process's file-creation mask (read by setting and restoring it)."""
    mask = os.umask(0o022)
    os.umask(mask)
    return mask
