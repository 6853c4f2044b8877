"""Chapter 4's exercises (G and h of eqs. (21)-(22), Algorithm 1's loop, the projection step)
and its stored Q-learning result."""

from __future__ import annotations

import numpy as np
import pytest

from uavirl_edu import lab
from uavirl_edu.irl.apprenticeship import ApprenticeshipLearning
from uavirl_edu.irl.weights import svm_qp
from uavirl_edu.sim.policies import RandomPolicy
from uavirl_edu.textbook.algorithm_1 import (apprenticeship_learning, expert_feature_expectation,
                                             run_simulation, solve_qp)
from uavirl_edu.lab.chapters.ch04_apprenticeship_qp import (QLEARNING_IRL_SETTINGS, exact_planner,
                                                            irl_runs_record, small_world)
from uavirl_edu.lab.stored import load_stored, stored_builders
from uavirl_edu.learners import QLearningLFA


def qp_g_h(mu_e, mus):
    return np.vstack([-np.asarray(mu_e), mus]), -np.ones(len(mus) + 1)


def test_qp_matrices_right_wrong_malformed_unsolved(capsys):
    assert lab.check("04-qp-matrices", qp_g_h).solved
    wrong = lab.check("04-qp-matrices", lambda e, m: (qp_g_h(e, m)[0], -qp_g_h(e, m)[1]))
    assert wrong.status == "not yet right" and "h:" in wrong.message
    assert lab.check("04-qp-matrices", lambda e, m: (np.vstack([e, m]), -np.ones(len(m) + 1))
                     ).status == "not yet right"
    assert lab.check("04-qp-matrices", lambda e, m: qp_g_h(e, m)[0]).status == "malformed"

    def unsolved(mu_e, mus):
        raise NotImplementedError()
    assert lab.check("04-qp-matrices", unsolved).status == "not solved yet"
    assert "Traceback" not in capsys.readouterr().out


def test_qp_matrices_reference_is_svm_qp():
    exercise = lab.exercises()["04-qp-matrices"]
    for mu_e, mus in exercise.cases:
        g, h = exercise.reference(mu_e, mus)
        qp = svm_qp(mu_e, mus)
        assert np.array_equal(g, qp.G) and np.array_equal(h, qp.h)
        assert g.shape == (len(mus) + 1, len(mu_e)) and h.shape == (len(mus) + 1,)


def test_projection_step():
    def step(mu_e, bar, mu):
        d = mu - bar
        return bar + np.clip(d @ (mu_e - bar) / (d @ d), 0, 1) * d

    def unclipped(mu_e, bar, mu):
        d = mu - bar
        return bar + d @ (mu_e - bar) / (d @ d) * d
    assert lab.check("04-projection-step", step).solved
    assert lab.check("04-projection-step", unclipped).status == "not yet right"
    assert lab.check("04-projection-step", lambda e, b, m: m).status == "not yet right"


def make_loop(append=True, stop_on="D", returned="stopping", normalise=True):
    """Algorithm 1's loop as the chapter's exercise asks for it (the defaults), or with one
    plausible mistake."""
    def loop(demonstrations, env, inner_rl, epsilon=0.1, max_iter=10, gamma=0.99,
             random_state=None):
        seeds = np.random.default_rng(random_state).integers(2**31 - 1, size=max_iter + 1)
        mu_E = expert_feature_expectation(demonstrations, gamma)
        mus = [run_simulation(env, RandomPolicy(env, int(seeds[0])), gamma, int(seeds[0]))]
        weights = []
        for i in range(1, max_iter + 1):
            w = solve_qp(mu_E, mus)
            if not normalise:
                w = 2 * w
            policy = inner_rl(env, w)
            mu_i = run_simulation(env, policy, gamma, int(seeds[i]))
            if append:
                mus.append(mu_i)
            weights.append(w)
            gap = mu_E - mu_i
            if (abs(w @ gap) if stop_on == "D" else np.linalg.norm(gap)) < epsilon:
                break
        return weights, {"stopping": i, "max_iter": max_iter, "zero-based": i - 1}[returned]
    return loop


def test_algorithm_1_loop_reference_passes_public_and_hidden_checks():
    assert lab.check("04-algorithm-1-loop", make_loop()).solved
    assert lab.check("04-algorithm-1-loop", make_loop(), hidden=True).solved


@pytest.mark.parametrize("mistake", [
    {"append": False},          # the QP never sees the new mu_i
    {"stop_on": "norm"},        # stops on ||mu_E - mu_i|| instead of D
    {"returned": "max_iter"},   # returns the last allowed iteration, not the stopping one
    {"returned": "zero-based"},  # the stopping iteration counted from 0
    {"normalise": False},       # line 8 forgotten
])
def test_algorithm_1_loop_rejects_plausible_mistakes(mistake):
    verdict = lab.check("04-algorithm-1-loop", make_loop(**mistake))
    assert verdict.status == "not yet right", verdict.message


@pytest.mark.parametrize("fixed", ["epsilon", "max_iter"])
def test_algorithm_1_loop_hidden_cases_catch_what_the_public_one_misses(fixed):
    def ignores_one_argument(demonstrations, env, inner_rl, epsilon=0.1, max_iter=10,
                             gamma=0.99, random_state=None):
        return make_loop()(demonstrations, env, inner_rl,
                           0.1 if fixed == "epsilon" else epsilon,
                           10 if fixed == "max_iter" else max_iter, gamma, random_state)
    assert lab.check("04-algorithm-1-loop", ignores_one_argument).solved
    assert lab.check("04-algorithm-1-loop", ignores_one_argument,
                     hidden=True).status == "not yet right"
    cases = lab.exercises()["04-algorithm-1-loop"].hidden_cases()
    assert any(case[1].config.n_cells == 6 for case in cases)  # the small world is hidden


def test_algorithm_1_loop_malformed_and_unsolved_answers():
    def unsolved(*args):
        raise NotImplementedError()
    assert lab.check("04-algorithm-1-loop", unsolved).status == "not solved yet"
    assert lab.check("04-algorithm-1-loop", lambda *a: make_loop()(*a)[0]
                     ).status == "malformed"
    assert lab.check("04-algorithm-1-loop", lambda *a: (make_loop()(*a)[0], 4.0)
                     ).status == "malformed"
    assert lab.check("04-algorithm-1-loop", lambda *a: (make_loop()(*a)[0], True)
                     ).status == "malformed"


def test_algorithm_1_loop_reference_is_the_textbook_with_the_exact_planner(env, expert_demos):
    (case,) = lab.exercises()["04-algorithm-1-loop"].cases()
    assert case[2] is exact_planner and case[3:] == (0.1, 10, 0.99, 0)
    book = apprenticeship_learning(expert_demos, env, exact_planner, random_state=0)
    weights, stop = lab.exercises()["04-algorithm-1-loop"].reference(*case)
    np.testing.assert_array_equal(weights, book.weights)
    assert stop == book.stopping_iteration and small_world().config.n_cells == 6


def test_stored_qlearning_result_matches_the_chapter_setup():
    assert "04-qlearning-irl" in stored_builders()
    stored = load_stored("04-qlearning-irl")
    for key in ("n_episodes", "seeds", "epsilon", "max_iter", "gamma"):
        assert stored[key] == QLEARNING_IRL_SETTINGS[key]
    assert [run["seed"] for run in stored["runs"]] == QLEARNING_IRL_SETTINGS["seeds"]
    for run in stored["runs"]:
        n = run["n_iter"]
        for key in ("weights", "hyper_distances", "distances", "n_dropped", "regret", "paths"):
            assert len(run[key]) == n
        assert run["returned_iteration"] == n - 1  # Algorithm 1 returns its last iteration
        assert run["converged"] == (run["hyper_distances"][-1] < stored["epsilon"])
        assert all(abs(np.linalg.norm(w) - 1) < 1e-9 for w in run["weights"])


def test_irl_runs_record_of_a_small_live_run(env, expert_demos):
    demos = expert_demos
    runs = ApprenticeshipLearning(QLearningLFA(n_episodes=40), max_iter=2, progress=False
                                  ).fit_runs(demos, env, [3])
    record = irl_runs_record(runs, env, [3], 40)
    (run,) = record["runs"]
    irl = runs[0]
    assert record["n_episodes"] == 40 and run["seed"] == 3 and run["n_iter"] == irl.n_iter_
    assert run["hyper_distances"] == [r.hyper_distance for r in irl.history_]
    assert run["paths"] == [list(r.trajectory.cells) for r in irl.history_]
    assert run["returned_iteration"] == irl.returned_iteration_
    assert np.allclose(record["mu_expert"], irl.mu_expert_)
    with pytest.raises(ValueError, match="seeds"):
        irl_runs_record(runs, env, [3, 4], 40)
