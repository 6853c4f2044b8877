"""irl: eq. (15) feature expectations, the max-margin QP (eq. 17-19) against an independent
brute-force solver, the infeasible case, the projection method, and Algorithm 1."""

import itertools
import logging

import numpy as np
import pytest
from cvxopt import solvers
from hypothesis import given, settings
from hypothesis import strategies as st
from sklearn.exceptions import NotFittedError

from uavirl_edu import Trajectory, rollout
from uavirl_edu.expert import OptimalExpert, demonstrate
from uavirl_edu.irl.mixture import MixturePolicy
from uavirl_edu.irl.apprenticeship import ApprenticeshipLearning, feature_expectation
from uavirl_edu.irl.weights import (max_margin_weights, projection_points, projection_weights,
                                    solve_max_margin, svm_qp)
from uavirl_edu.learners import QLearningLFA


@pytest.fixture(scope="module")
def demos(env, expert):
    return demonstrate(env, expert, 3, np.random.default_rng(0))


def brute_force_qp(G, h):
    """min ||w||^2 s.t. G w <= h by enumerating active sets: the optimum is the min-norm point
    of {G_S w = h_S} for its active set S, so it is the smallest feasible such point."""
    best = None
    k = G.shape[1]
    for size in range(1, min(k, G.shape[0]) + 1):
        for rows in itertools.combinations(range(G.shape[0]), size):
            g = G[list(rows)]
            if np.linalg.matrix_rank(g) < size:
                continue
            w = g.T @ np.linalg.solve(g @ g.T, h[list(rows)])
            if np.all(G @ w <= h + 1e-9) and (best is None or w @ w < best @ best):
                best = w
    return best


# -- eq. (15) ---------------------------------------------------------------------------------
def test_feature_expectation_by_hand():
    """Eq. (15) as printed sums gamma^t phi(s_t) from t = 0; the authors' code's form sums the
    states reached, gamma^t phi(s_{t+1})."""
    obs = np.array([[9.0, 9.0], [1.0, 0.0], [0.0, 2.0]])
    traj = Trajectory(obs, np.array([0, 1]))
    other = Trajectory(np.array([[0.0, 0.0], [4.0, 4.0]]), np.array([3]))
    paper = feature_expectation([traj, other], gamma=0.5)
    np.testing.assert_allclose(paper, ([9.0 + 0.5 * 1.0, 9.0 + 0.25 * 2.0] + np.array(
        [0.0 + 0.5 * 4.0, 0.0 + 0.5 * 4.0])) / 2)
    reached = feature_expectation([traj, other], gamma=0.5, form="reached")
    np.testing.assert_allclose(reached, ([1.0, 0.0 + 0.5 * 2.0] + np.array([4.0, 4.0])) / 2)


def test_feature_expectation_of_a_three_step_demonstration_by_hand(env, expert):
    """A 3-step flight of the real environment, written out term by term."""
    flown = rollout(env, expert)
    traj = Trajectory(flown.obs[:4], flown.acts[:3], flown.infos[:4])  # its first 3 steps
    cells, hops, powers = ([int(info[key]) for info in traj.infos]
                           for key in ("cell", "hops", "power_index"))
    phi = [env.features.values[c, h, p] for c, h, p in zip(cells, hops, powers)]
    by_hand = phi[0] + 0.9 * phi[1] + 0.81 * phi[2] + 0.729 * phi[3]
    np.testing.assert_allclose(feature_expectation([traj], 0.9), by_hand, rtol=1e-6)
    np.testing.assert_allclose(feature_expectation([traj], 0.9, "reached"),
                               phi[1] + 0.9 * phi[2] + 0.81 * phi[3], rtol=1e-6)
    np.testing.assert_allclose(feature_expectation([traj], 0.9),  # mu_paper = phi(s_0) + g mu
                               phi[0] + 0.9 * feature_expectation([traj], 0.9, "reached"),
                               rtol=1e-6)


def test_w_dot_mu_is_the_discounted_return(env, demos):
    w = np.array([0.3, -0.2, 0.5, 0.4, -0.6])
    env.set_weights(w)
    obs, info = env.reset()
    start = np.asarray(obs, dtype=float)
    rewards, done = [], False
    expert = OptimalExpert().fit(env)
    while not done:
        obs, r, terminated, truncated, info = env.step(expert.act(obs, info))
        rewards.append(r)
        done = terminated or truncated
    env.set_weights(None)
    ret = sum(0.9 ** t * r for t, r in enumerate(rewards))
    assert feature_expectation(demos[:1], 0.9, "reached") @ w == pytest.approx(ret)
    assert feature_expectation(demos[:1], 0.9) @ w == pytest.approx(start @ w + 0.9 * ret,
                                                                    rel=1e-6)


def test_feature_expectation_rejects_bad_input(demos):
    with pytest.raises(ValueError, match="gamma = 0"):
        feature_expectation(demos, 0)
    with pytest.raises(ValueError, match=r"trajectories = \[\] is invalid"):
        feature_expectation([])
    with pytest.raises(ValueError, match=r"trajectories holds .*Trajectory objects"):
        feature_expectation([np.zeros((2, 5))])
    narrow = Trajectory(np.zeros((2, 3)), np.array([0]))
    with pytest.raises(ValueError, match="different numbers of features"):
        feature_expectation([demos[0], narrow])
    with pytest.raises(ValueError, match=r"form = 'start' is invalid: expected one of "
                       r"\['paper', 'reached'\]"):
        feature_expectation(demos, 0.9, "start")


# -- eq. (17)-(19) ----------------------------------------------------------------------------
def test_qp_matrices_are_the_papers():
    mu_e, mus = [1.0, 2.0, 3.0], [[0.5, 0.0, 1.0], [2.0, 2.0, 0.0]]
    qp = svm_qp(mu_e, mus)
    np.testing.assert_array_equal(qp.P, 2 * np.eye(3))
    np.testing.assert_array_equal(qp.q, np.zeros(3))
    np.testing.assert_array_equal(qp.G, [[-1.0, -2.0, -3.0], [0.5, 0.0, 1.0], [2.0, 2.0, 0.0]])
    np.testing.assert_array_equal(qp.h, [-1.0, -1.0, -1.0])


def test_max_margin_known_answer():
    # w1 >= 1 and w2 <= -1: the smallest such w is (1, -1)
    sol = solve_max_margin([1.0, 0.0], [[0.0, 1.0]])
    np.testing.assert_allclose(sol.raw_weights, [1.0, -1.0], atol=1e-6)
    np.testing.assert_allclose(sol.weights, np.array([1.0, -1.0]) / np.sqrt(2), atol=1e-6)
    assert sol.margin == pytest.approx(1 / np.sqrt(2), rel=1e-6)
    assert sol.n_dropped == 0


@pytest.mark.parametrize("seed", range(10))
def test_max_margin_matches_brute_force(seed):
    rng = np.random.default_rng(seed)
    expected = None
    while expected is None:  # draw until the set is separable
        k, n = int(rng.integers(2, 6)), int(rng.integers(1, 6))
        mu_e, mus = rng.uniform(0.5, 2.0, k), rng.uniform(0.0, 2.0, (n, k))
        mus[:, 0] = rng.uniform(3.0, 4.0, n)  # feature 0 tends to separate them
        qp = svm_qp(mu_e, mus)
        expected = brute_force_qp(qp.G, qp.h)
    sol = solve_max_margin(mu_e, mus)
    assert sol.n_dropped == 0
    # an interior-point solution: feasible, objective to cvxopt's reltol, w close to it
    assert np.all(qp.G @ sol.raw_weights <= qp.h + 1e-6)
    assert sol.raw_weights @ sol.raw_weights == pytest.approx(expected @ expected, rel=1e-5)
    np.testing.assert_allclose(max_margin_weights(mu_e, mus),
                               expected / np.linalg.norm(expected), atol=5e-3)


def test_max_margin_is_quiet_and_leaves_cvxopt_options_alone(capsys):
    before = dict(solvers.options)
    max_margin_weights([1.0, 0.0], [[0.0, 1.0]])
    assert dict(solvers.options) == before
    assert capsys.readouterr().out == ""


def test_infeasible_drops_the_oldest_learner_row(caplog):
    # mu_1 = 2 mu_E cannot be separated from mu_E through the origin; mu_2 can
    with caplog.at_level(logging.DEBUG, logger="uavirl_edu.irl"):
        sol = solve_max_margin([1.0, 1.0], [[2.0, 2.0], [0.0, 1.0]])
    assert sol.n_dropped == 1
    np.testing.assert_array_equal(sol.qp.G, [[-1.0, -1.0], [0.0, 1.0]])
    # w1 + w2 >= 1, w2 <= -1: smallest w is (2, -1)
    np.testing.assert_allclose(sol.weights, np.array([2.0, -1.0]) / np.sqrt(5), atol=1e-6)
    assert [r.levelno for r in caplog.records] == [logging.DEBUG]  # quiet: debug level only
    assert "dropping the oldest learner row" in caplog.text


def test_infeasible_newest_row_falls_back_to_the_expert_alone(caplog):
    with caplog.at_level(logging.DEBUG, logger="uavirl_edu.irl"):
        sol = solve_max_margin([1.0, 3.0], [[0.0, 1.0], [2.0, 6.0]])
    assert sol.n_dropped == 2 and len(caplog.records) == 2
    np.testing.assert_allclose(sol.weights, np.array([1.0, 3.0]) / np.sqrt(10), atol=1e-6)
    np.testing.assert_allclose(sol.raw_weights, np.array([1.0, 3.0]) / 10, atol=1e-6)


def test_max_margin_rejects_bad_input():
    with pytest.raises(ValueError, match="mu_expert is all zeros"):
        max_margin_weights([0.0, 0.0], [[1.0, 1.0]])
    with pytest.raises(ValueError, match="mu_expert = .* is invalid"):
        max_margin_weights([[1.0]], [])
    with pytest.raises(ValueError, match=r"mu_learners of shape \(1, 3\) is invalid"):
        max_margin_weights([1.0, 0.0], [[1.0, 1.0, 1.0]])
    with pytest.raises(ValueError, match="mu_learners .* finite"):
        max_margin_weights([1.0, 0.0], [[np.nan, 1.0]])


def test_no_learner_rows_gives_the_expert_direction():
    np.testing.assert_allclose(max_margin_weights([3.0, 4.0], []), [0.6, 0.8], atol=1e-6)


@settings(max_examples=30, deadline=None, derandomize=True)
@given(st.integers(0, 2**32 - 1), st.sampled_from([-300, -170, -20, 20, 170, 300]))
def test_max_margin_direction_is_scale_free(seed, exponent):
    # the constraints are homogeneous: scaling every mu by c leaves the unit-norm w unchanged
    rng = np.random.default_rng(seed)
    mu_e, mus = rng.uniform(0.5, 3, 5), rng.uniform(-3, 3, (3, 5))
    reference = solve_max_margin(mu_e, mus)
    scaled = solve_max_margin(mu_e * 10.0 ** exponent, mus * 10.0 ** exponent)
    assert np.all(np.isfinite(scaled.weights)) and np.all(np.isfinite(scaled.raw_weights))
    assert scaled.n_dropped == reference.n_dropped
    np.testing.assert_allclose(scaled.weights, reference.weights, atol=1e-4)  # solver tol.
    # to the interior-point solver's accuracy, relative to the size of w
    np.testing.assert_allclose(scaled.raw_weights * 10.0 ** exponent, reference.raw_weights,
                               rtol=1e-3, atol=1e-4 * np.linalg.norm(reference.raw_weights))


def test_max_margin_of_a_tiny_expert_alone_is_its_direction():
    mu_e = np.array([1.0, 2.0, 2.0, 0.0, 4.0]) * 1e-170  # mu_E . mu_E underflows to 0
    np.testing.assert_allclose(max_margin_weights(mu_e, []), mu_e / np.linalg.norm(mu_e / 1e-170)
                               / 1e-170, atol=1e-12)


# -- the projection method --------------------------------------------------------------------
def test_projection_known_answer():
    points = projection_points([1.0, 1.0], [[0.0, 0.0], [2.0, 0.0], [0.0, 0.0]])
    np.testing.assert_allclose(points, [[0.0, 0.0], [1.0, 0.0], [1.0, 0.0]])
    np.testing.assert_allclose(projection_weights([1.0, 1.0], [[0.0, 0.0], [2.0, 0.0]]),
                               [0.0, 1.0])


@settings(max_examples=60, deadline=None)
@given(st.integers(0, 2**32 - 1), st.integers(2, 5), st.integers(1, 8))
def test_projection_distance_never_increases(seed, k, n):
    rng = np.random.default_rng(seed)
    mu_e, mus = rng.uniform(0, 3, k), rng.uniform(0, 3, (n, k))
    distances = np.linalg.norm(projection_points(mu_e, mus) - mu_e, axis=1)
    assert np.all(np.diff(distances) <= 1e-12)


def test_projection_rejects_degenerate_input():
    with pytest.raises(ValueError, match="mu_learners is empty"):
        projection_points([1.0, 1.0], [])
    with pytest.raises(ValueError, match="already matches the expert"):
        projection_weights([1.0, 1.0], [[1.0, 1.0]])


# -- Algorithm 1 ------------------------------------------------------------------------------
def test_perfect_rl_converges_in_a_few_iterations(env, demos):
    al = ApprenticeshipLearning(OptimalExpert(), random_state=0, progress=False).fit(demos, env)
    assert al.converged_ and al.n_iter_ <= 5
    assert al.history_[-1].hyper_distance < 0.1
    assert al.history_[-1].trajectory.terminal
    final = rollout(env, al)  # policy_: the iteration closest to the expert
    assert final.terminal and len(final) <= env.config.hop_limit


def test_a_fit_logs_the_dropped_qp_rows_in_one_line(env, demos, caplog):
    # far past convergence the learners' mus crowd mu_E and the QP keeps dropping rows
    with caplog.at_level(logging.WARNING, logger="uavirl_edu.irl"):
        al = ApprenticeshipLearning(OptimalExpert(), epsilon=1e-12, max_iter=30,
                                    mu_form="reached", random_state=1,
                                    progress=False).fit(demos, env)
    dropped = sum(record.n_dropped for record in al.history_)
    assert dropped > 0
    assert len(caplog.records) == 1
    assert f"{dropped} oldest learner rows dropped over 1 of 1 runs" in caplog.text


def test_perfect_rl_projection_distance_never_increases(env, demos):
    al = ApprenticeshipLearning(OptimalExpert(), method="projection", epsilon=1e-9,
                                max_iter=6, random_state=0, progress=False).fit(demos, env)
    points = projection_points(al.mu_expert_, al.mu_learners_)
    t = np.linalg.norm(points - al.mu_expert_, axis=1)
    assert np.all(np.diff(t) <= 1e-12) and t[-1] < 0.5 * t[0]
    for rec, point in zip(al.history_, points):  # w_i = (mu_E - mu_bar_{i-1}) / t_{i-1}
        np.testing.assert_allclose(rec.weights, (al.mu_expert_ - point) / np.linalg.norm(
            al.mu_expert_ - point))


def test_history_records_are_consistent(env, demos):
    al = ApprenticeshipLearning(QLearningLFA(n_episodes=100), epsilon=1e-9, max_iter=3,
                                random_state=1, progress=False).fit(demos, env)
    assert al.n_iter_ == 3 and not al.converged_
    assert al.mu_learners_.shape == (4, 5)
    seeds = set()
    for i, rec in enumerate(al.history_):
        assert rec.iteration == i + 1
        assert np.linalg.norm(rec.weights) == pytest.approx(1.0)
        np.testing.assert_array_equal(rec.mu, al.mu_learners_[i + 1])
        np.testing.assert_allclose(rec.mu, feature_expectation([rec.trajectory], al.gamma))
        assert rec.hyper_distance == pytest.approx(abs(rec.weights @ (al.mu_expert_ - rec.mu)))
        assert rec.distance == pytest.approx(np.linalg.norm(al.mu_expert_ - rec.mu))
        assert rec.episode_returns.shape == (100,)
        np.testing.assert_array_equal(rec.policy.weights_, rec.weights)
        solution = solve_max_margin(al.mu_expert_, al.mu_learners_[: i + 1])
        np.testing.assert_array_equal(solution.weights, rec.weights)
        assert rec.n_dropped == solution.n_dropped
        seeds.add(rec.policy.random_state)
    assert len(seeds) == 3  # each clone gets its own derived seed
    assert al.closest_iteration_ == int(np.argmin([r.distance for r in al.history_]))
    assert al.stopping_iteration_ == al.returned_iteration_ == 2  # no stop: the last
    assert al.policy_ is al.history_[2].policy
    assert "no iteration had D < 1e-09" in al.stop_reason_
    np.testing.assert_array_equal(al.hyper_distances_, [r.hyper_distance for r in al.history_])
    np.testing.assert_array_equal(al.mu_expert_, feature_expectation(demos, al.gamma))
    assert al.learner.get_params()["random_state"] is None  # the template is never fitted


def test_same_seed_same_weights(env, demos):
    def run(seed):
        return ApprenticeshipLearning(QLearningLFA(n_episodes=150), max_iter=3,
                                      random_state=seed, progress=False).fit(demos, env)

    a, b, c = run(7), run(7), run(8)
    assert a.n_iter_ == b.n_iter_
    for ra, rb in zip(a.history_, b.history_):
        np.testing.assert_array_equal(ra.weights, rb.weights)
        np.testing.assert_array_equal(ra.policy.theta_, rb.policy.theta_)
    assert not np.array_equal(a.history_[0].policy.theta_, c.history_[0].policy.theta_)


def test_act_needs_fit(env):
    obs, info = env.reset()
    with pytest.raises(NotFittedError):
        ApprenticeshipLearning(OptimalExpert()).act(obs, info)


def test_fit_rejects_bad_parameters(env, demos):
    cases = [
        (dict(method="svm"), "method = 'svm' is invalid"),
        (dict(epsilon=0), "epsilon = 0 is invalid"),
        (dict(max_iter=0), "max_iter = 0 is invalid"),
        (dict(learner="q-learning"), "learner = 'q-learning' is invalid"),
    ]
    for params, message in cases:
        al = ApprenticeshipLearning(OptimalExpert(), progress=False).set_params(**params)
        with pytest.raises(ValueError, match=message):
            al.fit(demos, env)
    with pytest.raises(ValueError, match="env = .*UAVEnv"):
        ApprenticeshipLearning(OptimalExpert()).fit(demos, "env")
    narrow = Trajectory(np.zeros((2, 3)), np.array([0]))
    with pytest.raises(ValueError, match=r"demonstrations have \[3\] features"):
        ApprenticeshipLearning(OptimalExpert()).fit([narrow], env)


def test_callback_is_forwarded_to_the_learner_of_every_iteration(env, demos):
    calls = []
    irl = ApprenticeshipLearning(QLearningLFA(n_episodes=50), max_iter=2, epsilon=1e-9,
                                 random_state=0, progress=False)
    irl.fit(demos, env, callback=lambda i, n, returns: calls.append((i, n, returns)),
            callback_every=20)
    assert [(i, n) for i, n, _ in calls] == [(1, 20), (1, 40), (1, 50), (2, 20), (2, 40),
                                             (2, 50)]
    for i, n, returns in calls:
        np.testing.assert_array_equal(returns, irl.history_[i - 1].episode_returns[:n])
    plain = ApprenticeshipLearning(QLearningLFA(n_episodes=50), max_iter=2, epsilon=1e-9,
                                   random_state=0, progress=False).fit(demos, env)
    np.testing.assert_array_equal(plain.hyper_distances_, irl.hyper_distances_)


def test_learners_without_a_callback_are_fitted_without_one(env, demos):
    calls = []
    irl = ApprenticeshipLearning(OptimalExpert(), max_iter=2, random_state=0, progress=False)
    irl.fit(demos, env, callback=lambda *args: calls.append(args))
    assert calls == [] and irl.n_iter_ >= 1


def test_bad_callback_every_raises_before_training(env, demos):
    irl = ApprenticeshipLearning(OptimalExpert(), max_iter=1, progress=False)
    with pytest.raises(ValueError, match=r"callback_every = 0 is invalid"):
        irl.fit(demos, env, callback=print, callback_every=0)


# -- many runs at once ------------------------------------------------------------------------
def test_fit_runs_equals_each_run_alone(env, demos):
    """Algorithm 1 for several runs as one batch: run r is the run of seed r trained alone,
    its own QP, w, learner and stopping."""
    irl = ApprenticeshipLearning(QLearningLFA(n_episodes=200), max_iter=3, progress=False)
    runs = irl.fit_runs(demos, env, [3, 4, 5])
    for run, seed in zip(runs, [3, 4, 5]):
        alone = ApprenticeshipLearning(QLearningLFA(n_episodes=200), max_iter=3,
                                       random_state=seed, progress=False).fit(demos, env)
        assert run.random_state == seed and run.n_iter_ == alone.n_iter_
        np.testing.assert_allclose(run.hyper_distances_, alone.hyper_distances_, rtol=1e-9)
        np.testing.assert_allclose(run.weights_, alone.weights_, rtol=1e-9)
        assert run.converged_ == alone.converged_
    assert len({tuple(np.round(r.weights_, 6)) for r in runs}) > 1


def test_fit_runs_needs_a_seed_per_run(env, demos):
    with pytest.raises(ValueError, match="random_states = \\[\\] is invalid"):
        ApprenticeshipLearning(QLearningLFA(n_episodes=5), progress=False).fit_runs(
            demos, env, [])


def test_every_iteration_records_the_learners_regret(env, demos):
    """Perfect RL (the exact planner) has zero regret on every w it is given; a learner's
    regret is measured on its own w_i against the exact optimum."""
    perfect = ApprenticeshipLearning(OptimalExpert(), max_iter=4, random_state=0,
                                     progress=False).fit(demos, env)
    for record in perfect.history_:
        assert record.regret.source == pytest.approx(0.0, abs=1e-12)
        assert record.regret.normalised_mean == pytest.approx(0.0, abs=1e-12)
    learned = ApprenticeshipLearning(QLearningLFA(n_episodes=200), max_iter=2, random_state=0,
                                     progress=False).fit(demos, env)
    for record in learned.history_:
        optimum = OptimalExpert().fit(env, record.weights).value_[env.tables.source_cell, 0]
        assert record.regret.optimal[0] == pytest.approx(optimum)
        assert record.regret.source >= -1e-12


# -- what Algorithm 1 returns -------------------------------------------------------------------
def test_the_default_returns_the_stopping_iteration_where_the_closest_differs(env, demos):
    """Seed 24 with the exact planner stops at iteration 3 (D < 0.1), while iteration 1 is the
    closest to mu_E in L2: Algorithm 1 returns iteration 3's pi, w and mu."""
    kwargs = dict(random_state=24, progress=False)
    al = ApprenticeshipLearning(OptimalExpert(), **kwargs).fit(demos, env)
    assert al.converged_ and al.hyper_distances_[-1] < al.epsilon
    assert al.hyper_distances_[:-1].min() >= al.epsilon  # only the last iteration stops
    closest = int(np.argmin([r.distance for r in al.history_]))
    assert closest != al.n_iter_ - 1  # the case this test is about
    assert al.stopping_iteration_ == al.returned_iteration_ == al.n_iter_ - 1
    assert al.closest_iteration_ == closest
    stop = al.history_[-1]
    assert al.policy_ is stop.policy and al.weights_ is stop.weights and al.mu_ is stop.mu
    assert al.stop_reason_ == f"D = {stop.hyper_distance:.4g} < 0.1 at iteration {al.n_iter_}"

    closest_al = ApprenticeshipLearning(OptimalExpert(), return_policy="closest",
                                        **kwargs).fit(demos, env)
    assert closest_al.returned_iteration_ == closest
    assert closest_al.policy_ is closest_al.history_[closest].policy
    np.testing.assert_array_equal(closest_al.weights_, al.history_[closest].weights)


def test_the_mixture_is_the_closest_point_of_the_hull_and_is_flown_per_episode(env, demos):
    al = ApprenticeshipLearning(OptimalExpert(), return_policy="mixture", random_state=24,
                                progress=False).fit(demos, env)
    mus = np.array([r.mu for r in al.history_])
    lam = al.mixture_coefficients_
    assert lam.shape == (al.n_iter_,) and np.all(lam >= 0) and lam.sum() == pytest.approx(1)
    np.testing.assert_allclose(al.mu_, lam @ mus)
    mixed = np.linalg.norm(al.mu_expert_ - al.mu_)
    assert mixed <= min(r.distance for r in al.history_) + 1e-9  # no member is closer
    assert isinstance(al.policy_, MixturePolicy)
    assert [m for m in al.policy_.members] == [r.policy for r in al.history_]
    paths = [tuple(r.trajectory.acts.tolist()) for r in al.history_]
    flown = [tuple(rollout(env, al).acts.tolist()) for _ in range(200)]
    assert set(flown) <= set(paths)  # every episode is one member's flight, whole
    shares = np.array([sum(f == path for f in flown) for path in paths]) / len(flown)
    unique = [paths.index(path) == k for k, path in enumerate(paths)]  # members' own flights
    expected = np.array([lam[[j for j, p in enumerate(paths) if p == path]].sum()
                         for path in paths])
    np.testing.assert_allclose(shares[unique], expected[unique], atol=0.1)
    np.testing.assert_array_equal(al.weights_, al.history_[al.stopping_iteration_].weights)


def test_mu_form_is_checked_and_used(env, demos):
    with pytest.raises(ValueError, match="mu_form = 'x' is invalid"):
        ApprenticeshipLearning(OptimalExpert(), mu_form="x", progress=False).fit(demos, env)
    al = ApprenticeshipLearning(OptimalExpert(), mu_form="reached", max_iter=2, random_state=0,
                                progress=False).fit(demos, env)
    np.testing.assert_array_equal(al.mu_expert_, feature_expectation(demos, 0.99, "reached"))
    np.testing.assert_allclose(al.history_[0].mu,
                               feature_expectation([al.history_[0].trajectory], 0.99,
                                                   "reached"))


def test_return_policy_is_checked_before_training(env, demos):
    with pytest.raises(ValueError, match=r"return_policy = 'best' is invalid: expected one of "
                       r"\['stopping', 'closest', 'mixture'\]"):
        ApprenticeshipLearning(OptimalExpert(), return_policy="best",
                               progress=False).fit(demos, env)
