"""episode_log.EpisodeLog: the record written a block at a time is the record of a step-by-step
loop, whatever the blocks."""

from __future__ import annotations

import numpy as np
import pytest

from uavirl_edu.learners.episode_log import EpisodeLog

N_RUNS, N_EPISODES, HOP_LIMIT, N_STATES, START = 3, 9, 4, 10, 0


def _steps(seed: int, n_steps: int):
    """Random flights: states reached, with done in states 7-9 and at the hop limit."""
    rng = np.random.default_rng(seed)
    done = np.zeros(N_STATES, dtype=bool)
    done[7:] = True
    reached = np.zeros((N_RUNS, n_steps), dtype=np.int64)
    for run in range(N_RUNS):
        hops = 0
        for t in range(n_steps):
            hops += 1
            ends = hops == HOP_LIMIT or rng.random() < 0.2
            reached[run, t] = rng.integers(7, N_STATES) if ends else rng.integers(1, 7)
            hops = 0 if ends else hops
    trained = np.broadcast_to(rng.random(n_steps) < 0.6, (N_RUNS, n_steps))
    losses = rng.random((N_RUNS, n_steps)).astype(np.float32)
    reward = rng.normal(size=(N_RUNS, N_STATES)).astype(np.float32)
    return done, reward, reached, trained, losses


def _step_by_step(done, reward, reached, trained, losses):
    visited = np.full((N_RUNS, N_EPISODES, HOP_LIMIT + 1), -1)
    returns, sums = np.zeros((N_RUNS, N_EPISODES)), np.zeros((N_RUNS, N_EPISODES))
    counts = np.zeros((N_RUNS, N_EPISODES), dtype=np.int64)
    for run in range(N_RUNS):
        episode, step = 0, 0
        visited[run, 0, 0] = START
        for t in range(reached.shape[1]):
            if episode >= N_EPISODES:
                break
            step += 1
            visited[run, episode, step] = reached[run, t]
            returns[run, episode] += reward[run, reached[run, t]]
            if trained[run, t]:
                sums[run, episode] += losses[run, t]
                counts[run, episode] += 1
            if done[reached[run, t]]:
                episode, step = episode + 1, 0
                if episode < N_EPISODES:
                    visited[run, episode, 0] = START
    return visited, returns, sums, counts


@pytest.mark.parametrize("block", [1, 3, 7, 200])
def test_blocks_of_any_size_give_the_step_by_step_record(block):
    done, reward, reached, trained, losses = _steps(0, 60)  # past the 9 episodes of a run
    log = EpisodeLog(N_RUNS, N_EPISODES, HOP_LIMIT, START, done, reward)
    for begin in range(0, reached.shape[1], block):
        part = slice(begin, begin + block)
        log.write(reached[:, part], trained[:, part], losses[:, part])
    visited, returns, sums, counts = _step_by_step(done, reward, reached, trained, losses)
    np.testing.assert_array_equal(log.visited, visited)
    np.testing.assert_array_equal(log.returns, returns)  # summed in the same order
    np.testing.assert_array_equal(log.gradient_steps, counts.sum(axis=1))
    with np.errstate(invalid="ignore"):
        np.testing.assert_array_equal(log.losses, np.where(counts > 0, sums / counts, np.nan))
    assert (log.episode >= N_EPISODES).all()
