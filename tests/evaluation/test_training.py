"""evaluation.training: the learners' runs spread over worker processes (joblib, loky)."""

import warnings

from uavirl_edu.evaluation.training import setup_channel, train_methods
from uavirl_edu.reproduce import reproduce_config


def test_a_training_is_not_taken_for_a_memory_leak():
    # loky takes a worker's memory reference after its first task and restarts a worker that
    # grows past it by 300 MB, warning "A worker stopped ...": the first task imports the
    # learners, so the trainings after it do not look like a leak
    config = reproduce_config(fast=True, n_runs=2)
    setup = setup_channel(config, config.channels[0])
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        trained = train_methods(setup, config, [0, 1])
    assert len(trained) == 2 and all(t.irl for t in trained)
    assert [str(w.message) for w in caught if "worker stopped" in str(w.message)] == []
