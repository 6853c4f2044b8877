"""Independent tasks run in parallel: on this machine's cores (joblib's loky processes) or on
a Dask cluster (joblib's ``dask`` backend, the ``cluster`` extra), and Ctrl-C that stops them."""

from __future__ import annotations

import importlib.util
import signal
import threading
from typing import Any

__all__ = ["run_in_workers", "interruptible", "check_scheduler", "SCHEDULER_SCHEMES"]

SCHEDULER_SCHEMES = ("tcp://", "tls://", "inproc://", "ucx://", "ws://", "wss://")
"""The address forms of a Dask scheduler (``distributed``'s communication protocols)."""


def check_scheduler(scheduler: Any) -> None:
    """Raise a clear ``ValueError`` unless ``scheduler`` is None or a Dask scheduler's address
    that this install can reach (``distributed`` installed: the ``cluster`` extra)."""
    if scheduler is None:
        return
    if not (isinstance(scheduler, str) and scheduler.startswith(SCHEDULER_SCHEMES)
            and len(scheduler) > len(scheduler.partition("://")[0]) + 3):
        raise ValueError(f"scheduler = {scheduler!r} is invalid: expected None or a Dask "
                         f"scheduler's address, starting with one of {list(SCHEDULER_SCHEMES)} "
                         "(e.g. tcp://127.0.0.1:8786)")
    if importlib.util.find_spec("distributed") is None:
        raise ValueError(f"scheduler = {scheduler!r} needs dask.distributed, which is not "
                         "installed: pip install -c environment.txt -e \".[cluster]\"")


def run_in_workers(calls: list[Any], n_jobs: int, scheduler: str | None = None,
                   progress: str | None = None) -> list[Any]:
    """Run joblib's delayed ``calls``, in order: in ``n_jobs`` worker processes of this
    machine (loky), or, given ``scheduler`` (a Dask scheduler's address, such as
    ``tcp://127.0.0.1:8786``), on that cluster's workers through joblib's ``dask`` backend.
    ``progress``: None, or the unit of a tqdm bar that counts the calls done.

    Ctrl-C in a terminal signals the whole process group. loky's workers are spawned with
    SIGINT ignored (a disposition a new process inherits: none is stopped while its
    interpreter starts), and ignore it afterwards except inside a task
    (:func:`interruptible`); the main process stops them.
    """
    from joblib import Parallel, parallel_config

    check_scheduler(scheduler)
    if scheduler is not None:
        from distributed import Client

        with Client(scheduler) as client, parallel_config(backend="dask", client=client):
            return _collect(Parallel(n_jobs=-1, return_as="generator"), calls, progress)
    with parallel_config(backend="loky", initializer=_prepare_worker):
        with Parallel(n_jobs=n_jobs, return_as="generator") as parallel:
            _spawn_ignoring_interrupts(parallel)
            return _collect(parallel, calls, progress)


def _collect(parallel: Any, calls: list[Any], progress: str | None) -> list[Any]:
    """The results of ``parallel(calls)`` in order, counted on a tqdm bar of unit
    ``progress`` (none when None)."""
    from tqdm.auto import tqdm

    with tqdm(total=len(calls), unit=f" {progress}", disable=progress is None) as bar:
        results = []
        for result in parallel(calls):
            results.append(result)
            bar.update()
        return results


def _spawn_ignoring_interrupts(parallel: Any) -> None:
    """Spawn the workers of ``parallel`` now, with SIGINT ignored for the few milliseconds
    that takes (loky spawns them at its first submit otherwise: ``_ensure_executor_running``
    is loky's own, and without it, or outside the main thread, nothing is done here). The
    first task is still a worker's first: loky measures its memory after it."""
    spawn = getattr(getattr(parallel._backend, "_workers", None), "_ensure_executor_running",
                    None)
    if spawn is None or threading.current_thread() is not threading.main_thread():
        return
    previous = signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:
        spawn()
    finally:
        signal.signal(signal.SIGINT, previous)


def _prepare_worker() -> None:
    """A worker process's initializer: SIGINT ignored outside :func:`interruptible`, and
    tqdm's lock a thread lock (a process lock of a stopped worker would be reported as
    leaked; the workers share no lock anyway)."""
    from tqdm import tqdm

    signal.signal(signal.SIGINT, signal.SIG_IGN)
    tqdm.set_lock(threading.RLock())


def interruptible(task: Any, *args: Any) -> Any:
    """``task(*args)`` in a worker, with SIGINT raising KeyboardInterrupt meanwhile (in a
    worker's main thread: a Dask worker runs its tasks in other threads, and stops them
    itself)."""
    if threading.current_thread() is not threading.main_thread():
        return task(*args)
    signal.signal(signal.SIGINT, signal.default_int_handler)
    try:
        return task(*args)
    finally:
        signal.signal(signal.SIGINT, signal.SIG_IGN)
