"""Chapter 5's exercises (lab.check) and stored results (lab.stored)."""

import numpy as np
import pytest

from uavirl_edu import DEFAULT_EXPERT_WEIGHTS, lab
from uavirl_edu.env import encode_action
from uavirl_edu.lab.chapters.ch05_qlearning_lfa import LEARNER_SETTINGS, SEEDS
from uavirl_edu.lab.stored import load_stored, stored_builders
from uavirl_edu.learners import QLearningLFA
from uavirl_edu.learners.basis import distinct_observations
from uavirl_edu.learners.flat_mdp import FlatMDP
from uavirl_edu.learners.qlearning_lfa import exploration_draws
from uavirl_edu.regret import regret

W = np.array(DEFAULT_EXPERT_WEIGHTS)


@pytest.fixture(scope="module")
def mdp(env):
    return FlatMDP.from_env(env, W)


def _two_steps_by_hand(mdp, alpha=0.01, gamma=0.99, seed=7):
    draws = exploration_draws(np.random.default_rng(seed), 36)
    (_, a0), (_, a1) = next(draws), next(draws)
    raw = lambda state: np.r_[1.0, mdp.phi[state]]  # noqa: E731
    s1 = mdp.next_state[mdp.start, a0]
    s2 = mdp.next_state[s1, a1]
    theta = np.zeros((36, 6))
    theta[a0] = alpha * mdp.reward[s1] * raw(mdp.start)
    q_plus = mdp.reward[s2] + gamma * np.max(theta @ raw(s2))
    theta[a1] += alpha * (q_plus - theta[a1] @ raw(s1)) * raw(s1)
    return theta


def test_td_step_right_wrong_malformed_and_unsolved(env, mdp):
    inputs = dict(env=env, weights=W, alpha=0.01, gamma=0.99, seed=7)
    theta = _two_steps_by_hand(mdp)
    assert lab.check("05-td-step", theta, **inputs).solved
    wrong = theta.copy()
    wrong[0, 0] += 1e-3
    assert lab.check("05-td-step", wrong, **inputs).status == "not yet right"
    assert lab.check("05-td-step", theta[:, 1:], **inputs).status == "malformed"
    assert lab.check("05-td-step", None, **inputs).status == "not solved yet"


def test_one_hot_x(mdp):
    state = int(mdp.next_state[mdp.start, encode_action(move=1, power_index=3)])
    observations = distinct_observations(mdp.phi)
    x = np.zeros(len(observations))
    x[np.flatnonzero((observations == mdp.phi[state].astype(np.float32)).all(axis=1))[0]] = 1
    assert lab.check("05-one-hot-x", x, mdp=mdp, state=state).solved
    assert lab.check("05-one-hot-x", np.roll(x, 1), mdp=mdp, state=state).status == \
        "not yet right"
    assert lab.check("05-one-hot-x", "one", mdp=mdp, state=state).status == "malformed"


def test_normalised_regret(env):
    model = QLearningLFA(n_episodes=40, random_state=0).fit(env, W)
    score = regret(model, env, W)
    right = ((score.optimal[0] - score.policy[0]) / (score.optimal[0] - score.random[0]),
             np.mean(score.optimal - score.policy) / np.mean(score.optimal - score.random))
    inputs = dict(model=model, env=env, weights=W)
    assert lab.check("05-normalised-regret", right, **inputs).solved
    swapped = (np.mean(score.optimal - score.policy) / np.mean(score.optimal - score.random)
               + 0.5, right[0])
    assert lab.check("05-normalised-regret", swapped, **inputs).status == "not yet right"
    assert lab.check("05-normalised-regret", right[0], **inputs).status == "malformed"


def test_stored_results_are_registered_and_shipped():
    assert {"05-learner-comparison", "05-irl-fig7"} <= set(stored_builders())
    comparison = load_stored("05-learner-comparison")
    assert comparison["n_episodes"] == 10_000 and comparison["seeds"] == list(SEEDS)
    assert [entry["name"] for entry in comparison["settings"]] == list(LEARNER_SETTINGS)
    for entry in comparison["settings"]:
        assert len(entry["normalised_source"]) == len(SEEDS) == len(entry["arrives"])
        assert len(entry["greedy_moves"]) == 25
    assert len(comparison["settings"][0]["episode_returns"]) == 10_000
    irl = load_stored("05-irl-fig7")
    assert [run["seed"] for run in irl["runs"]] == irl["seeds"]
    first = irl["runs"][0]["history"]
    assert [r["iteration"] for r in first] == list(range(1, len(first) + 1))
    assert all(len(r["episode_returns"]) == 10_000 for r in first if "episode_returns" in r)
