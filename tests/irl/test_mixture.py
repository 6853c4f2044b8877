"""irl_mixture: Abbeel and Ng's mixture coefficients against a brute-force solver of the same
QP, and the policy that draws one member per episode."""

import itertools

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from uavirl_edu.irl.mixture import MixturePolicy, mixture_coefficients


def brute_force_mixture(mu_e, mus):
    """The closest point of conv(mus) to mu_e: for every support S, the closest point of the
    affine hull of mus[S] (equality-constrained least squares), kept where its coefficients
    are >= 0; the best of those."""
    best, best_lam = np.inf, None
    n = len(mus)
    for size in range(1, n + 1):
        for support in itertools.combinations(range(n), size):
            m = mus[list(support)]
            # minimise ||m' l - mu_e||^2 s.t. sum l = 1: KKT system
            kkt = np.block([[2 * m @ m.T, np.ones((size, 1))], [np.ones((1, size)), 0]])
            rhs = np.concatenate([2 * m @ mu_e, [1.0]])
            try:
                solution = np.linalg.solve(kkt, rhs)
            except np.linalg.LinAlgError:
                continue
            lam = solution[:size]
            if np.any(lam < -1e-12):
                continue
            distance = np.linalg.norm(lam @ m - mu_e)
            if distance < best - 1e-12:
                full = np.zeros(n)
                full[list(support)] = lam
                best, best_lam = distance, full
    return best, best_lam


@settings(max_examples=200, deadline=None)
@given(st.integers(0, 10_000), st.integers(1, 5), st.integers(2, 5))
def test_the_coefficients_reach_the_brute_force_optimum(seed, n, k):
    rng = np.random.default_rng(seed)
    mu_e, mus = rng.normal(size=k), rng.normal(size=(n, k))
    lam = mixture_coefficients(mu_e, mus)
    assert lam.shape == (n,) and np.all(lam >= 0) and lam.sum() == pytest.approx(1.0)
    best, _ = brute_force_mixture(mu_e, mus)
    assert np.linalg.norm(lam @ mus - mu_e) == pytest.approx(best, rel=1e-6, abs=1e-7)


def test_a_point_inside_the_hull_is_matched_exactly():
    mus = np.array([[0.0, 0.0], [2.0, 0.0], [0.0, 2.0]])
    lam = mixture_coefficients([0.5, 0.5], mus)
    np.testing.assert_allclose(lam @ mus, [0.5, 0.5], atol=1e-6)
    np.testing.assert_allclose(mixture_coefficients([5.0, 0.0], mus), [0, 1, 0], atol=1e-6)


def test_the_coefficients_reject_bad_input():
    with pytest.raises(ValueError, match="mu_learners has no rows"):
        mixture_coefficients([1.0, 2.0], np.zeros((0, 2)))
    with pytest.raises(ValueError, match="mu_learners of shape"):
        mixture_coefficients([1.0, 2.0], [[1.0, 2.0, 3.0]])


class Constant:
    def __init__(self, action):
        self.action = action

    def act(self, obs, info):
        return self.action


def test_the_policy_draws_one_member_per_episode_with_its_probabilities():
    policy = MixturePolicy([Constant(0), Constant(1), Constant(2)], [0.2, 0.0, 0.8],
                           random_state=3)
    episodes = []
    for _ in range(2000):
        actions = {policy.act(None, {"hops": hops}) for hops in range(4)}
        assert len(actions) == 1  # one member for the whole episode
        episodes.append(actions.pop())
    shares = np.bincount(episodes, minlength=3) / len(episodes)
    np.testing.assert_allclose(shares, [0.2, 0.0, 0.8], atol=0.03)
    again = MixturePolicy([Constant(0), Constant(1), Constant(2)], [0.2, 0.0, 0.8],
                          random_state=3)
    assert [again.act(None, {"hops": 0}) for _ in range(2000)] == episodes  # seeded
    assert policy.expectation([1.0, 5.0, 2.0]) == pytest.approx(0.2 + 1.6)


def test_the_policy_rejects_bad_probabilities():
    with pytest.raises(ValueError, match=r"probabilities = \[0.5, 0.6\] is invalid"):
        MixturePolicy([Constant(0), Constant(1)], [0.5, 0.6])
    with pytest.raises(ValueError, match="members = \\[\\] is invalid"):
        MixturePolicy([], [])
    with pytest.raises(ValueError, match="values has shape"):
        MixturePolicy([Constant(0)], [1.0]).expectation([1.0, 2.0])
