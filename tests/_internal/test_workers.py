"""_internal.workers: tasks on this machine's processes (loky) or a Dask cluster, in order."""

import os

import numpy as np
import pytest
from joblib import delayed

from uavirl_edu._internal.workers import check_scheduler, run_in_workers


def _pid_and_sum(values):
    return os.getpid(), float(np.sum(values))


def test_calls_run_in_the_workers_in_order():
    done = run_in_workers([delayed(_pid_and_sum)(np.arange(k)) for k in range(6)], 2)
    assert [total for _, total in done] == [float(sum(range(k))) for k in range(6)]
    assert all(pid != os.getpid() for pid, _ in done)  # in worker processes, not here


def test_calls_run_on_a_dask_cluster_in_order():
    from distributed import LocalCluster

    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                      dashboard_address=None) as cluster:
        done = run_in_workers([delayed(_pid_and_sum)(np.arange(k)) for k in range(6)], 1,
                              cluster.scheduler_address)
    assert [total for _, total in done] == [float(sum(range(k))) for k in range(6)]
    assert all(pid != os.getpid() for pid, _ in done)  # in the cluster's worker processes


@pytest.mark.parametrize("scheduler", ["127.0.0.1:8786", "tcp://", "", 8786, b"tcp://x:1"])
def test_a_bad_scheduler_address_is_named(scheduler):
    with pytest.raises(ValueError, match=r"^scheduler = .* is invalid: expected None or a "
                       r"Dask scheduler's address, starting with one of \['tcp://'"):
        check_scheduler(scheduler)


def test_a_missing_distributed_is_named(monkeypatch):
    import importlib.util

    real = importlib.util.find_spec
    monkeypatch.setattr(importlib.util, "find_spec",
                        lambda name, *a: None if name == "distributed" else real(name, *a))
    with pytest.raises(ValueError, match=r"needs dask.distributed, which is not installed: "
                       r"pip install -c environment.txt -e \"\.\[cluster\]\""):
        check_scheduler("tcp://127.0.0.1:8786")
    check_scheduler(None)


def test_interruptible_runs_a_task_outside_the_main_thread():
    """A Dask worker runs its tasks in threads, where no signal handler can be set."""
    import threading

    from uavirl_edu._internal.workers import interruptible

    done = []
    thread = threading.Thread(target=lambda: done.append(interruptible(sum, [1, 2, 3])))
    thread.start()
    thread.join()
    assert done == [6]


def test_progress_counts_the_calls_and_keeps_their_order(capsys):
    done = run_in_workers([delayed(_pid_and_sum)(np.arange(k)) for k in range(4)], 2,
                          progress="tasks")
    assert [total for _, total in done] == [float(sum(range(k))) for k in range(4)]
    assert "4/4" in capsys.readouterr().err
