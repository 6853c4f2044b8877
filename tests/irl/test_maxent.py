"""maxent: maximum causal entropy IRL, checked exactly on a toy MDP (gradient against finite
differences of the log-likelihood, soft values against brute-force enumeration of every action
sequence) and on the default world against the exact expert."""

import math

import numpy as np
import pytest
from sklearn.base import clone
from sklearn.exceptions import NotFittedError
from sklearn.utils.validation import check_is_fitted

from uavirl_edu import SimConfig, Trajectory, UAVEnv, rollout
from uavirl_edu.sim.policies import RandomPolicy
from uavirl_edu.expert import OptimalExpert, demonstrate
from uavirl_edu.irl.apprenticeship import feature_expectation
from uavirl_edu.irl.maxent import MaxEntIRL, log_likelihood
from uavirl_edu.irl.soft_values import expected_feature_expectation, soft_value_iteration

EXPERT_CELLS = [0, 1, 2, 3, 9, 14, 19, 24]


def toy_config(**changes):
    """1 x 3 cells, 2 powers (12 joint actions), 3 hops: 12^3 action sequences at most."""
    base = dict(n_rows=1, n_cols=3, source_cell=0, destination_cell=2, hop_limit=3,
                ue_layout="random", n_ues=3, powers_mw=(50.0, 200.0))
    return SimConfig(**{**base, **changes})


@pytest.fixture(scope="module")
def toy():
    return UAVEnv(toy_config())


@pytest.fixture(scope="module")
def toy_demos(toy):
    """The expert's flight, a random flight and one from another start (all windless)."""
    expert = demonstrate(toy, OptimalExpert().fit(toy), 1, np.random.default_rng(0))
    return [*expert, rollout(toy, RandomPolicy(toy, random_state=1)),
            rollout(toy, RandomPolicy(toy, random_state=2), start_cell=1)]


def flat_index(env, cell, hops, power):
    n_cells, n_hops, n_powers = env.tables.features.values.shape[:3]
    return (cell * n_hops + hops) * n_powers + power


def central_difference(f, w, h=1e-5):
    grad = np.zeros_like(w)
    for i in range(w.size):
        step = np.zeros_like(w)
        step[i] = h
        grad[i] = (f(w + step) - f(w - step)) / (2 * h)
    return grad


# -- exact checks on the toy MDP ------------------------------------------------------------
@pytest.mark.parametrize("seed", [0, 1, 2])
def test_gradient_is_the_log_likelihood_derivative_for_gamma_1(toy, toy_demos, seed):
    """For gamma = 1 and windless demonstrations, d/dw (1/N) sum_j sum_t log pi_w(a_t|s_t)
    = mu_E - mu_pi exactly (the sum telescopes to w . Phi(path) - V(s_0))."""
    model = MaxEntIRL(gamma=1.0, max_iter=1, random_state=seed).fit(toy_demos, toy)
    w = model.history_[0].weights
    assert np.array_equal(w, model.weights_)
    numeric = central_difference(lambda x: log_likelihood(x, toy_demos, toy, 1.0), w)
    np.testing.assert_allclose(model.mu_expert_ - model.mu_, numeric, rtol=1e-5, atol=1e-6)
    assert model.history_[0].log_likelihood == pytest.approx(
        log_likelihood(w, toy_demos, toy, 1.0), rel=1e-12)


@pytest.mark.parametrize("seed", [0, 1])
def test_gradient_is_the_dual_derivative_for_discounted_gamma(toy, toy_demos, seed):
    """For gamma < 1 the step is the exact gradient of g(w) = w . mu_E - E[V_w(s_0)] (eq. 15's
    discounted mu_E), which is no longer the log-likelihood."""
    gamma = 0.9
    model = MaxEntIRL(gamma=gamma, max_iter=1, random_state=seed).fit(toy_demos, toy)
    starts = [flat_index(toy, t.infos[0]["cell"], 0, 0) for t in toy_demos]
    mu_e = feature_expectation(toy_demos, gamma, "reached")

    def g(x):
        return x @ mu_e - soft_value_iteration(toy, x, gamma).v[starts].mean()

    numeric = central_difference(g, model.weights_)
    np.testing.assert_allclose(model.mu_expert_ - model.mu_, numeric, rtol=1e-5, atol=1e-6)
    ll = central_difference(lambda x: log_likelihood(x, toy_demos, toy, gamma), model.weights_)
    assert not np.allclose(ll, numeric, rtol=1e-3, atol=1e-4)  # the stated inexactness


def enumerate_paths(env, w):
    """Every action sequence from the source to the episode's end, straight from env.tables:
    (undiscounted return, features summed over the states reached, actions)."""
    t = env.tables
    values = t.features.values
    paths = []

    def walk(cell, hops, total, phis, actions):
        for a in range(t.n_actions):
            nxt, power = int(t.next_cell[cell, a]), int(t.power_of_action[a])
            phi = values[nxt, hops + 1, power]
            step = (total + phi @ w, phis + phi, actions + [a])
            if nxt == t.destination_cell or hops + 1 == t.hop_limit:
                paths.append(step)
            else:
                walk(nxt, hops + 1, *step)

    walk(t.source_cell, 0, 0.0, np.zeros(values.shape[-1]), [])
    return paths


def test_soft_values_are_the_log_partition_over_paths(toy):
    w = np.array([0.7, -1.3, 2.0, 0.4, -0.9])
    paths = enumerate_paths(toy, w)
    returns = np.array([r for r, _, _ in paths])
    assert 12 < len(paths) <= 12 ** 3
    log_z = np.log(np.exp(returns - returns.max()).sum()) + returns.max()
    soft = soft_value_iteration(toy, w, 1.0)
    source = flat_index(toy, toy.config.source_cell, 0, 0)
    assert soft.v[source] == pytest.approx(log_z, rel=1e-12)
    # the soft policy is the path distribution P(path) = exp(R(path)) / Z, step by step
    prob = np.exp(returns - log_z)
    for (_, _, actions), p in zip(paths, prob):
        cell, logp = toy.tables.source_cell, 0.0
        for hops, a in enumerate(actions):
            s = flat_index(toy, cell, hops, 0 if hops == 0 else int(
                toy.tables.power_of_action[actions[hops - 1]]))
            logp += soft.log_pi[s, a]
            cell = int(toy.tables.next_cell[cell, a])
        assert logp == pytest.approx(math.log(p), abs=1e-10)
    # and the forward pass gives that distribution's expected features
    mu_paths = sum(p * phis for (_, phis, _), p in zip(paths, prob))
    np.testing.assert_allclose(expected_feature_expectation(toy, soft.pi, 1.0), mu_paths,
                               rtol=1e-10, atol=1e-12)
    np.testing.assert_allclose(soft.pi[source].sum(), 1.0)


def test_l2_fixed_point(toy, toy_demos):
    model = MaxEntIRL(learning_rate=0.1, l2=1.0, max_iter=400, tol=0.0,
                      random_state=0).fit(toy_demos, toy)
    residual = model.mu_expert_ - model.mu_ - 1.0 * model.weights_
    assert np.linalg.norm(residual) < 1e-2
    assert not model.converged_ and model.n_iter_ == 400


# -- the default world and the exact expert -------------------------------------------------
def test_recovers_the_experts_flight(env, expert_demos):
    """Measured: ||mu_E - mu|| < 0.03 after 123 iterations (about 0.3 s) from seed 0 at the
    default learning rate; asserted with a 3x margin on the budget."""
    tol = 0.03
    model = MaxEntIRL(max_iter=400, tol=tol, random_state=0).fit(expert_demos, env)
    assert model.converged_ and model.n_iter_ < 400
    assert np.linalg.norm(model.mu_expert_ - model.mu_) < tol
    assert model.distances_[-1] < tol <= model.distances_[:-1].min()
    assert model.history_[-1].log_likelihood > model.history_[0].log_likelihood
    np.testing.assert_allclose(model.mu_, expected_feature_expectation(
        env, model.action_probabilities_, model.gamma), rtol=1e-12)
    np.testing.assert_allclose(model.action_probabilities_.sum(axis=1), 1.0)
    np.testing.assert_allclose(np.linalg.norm(model.unit_weights_), 1.0)
    flight = rollout(env, model)  # the greedy (most likely) actions of the soft policy
    plan = OptimalExpert().fit(env).plan()
    assert flight.terminal and flight.cells == EXPERT_CELLS == list(plan.cells)
    assert flight.power_indices[1:] == list(plan.power_indices)
    assert list(flight.acts) == list(expert_demos[0].acts)


def test_same_seed_same_bits_other_seed_other_start(env, expert_demos):
    a = MaxEntIRL(max_iter=20, random_state=3).fit(expert_demos, env)
    b = MaxEntIRL(max_iter=20, random_state=3).fit(expert_demos, env)
    for name in ("weights_", "mu_", "mu_expert_", "action_probabilities_", "soft_q_"):
        assert np.array_equal(getattr(a, name), getattr(b, name)), name
    assert [r.distance for r in a.history_] == [r.distance for r in b.history_]
    c = MaxEntIRL(max_iter=20, random_state=4).fit(expert_demos, env)
    assert not np.array_equal(a.history_[0].weights, c.history_[0].weights)
    np.testing.assert_allclose(np.linalg.norm(c.history_[0].weights), 1.0)
    # nothing else is random: a fit is a function of its initial w
    assert c.history_[0].log_likelihood == log_likelihood(c.history_[0].weights, expert_demos, env)
    assert np.array_equal(a.mu_expert_, c.mu_expert_)
    gen = MaxEntIRL(max_iter=20, random_state=np.random.default_rng(3)).fit(expert_demos, env)
    assert np.array_equal(gen.weights_, a.weights_)


def test_sklearn_contract_and_progress(toy, toy_demos):
    model = MaxEntIRL(max_iter=5, progress=True, random_state=0)
    assert clone(model).get_params() == model.get_params()
    assert model.fit(toy_demos, toy) is model
    check_is_fitted(model)
    assert model.n_iter_ == 5 and len(model.history_) == 5
    state = toy.tables
    with pytest.raises(ValueError, match="terminal"):
        model.policy_.act(None, {"cell": state.destination_cell, "hops": 1, "power_index": 0})


def test_not_fitted():
    model = MaxEntIRL()
    with pytest.raises(NotFittedError):
        check_is_fitted(model)
    with pytest.raises(NotFittedError):
        model.act(np.zeros(5, np.float32), {"cell": 0, "hops": 0, "power_index": 0})
    with pytest.raises(NotFittedError):
        model.distances_


# -- errors ---------------------------------------------------------------------------------
@pytest.mark.parametrize("name, value", [
    ("gamma", 0.0), ("gamma", 1.5), ("gamma", float("nan")), ("gamma", True),
    ("learning_rate", 0.0), ("learning_rate", -1.0), ("learning_rate", float("inf")),
    ("learning_rate", float("nan")), ("learning_rate", True),
    ("max_iter", 0), ("max_iter", 2.5), ("max_iter", True), ("max_iter", np.bool_(True)),
    ("tol", -1.0), ("tol", float("nan")), ("tol", False),
    ("l2", -0.1), ("l2", float("inf")), ("l2", True),
    ("random_state", -1), ("random_state", "seed"), ("random_state", True),
    ("progress", "yes"),
])
def test_bad_parameters(toy, toy_demos, name, value):
    with pytest.raises(ValueError, match=rf"{name} = .* is invalid: expected"):
        MaxEntIRL(**{name: value}).fit(toy_demos, toy)


def _tamper(traj, **fields):
    """A Trajectory with fields replaced, bypassing its own checks (e.g. non-finite obs)."""
    out = Trajectory(traj.obs, traj.acts, traj.infos, traj.terminal)
    for key, value in fields.items():
        object.__setattr__(out, key, value)
    return out


def test_bad_demonstrations(toy, toy_demos, env, expert_demos):
    fit = MaxEntIRL(max_iter=1).fit
    with pytest.raises(ValueError, match=r"demonstrations = \[\].*at least one"):
        fit([], toy)
    with pytest.raises(ValueError, match=r"demonstrations\[1\] = str is invalid"):
        fit([toy_demos[0], "traj"], toy)
    with pytest.raises(ValueError, match="env = .*UAVEnv"):
        fit(toy_demos, "env")
    with pytest.raises(ValueError, match=r"demonstrations\[0\] .*'cell'.*integers in"):
        fit(expert_demos, toy)  # the default world's flight in the toy world
    with pytest.raises(ValueError, match=r"demonstrations\[0\]\.obs is not env's features"):
        fit(expert_demos, UAVEnv(SimConfig(ue_layout="random", ue_seed=5)))  # another UE layout
    with pytest.raises(ValueError, match=r"demonstrations\[0\]\.obs is not env's features"):
        fit([_tamper(toy_demos[0], obs=np.full_like(toy_demos[0].obs, np.nan))], toy)
    with pytest.raises(ValueError, match=r"demonstrations\[0\] has no infos"):
        fit([Trajectory(toy_demos[0].obs, toy_demos[0].acts)], toy)
    full = expert_demos[0]
    with pytest.raises(ValueError, match=r"demonstrations\[0\] is not one complete episode"):
        fit([Trajectory(full.obs[:3], full.acts[:2], full.infos[:3])], env)
    with pytest.raises(ValueError, match=r"demonstrations\[0\]\.acts = .*actions"):
        fit([_tamper(full, acts=full.acts + 100)], env)
    with pytest.raises(ValueError, match=r"demonstrations\[0\] has hops"):
        fit([_tamper(full, acts=(full.acts + 6) % 36)], env)  # powers disagree with acts
    with pytest.raises(ValueError, match=r"weights = .* is invalid"):
        log_likelihood([0.0, np.inf, 0.0, 0.0, 0.0], expert_demos, env)
    with pytest.raises(ValueError, match=r"gamma = .* is invalid"):
        log_likelihood(np.zeros(5), expert_demos, env, gamma=True)


def test_a_demonstration_no_policy_can_fly_is_refused():
    env = UAVEnv()
    demo = rollout(env, OptimalExpert().fit(env))
    infos, obs = [dict(i) for i in demo.infos], demo.obs.copy()
    infos[3]["cell"] = 20  # a jump across the map, not a move nor a gust
    obs[3] = env.features.values[20, infos[3]["hops"], infos[3]["power_index"]]
    teleport = Trajectory(obs, demo.acts, tuple(infos), demo.terminal)
    with pytest.raises(ValueError, match=r"demonstrations\[0\].*cell 2.*cell 20"):
        MaxEntIRL(max_iter=3).fit([teleport], env)
    windy = demonstrate(env, OptimalExpert().fit(env), 3, np.random.default_rng(0), wind=0.5)
    MaxEntIRL(max_iter=3).fit(windy, env)  # gusts into a neighbour are flyable


def test_diverging_weights_name_the_learning_rate():
    env = UAVEnv()
    demo = rollout(env, OptimalExpert().fit(env))
    with pytest.raises(ValueError, match=r"learning_rate = 1e\+300.*diverged"):
        MaxEntIRL(learning_rate=1e300, max_iter=50).fit([demo], env)
