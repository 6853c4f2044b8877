"""Chapter 4's exercises (G and h of eqs. (21)-(22), the projection step, the hyper distance
of Algorithm 1) and its stored Q-learning result."""

from __future__ import annotations

import numpy as np
import pytest

from uavirl_edu import lab
from uavirl_edu.expert import OptimalExpert
from uavirl_edu.irl import ApprenticeshipLearning, max_margin_weights, svm_qp
from uavirl_edu.lab.chapters.ch04_apprenticeship_qp import (QLEARNING_IRL_SETTINGS,
                                                             irl_runs_record)
from uavirl_edu.lab.stored import load_stored, stored_builders
from uavirl_edu.learners import QLearningLFA


@pytest.fixture(scope="module")
def setup(env, expert_demos):
    demos = expert_demos
    perfect = ApprenticeshipLearning(OptimalExpert(), random_state=0, progress=False).fit(demos, env)
    return env, demos, perfect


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


def test_hyper_distance_rebuilt_from_the_qp(setup):
    _, _, irl = setup
    for i in range(1, irl.n_iter_ + 1):  # the exercise's recipe gives every iteration's record
        w = max_margin_weights(irl.mu_expert_, irl.mu_learners_[:i])
        gap = irl.mu_expert_ - irl.mu_learners_[i]
        answer = (abs(w @ gap), np.linalg.norm(gap))
        assert lab.check("04-hyper-distance", answer, irl=irl, iteration=i).solved
    w = max_margin_weights(irl.mu_expert_, irl.mu_learners_[:2])
    gap = irl.mu_expert_ - irl.mu_learners_[2]
    assert lab.check("04-hyper-distance", (w @ gap, 0.0), irl=irl, iteration=2
                     ).status == "not yet right"
    assert lab.check("04-hyper-distance", 1.0, irl=irl, iteration=2).status == "malformed"
    assert lab.check("04-hyper-distance", None, irl=irl, iteration=2).status == "not solved yet"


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


def test_irl_runs_record_of_a_small_live_run(setup):
    env, demos, _ = setup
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
