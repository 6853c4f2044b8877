"""Chapter 5's exercises (lab.check) and stored results (lab.stored)."""

import numpy as np
import pytest

from uavirl_edu import DEFAULT_EXPERT_WEIGHTS, SimConfig, UAVEnv, lab
from uavirl_edu.sim.env import encode_action
from uavirl_edu.lab.chapters.ch05_qlearning_lfa import LEARNER_SETTINGS, LOOP_SETTINGS, SEEDS
from uavirl_edu.lab.stored import load_stored, stored_builders
from uavirl_edu.learners import QLearningLFA
from uavirl_edu.learners.basis import distinct_observations
from uavirl_edu.sim.mdp import FlatMDP
from uavirl_edu.regret import regret
from uavirl_edu.textbook import algorithm_2

W = np.array(DEFAULT_EXPERT_WEIGHTS)


@pytest.fixture(scope="module")
def mdp(env):
    return FlatMDP.from_env(env, W)


@pytest.fixture(scope="module")
def small_env():
    """The chapter's small world (part 1): 2x3 cells, hop limit 3, the expert's weights."""
    return UAVEnv(SimConfig(n_rows=2, n_cols=3, hop_limit=3, ue_layout="random", n_ues=12,
                            ue_seed=9, source_cell=0, destination_cell=5), weights=W)


# -- 05-td-step ------------------------------------------------------------------------------
@pytest.fixture(scope="module")
def td_setup(small_env):
    """The chapter's setup: made-up models, one raw-basis step from the source."""
    theta = np.random.default_rng(5).normal(0.0, 0.5, (36, 6))
    obs, _ = small_env.reset()
    action = encode_action(move=2, power_index=4)
    obs_next, reward, terminated, _, _ = small_env.step(action)
    return dict(theta=theta, x_s=algorithm_2.raw_basis(obs), action=action, reward=reward,
                x_next=algorithm_2.raw_basis(obs_next), terminated=terminated, gamma=0.99,
                alpha=0.1)


def _step_by_hand(theta, x_s, action, reward, x_next, terminated, gamma, alpha,
                  bootstrap=True, every_row=False):
    after = theta.copy()
    q_plus = reward + (gamma * np.max(theta @ x_next) if bootstrap and not terminated else 0.0)
    rows = slice(None) if every_row else action
    after[rows] += alpha * (q_plus - theta[action] @ x_s) * x_s
    return after


def test_td_step_setup_has_a_bootstrap_term_and_a_prediction(td_setup):
    s = td_setup
    assert not s["terminated"]
    assert abs(s["gamma"] * np.max(s["theta"] @ s["x_next"])) > 0.1
    assert abs(s["theta"][s["action"]] @ s["x_s"]) > 0.1


def test_td_step_right_wrong_malformed_and_unsolved(td_setup):
    right = _step_by_hand(**td_setup)
    assert lab.check("05-td-step", right, **td_setup).solved
    no_bootstrap = _step_by_hand(**td_setup, bootstrap=False)
    assert lab.check("05-td-step", no_bootstrap, **td_setup).status == "not yet right"
    every_row = _step_by_hand(**td_setup, every_row=True)
    assert lab.check("05-td-step", every_row, **td_setup).status == "not yet right"
    assert lab.check("05-td-step", right[:, 1:], **td_setup).status == "malformed"
    assert lab.check("05-td-step", None, **td_setup).status == "not solved yet"


# -- 05-episode-loop -------------------------------------------------------------------------
def _algorithm_2(mistake=None):
    """The chapter's solution of the episode loop, or one with a plausible ``mistake``."""
    gamma, alpha, epsilon_min = (LOOP_SETTINGS[k] for k in ("gamma", "alpha", "epsilon_min"))

    def update(theta, x_s, action, reward, x_next, terminated, truncated):
        if mistake == "no bootstrap at the hop limit":
            terminated = terminated or truncated
        if mistake == "bootstrap on the destination":
            terminated = False
        if mistake == "no bootstrap at all":
            terminated = True
        if mistake == "every row":
            q_plus = reward + (0.0 if terminated else gamma * np.max(theta @ x_next))
            theta += alpha * (q_plus - theta[action] @ x_s) * x_s
            return
        algorithm_2.td_update(theta, x_s, action, reward, x_next, terminated, gamma, alpha)

    def my_algorithm_2(env, feature_map, seed, n_episodes):
        n_actions = env.action_space.n
        draws = algorithm_2.exploration_draws(np.random.default_rng(seed), n_actions)
        obs, _ = env.reset(seed=seed)
        theta = np.zeros((n_actions, len(feature_map(obs))))
        epsilon = 1.0
        for episode in range(n_episodes):
            if mistake == "not solved":
                raise NotImplementedError()
            obs, _ = env.reset()
            x_s = feature_map(obs)
            terminated = truncated = False
            while not (terminated or truncated):
                u, random_action = next(draws)
                greedy = int(np.argmax(theta @ x_s))
                action = random_action if u < epsilon else greedy
                obs, reward, terminated, truncated, _ = env.step(action)
                x_next = feature_map(obs)
                update(theta, x_s, action, reward, x_next, terminated, truncated)
                x_s = x_next
            if epsilon > epsilon_min and episode > n_episodes / 10:
                epsilon = max(epsilon - 1 / n_episodes, epsilon_min)
        return theta
    return my_algorithm_2


def test_episode_loop_solution_passes_public_and_hidden_checks(small_env):
    answer = _algorithm_2()
    assert lab.check("05-episode-loop", answer, env=small_env).solved
    assert lab.check("05-episode-loop", answer, hidden=True, env=small_env).solved


@pytest.mark.parametrize("mistake", ["no bootstrap at the hop limit",
                                     "bootstrap on the destination", "no bootstrap at all",
                                     "every row"])
def test_episode_loop_rejects_plausible_mistakes(small_env, mistake):
    verdict = lab.check("05-episode-loop", _algorithm_2(mistake), env=small_env)
    assert verdict.status == "not yet right", verdict.message


def test_episode_loop_unsolved_and_malformed(small_env):
    assert lab.check("05-episode-loop", _algorithm_2("not solved"),
                     env=small_env).status == "not solved yet"
    assert lab.check("05-episode-loop", lambda env: None, env=small_env).status == "malformed"
    assert lab.check("05-episode-loop", np.zeros((36, 6)), env=small_env).status == "malformed"


# -- 05-one-hot-x, 05-normalised-regret ------------------------------------------------------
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


def test_the_td_step_graded_on_inputs_the_student_cannot_change() -> None:
    """At grading the hidden check rebuilds the step's inputs: an answer computed after the
    student set gamma = 0 in the notebook passes the public check on those inputs, and fails
    the hidden one."""
    from uavirl_edu.lab.chapters.ch05_qlearning_lfa import td_step_inputs, td_step_reference

    inputs = td_step_inputs()
    assert lab.check("05-td-step", td_step_reference(**inputs), hidden=True, **inputs).solved
    tampered = {**inputs, "gamma": 0.0}
    no_bootstrap = td_step_reference(**tampered)
    assert lab.check("05-td-step", no_bootstrap, **tampered).solved
    assert not lab.check("05-td-step", no_bootstrap, hidden=True, **inputs).solved
