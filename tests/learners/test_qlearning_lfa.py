"""QLearningLFA (Algorithm 2): the epsilon schedule, the flat MDP against env.step, the update
rule against plain env-driven re-implementations (raw features and the one-hot basis), runs in
lockstep against runs alone, the optimal policy of a tiny grid, seeds, bases and files."""

import itertools
import json

import numpy as np
import pytest
from sklearn.base import clone
from sklearn.exceptions import NotFittedError
from sklearn.kernel_approximation import Nystroem
from sklearn.linear_model import SGDRegressor
from sklearn.preprocessing import FunctionTransformer

from uavirl_edu import SimConfig, UAVEnv, rollout
from uavirl_edu.irl.apprenticeship import feature_expectation
from uavirl_edu.learners import QLearningLFA
from uavirl_edu.sim.mdp import FlatMDP
from uavirl_edu.learners.basis import distinct_observations
from uavirl_edu._internal.loading import digest
from uavirl_edu.learners.qlearning_lfa import (_BLOCK_STEPS, _VERSION, ALGORITHM_2, AUTHORS_CODE,
                                               exploration_draws)
from uavirl_edu.learners.runs import TRUNCATIONS
from uavirl_edu.learners.exploration import epsilon_schedule

W = np.array([-0.5, -0.2, 1.0, 0.3, 0.0])  # shortest path at full power is optimal


@pytest.fixture(scope="module")
def tiny():
    """Six cells, destination two moves from the source, four hops."""
    return UAVEnv(SimConfig(n_rows=2, n_cols=3, destination_cell=5, hop_limit=4,
                            ue_layout="random", n_ues=10))


def algorithm_2_epsilons(n_episodes, floor=0.1):
    """The epsilon updates of Algorithm 2, literally."""
    epsilon, used = 1.0, []
    for episode in range(n_episodes):
        used.append(epsilon)
        if epsilon > floor and episode > n_episodes / 10:
            epsilon -= 1 / n_episodes
    return np.array(used)


@pytest.mark.parametrize("n", [1, 7, 10, 15, 100, 1234, 10_000])
def test_epsilon_schedule_is_algorithm_2(n):
    schedule = epsilon_schedule(n)
    literal = algorithm_2_epsilons(n)
    np.testing.assert_allclose(schedule, np.maximum(literal, 0.1), atol=1e-9)
    assert schedule[: n // 10 + 2].tolist() == [1.0] * min(n, n // 10 + 2)


def test_epsilon_schedule_floor():
    assert epsilon_schedule(10_000)[-1] == pytest.approx(0.1002)
    short = epsilon_schedule(100, epsilon_min=0.5)
    assert short.min() == 0.5 and short[0] == 1.0


def test_epsilon_schedule_rejects_bad_input():
    with pytest.raises(ValueError, match="n_episodes = 0 is invalid"):
        epsilon_schedule(0)
    with pytest.raises(ValueError, match="epsilon_min = 1.5 is invalid"):
        epsilon_schedule(10, 1.5)


def test_flat_mdp_steps_like_the_environment(env):
    mdp = FlatMDP.from_env(env, W)
    rng = np.random.default_rng(0)
    env.set_weights(W)
    for _ in range(30):
        obs, _ = env.reset()
        s, done = mdp.start, False
        np.testing.assert_allclose(mdp.phi[s], obs, atol=1e-6)
        while not done:
            a = int(rng.integers(env.action_space.n))
            obs, r, terminated, truncated, info = env.step(a)
            s = mdp.next_state[s, a]
            done = terminated or truncated
            np.testing.assert_allclose(mdp.phi[s], obs, atol=1e-6)
            assert mdp.reward[s] == pytest.approx(r)
            assert (mdp.done[s], mdp.at_destination[s]) == (done, terminated)
    env.set_weights(None)


def reference_draws(seed, n_actions):
    """The exploration stream of QLearningLFA, drawn independently: per block, the uniforms
    and then the random actions."""
    rng = np.random.default_rng(seed)
    while True:
        uniforms, actions = rng.random(_BLOCK_STEPS), rng.integers(n_actions, size=_BLOCK_STEPS)
        yield from zip(uniforms, actions)


def reference_fit(env, w, n_episodes, learning_rate, gamma, seed, l2=0.0, epsilon_min=0.1,
                  truncation="bootstrap", x=lambda obs: np.r_[1.0, obs.astype(float)],
                  n_columns=6):
    """Algorithm 2 written plainly on env.step (episodes cut at the hop limit), with the same
    random draws; ``x(obs)`` is the feature map (default: the raw features with a bias)."""
    draws = reference_draws(seed, env.action_space.n)
    theta = np.zeros((env.action_space.n, n_columns))
    env.set_weights(w)
    for epsilon in epsilon_schedule(n_episodes, epsilon_min):
        obs, _ = env.reset()
        done = False
        while not done:
            u, random_action = next(draws)
            x_here = x(obs)
            a = int(random_action) if u < epsilon else int(np.argmax(theta @ x_here))
            obs, r, terminated, truncated, _ = env.step(a)
            final = terminated or (truncated and truncation == "terminal")
            target = r if final else r + gamma * np.max(theta @ x(obs))
            error = target - theta[a] @ x_here
            theta[a, 1:] *= 1.0 - learning_rate * l2
            theta[a] += learning_rate * error * x_here
            done = terminated or truncated
    env.set_weights(None)
    return theta


@pytest.mark.parametrize("params", [
    dict(ALGORITHM_2, learning_rate=0.05, gamma=0.9),
    dict(AUTHORS_CODE, gamma=0.9),  # L2 penalty, epsilon floor 0.65, terminal at the limit
    dict(basis="raw", learning_rate=0.05, l2=0.5, epsilon_min=0.3, truncation="terminal",
         eval_every=None)])
def test_update_rule_matches_a_plain_implementation(env, params):
    model = QLearningLFA(n_episodes=300, random_state=3, **params).fit(env, W)
    p = model.get_params()
    theta = reference_fit(env, W, 300, p["learning_rate"], p["gamma"], 3, p["l2"],
                          p["epsilon_min"], p["truncation"])
    np.testing.assert_allclose(model.theta_, theta, rtol=1e-5, atol=1e-6)  # float32 obs
    assert model.theta_.shape == (36, 6) and model.episode_returns_.shape == (300,)


def test_truncation_target_matters(env):
    runs = [QLearningLFA(n_episodes=100, truncation=t, basis="raw", random_state=0
                         ).fit(env, W).theta_ for t in TRUNCATIONS]
    assert not np.allclose(*runs)


def reference_onehot_fit(env, w, n_episodes, learning_rate, gamma, seed, epsilon_min):
    """Tabular Q-learning on the observations: Algorithm 2 on env.step with one indicator per
    distinct observation (in the order of distinct_observations), the same exploration."""
    table = distinct_observations(env.tables.features.values)
    row = {tuple(o.astype(np.float32)): i for i, o in enumerate(table)}
    return reference_fit(env, w, n_episodes, learning_rate, gamma, seed, epsilon_min=epsilon_min,
                         truncation="terminal", x=lambda obs: np.eye(len(table))[row[tuple(obs)]],
                         n_columns=len(table))


@pytest.mark.parametrize("learning_rate", [1.0, 0.3])
def test_onehot_basis_is_tabular_q_learning_on_the_observations(env, learning_rate):
    model = QLearningLFA(n_episodes=300, learning_rate=learning_rate, gamma=0.9,
                         eval_every=None, random_state=3).fit(env, W)
    assert model.basis == "onehot" and model.theta_.shape == (36, 1188)
    expected = reference_onehot_fit(env, W, 300, learning_rate, 0.9, 3, 0.1)
    np.testing.assert_allclose(model.theta_, expected, rtol=1e-9, atol=1e-12)


def authors_fit(env, w, n_episodes, seed):
    """The authors' learner_lfa_ql_unlimited_dist on the tables: 36 SGDRegressor models,
    each warm-started with one partial_fit on the source's features and target 0, episodes
    run until the destination, the hop feature kept at its last row past the hop limit."""
    t = env.tables
    phi = t.features.values  # [cell, hops, power, feature]
    models = []
    for _ in range(env.action_space.n):
        model = SGDRegressor(learning_rate="constant")
        model.partial_fit(phi[t.source_cell, 0, 0][None], [0.0])
        models.append(model)

    def predict(features):
        return np.array([m.predict(features[None])[0] for m in models])

    draws = reference_draws(seed, env.action_space.n)
    for epsilon in epsilon_schedule(n_episodes, 0.65):
        cell, hops, power = t.source_cell, 0, 0
        while cell != t.destination_cell:
            u, random_action = next(draws)
            here = phi[cell, min(hops, t.hop_limit), power]
            a = int(random_action) if u < epsilon else int(np.argmax(predict(here)))
            cell, hops, power = t.next_cell[cell, a], hops + 1, t.power_of_action[a]
            there = phi[cell, min(hops, t.hop_limit), power]
            target = there @ w
            if cell != t.destination_cell:
                target += 0.99 * np.max(predict(there))
            models[a].partial_fit(here[None], [target])
    return np.array([np.r_[m.intercept_, m.coef_] for m in models])


def test_matches_the_authors_sklearn_models(tiny):
    assert AUTHORS_CODE["learning_rate"] == SGDRegressor().eta0  # scikit-learn's defaults
    assert AUTHORS_CODE["l2"] == SGDRegressor().alpha
    model = QLearningLFA(n_episodes=40, max_episode_steps=None, random_state=1,
                         **AUTHORS_CODE).fit(tiny, W)
    np.testing.assert_allclose(model.theta_, authors_fit(tiny, W, 40, 1), rtol=1e-9,
                               atol=1e-12)
    assert (model.episode_cells_[:, 1:] >= 0).sum(axis=1).max() > tiny.config.hop_limit


def test_without_a_step_limit_every_episode_ends_at_the_destination(tiny):
    model = QLearningLFA(n_episodes=200, max_episode_steps=None, random_state=0).fit(tiny, W)
    cells, powers = model.episode_cells_, model.episode_powers_
    lengths = (cells >= 0).sum(axis=1) - 1
    assert cells.shape == (200, lengths.max() + 1) and lengths.max() > tiny.config.hop_limit
    assert np.all(cells[np.arange(200), lengths] == tiny.config.destination_cell)
    assert np.all(cells[:, 1:][cells[:, :-1] == tiny.config.destination_cell] == -1)
    reward = tiny.features.values @ W  # past the hop limit: the last hop row
    for e in range(200):
        steps = np.arange(1, lengths[e] + 1)
        hops = np.minimum(steps, tiny.config.hop_limit)
        total = reward[cells[e, steps], hops, powers[e, steps]].sum()
        assert total == pytest.approx(model.episode_returns_[e])


def test_exploration_draws_are_one_stream_in_blocks():
    n = _BLOCK_STEPS + 7  # across a block boundary
    ours = list(itertools.islice(exploration_draws(np.random.default_rng(4), 36), n))
    assert ours == [(float(u), int(a)) for u, a in itertools.islice(reference_draws(4, 36), n)]
    assert all(0.0 <= u < 1.0 and 0 <= a < 36 for u, a in ours)


def test_divergence_is_reported(tiny):
    with pytest.raises(ValueError, match=r"QLearningLFA diverged.*run 0.*random_state = 0.*"
                                         r"learning_rate = 5\.0"):
        QLearningLFA(n_episodes=500, learning_rate=5.0, basis="raw", random_state=0
                     ).fit(tiny, W)
    # run 0 has no reward: it stays at zero
    with pytest.raises(ValueError, match=r"diverged.*run 1.*random_state = 8"):
        QLearningLFA(n_episodes=500, learning_rate=5.0, basis="raw").fit_runs(
            tiny, np.stack([np.zeros(5), W]), [7, 8])


def test_an_integer_step_limit(tiny):
    model = QLearningLFA(n_episodes=100, max_episode_steps=2, random_state=0).fit(tiny, W)
    lengths = (model.episode_cells_ >= 0).sum(axis=1) - 1
    assert model.episode_cells_.shape == (100, 3) and set(lengths) <= {1, 2}
    short = lengths == 1
    assert np.all(model.episode_cells_[short, 1] == tiny.config.destination_cell)


@pytest.fixture(scope="module")
def tiny_best(tiny):
    """Brute force on a smaller action set: the reward ignores interference, so only the
    highest power can be optimal and the 6 moves at that power are all that matter."""
    mdp = FlatMDP.from_env(tiny, W)
    high = [a for a in range(mdp.n_actions) if tiny.tables.power_of_action[a] == 5]
    best = -np.inf
    for actions in itertools.product(high, repeat=tiny.config.hop_limit):
        s, total = mdp.start, 0.0
        for t, a in enumerate(actions):
            s = mdp.next_state[s, a]
            total += 0.99 ** t * mdp.reward[s]
            if mdp.done[s]:
                break
        best = max(best, total)
    return best


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_finds_the_optimal_policy_of_a_tiny_grid(tiny, tiny_best, seed):
    model = QLearningLFA(n_episodes=2000, random_state=seed,
                         **dict(ALGORITHM_2, learning_rate=0.05)).fit(tiny, W)
    traj = rollout(tiny, model)
    assert traj.terminal and len(traj) == tiny.world.hop_distance_to_destination[0]
    assert feature_expectation([traj], form="reached") @ W == pytest.approx(tiny_best)


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_defaults_fly_a_shortest_path_of_a_tiny_grid(tiny, tiny_best, seed):
    """With the defaults the power can be one level off the best (seed 1)."""
    model = QLearningLFA(n_episodes=2000, random_state=seed).fit(tiny, W)
    traj = rollout(tiny, model)
    assert traj.terminal and len(traj) == tiny.world.hop_distance_to_destination[0]
    assert tiny_best - 0.1 < feature_expectation([traj], form="reached") @ W <= tiny_best + 1e-12


@pytest.mark.parametrize("world, params", [("env", dict()), ("env", dict(AUTHORS_CODE)),
                                           ("env", dict(ALGORITHM_2, l2=0.1)),
                                           ("tiny", dict(max_episode_steps=None,
                                                         epsilon_min=0.5))])
def test_a_run_in_lockstep_is_the_run_alone_bit_for_bit(request, world, params):
    env = request.getfixturevalue(world)
    rng = np.random.default_rng(0)
    weights = np.vstack([W, rng.normal(size=(3, 5))])  # different rewards, different lengths
    weights /= np.linalg.norm(weights, axis=1, keepdims=True)
    runs = QLearningLFA(n_episodes=150, **params).fit_runs(env, weights, [11, 5, 12, 13])
    assert len(runs) == 4 and [r.random_state for r in runs] == [11, 5, 12, 13]
    for r, seed in enumerate([11, 5, 12, 13]):
        alone = QLearningLFA(n_episodes=150, random_state=seed, **params).fit(env, weights[r])
        for name in ("theta_", "episode_returns_", "weights_", "basis_observations_"):
            assert np.array_equal(getattr(runs[r], name), getattr(alone, name)), name
        width = alone.episode_cells_.shape[1]  # without a limit: the longest of each run
        assert np.array_equal(runs[r].episode_cells_[:, :width], alone.episode_cells_)
        assert np.all(runs[r].episode_cells_[:, width:] == -1)
        assert np.array_equal(runs[r].episode_powers_[:, :width], alone.episode_powers_)
    again = QLearningLFA(n_episodes=150, **params).fit_runs(env, weights, [11, 5, 12, 13])
    assert all(np.array_equal(a.theta_, b.theta_) for a, b in zip(runs, again))
    QLearningLFA(n_episodes=3, **params).fit_runs(env, weights[:2], [None, None])


def test_fit_runs_callback_gets_the_fewest_episodes_and_every_runs_returns(env):
    calls = []
    runs = QLearningLFA(n_episodes=250).fit_runs(
        env, np.stack([W, -W]), [1, 2], callback=lambda n, returns: calls.append((n, returns)),
        callback_every=100)
    assert [n for n, _ in calls] == [100, 200, 250]
    for n, returns in calls:
        assert returns.shape == (2, n)
        np.testing.assert_array_equal(returns[0], runs[0].episode_returns_[:n])
        np.testing.assert_array_equal(returns[1], runs[1].episode_returns_[:n])


def test_fit_runs_rejects_bad_input(env):
    model = QLearningLFA(n_episodes=5)
    for weights, seeds in [(W, [0]), (np.stack([W, W]), [0]), (np.zeros((0, 5)), [])]:
        with pytest.raises(ValueError, match=r"weights of shape .*\d+ random_states.*"
                                             r"\(\d+, 5\)"):
            model.fit_runs(env, weights, seeds)
    with pytest.raises(ValueError, match="is invalid"):
        model.fit_runs(env, np.stack([W, [np.nan] * 5]), [0, 1])


def test_bases(env):
    raw = QLearningLFA(n_episodes=50, basis="raw", random_state=0).fit(env, W)
    assert raw.theta_.shape == (36, 6)
    rbf = Nystroem(gamma=50.0, n_components=40, random_state=0)
    model = QLearningLFA(n_episodes=50, basis=rbf, learning_rate=0.1, random_state=0).fit(env, W)
    assert model.theta_.shape == (36, 41) and model.basis_ is not rbf  # a fitted clone
    obs, info = env.reset()
    x = np.r_[1.0, model.basis_.transform(obs[None].astype(float))[0]]
    np.testing.assert_allclose(model.q_values(obs), model.theta_ @ x)
    assert rollout(env, model).cells[0] == env.config.source_cell
    with pytest.raises(ValueError, match=r"basis = 'tiles'.*\['raw', 'onehot'\].*"
                                         r"scikit-learn transformer"):
        QLearningLFA(basis="tiles").fit(env, W)
    with pytest.raises(ValueError, match="basis = 3 is invalid"):
        QLearningLFA(basis=3).fit(env, W)
    with pytest.raises(ValueError, match="its output is not finite"), \
            np.errstate(divide="ignore"):
        QLearningLFA(basis=FunctionTransformer(np.log)).fit(env, W)  # log 0 = -inf
    with pytest.raises(ValueError, match="cannot be saved"):
        model.save("never-written.npz")



def test_same_seed_same_weights(env):
    a = QLearningLFA(n_episodes=200, random_state=5).fit(env, W)
    b = clone(a).fit(env, W)
    c = QLearningLFA(n_episodes=200, random_state=6).fit(env, W)
    np.testing.assert_array_equal(a.theta_, b.theta_)
    np.testing.assert_array_equal(a.episode_returns_, b.episode_returns_)
    assert not np.array_equal(a.theta_, c.theta_)


def test_fit_uses_env_weights_when_none(env):
    env.set_weights(W)
    try:
        model = QLearningLFA(n_episodes=50, random_state=0).fit(env)
    finally:
        env.set_weights(None)
    np.testing.assert_array_equal(model.weights_, W)
    np.testing.assert_array_equal(
        model.theta_, QLearningLFA(n_episodes=50, random_state=0).fit(env, W).theta_)


def test_fit_rejects_bad_input(env):
    with pytest.raises(ValueError, match="weights = None is invalid when env.weights is None"):
        QLearningLFA(n_episodes=5).fit(env)
    with pytest.raises(ValueError, match=r"weights = \[1, 2\] is invalid"):
        QLearningLFA(n_episodes=5).fit(env, [1, 2])
    for params, message in [(dict(gamma=1.5), "gamma = 1.5 is invalid"),
                            (dict(learning_rate=0), "learning_rate = 0 is invalid"),
                            (dict(learning_rate=np.inf), "learning_rate = inf is invalid"),
                            (dict(l2=-1.0), r"l2 = -1\.0.*>= 0"),
                            (dict(l2=200.0), r"learning_rate \* l2 < 1 \(learning_rate = 1.0"),
                            (dict(n_episodes=2.5), "n_episodes = 2.5 is invalid"),
                            (dict(epsilon_min=-1), "epsilon_min = -1 is invalid"),
                            (dict(max_episode_steps=0), "max_episode_steps = 0 is invalid"),
                            (dict(max_episode_steps="forever"),
                             r"max_episode_steps = 'forever'.*'hop_limit', None.*"
                             r"integer >= 1"),
                            (dict(max_episode_steps=True), "max_episode_steps = True is invalid"),
                            (dict(max_episode_steps=None, epsilon_min=0.0),
                             r"max_episode_steps = None.*epsilon_min = 0"),
                            (dict(truncation="cut"), r"truncation = 'cut'.*"
                             r"\['bootstrap', 'terminal'\]")]:
        with pytest.raises(ValueError, match=message):
            QLearningLFA(**params).fit(env, W)


def test_greedy_act_and_q_values(env):
    raw = QLearningLFA(n_episodes=100, basis="raw", random_state=0).fit(env, W)
    obs, info = env.reset()
    np.testing.assert_allclose(raw.q_values(obs), raw.theta_ @ np.r_[1.0, obs])
    model = QLearningLFA(n_episodes=100, random_state=0).fit(env, W)
    q = model.q_values(obs)
    row = np.flatnonzero((model.basis_observations_ == obs.astype(float)).all(axis=1))
    np.testing.assert_array_equal(q, model.theta_[:, row[0]])  # the observation's column
    assert model.act(obs, info) == int(np.argmax(q))
    assert model.q_values(np.stack([obs, obs])).shape == (2, 36)
    with pytest.raises(ValueError, match=r"obs of shape \(4,\) is invalid"):
        model.q_values(np.zeros(4))
    with pytest.raises(NotFittedError):
        QLearningLFA().act(obs, info)


@pytest.mark.parametrize("basis", ["raw", "onehot"])
def test_save_load_round_trip(env, tmp_path, basis):
    model = QLearningLFA(n_episodes=80, learning_rate=0.02, max_episode_steps=6, basis=basis,
                         random_state=4).fit(env, W)
    path = tmp_path / "q.npz"
    model.save(path)
    assert [p.name for p in tmp_path.iterdir()] == ["q.npz"]  # no temp file left behind
    loaded = QLearningLFA.load(path)
    assert loaded.get_params() == model.get_params()
    np.testing.assert_array_equal(loaded.theta_, model.theta_)
    np.testing.assert_array_equal(loaded.episode_returns_, model.episode_returns_)
    np.testing.assert_array_equal(loaded.weights_, model.weights_)
    assert rollout(env, loaded).cells == rollout(env, model).cells
    obs = np.stack([env.reset()[0], np.full(5, 0.5, dtype=np.float32)])  # one off the table
    np.testing.assert_array_equal(loaded.q_values(obs), model.q_values(obs))


def test_save_needs_fit(tmp_path):
    with pytest.raises(NotFittedError):
        QLearningLFA().save(tmp_path / "q.npz")


def test_load_rejects_bad_files(env, tmp_path):
    model = QLearningLFA(n_episodes=20, random_state=0).fit(env, W)
    good = tmp_path / "good.npz"
    model.save(good)
    truncated = tmp_path / "truncated.npz"
    truncated.write_bytes(good.read_bytes()[:100])
    garbage = tmp_path / "garbage.npz"
    garbage.write_bytes(b"not a numpy file at all")
    other = tmp_path / "other.npz"
    np.savez(other, theta=np.zeros((36, 6)))
    wrong_version = tmp_path / "v99.npz"
    with np.load(good) as data:
        fields = dict(data)
    np.savez(wrong_version, **{**fields, "version": np.array(99)})
    wrong_kind = tmp_path / "dqn.npz"
    np.savez(wrong_kind, **{**fields, "format": np.array("uavirl_edu.DQN")})
    bad_shape = tmp_path / "shape.npz"
    reshaped = {**fields, "theta": np.zeros((36, 3))}
    np.savez(bad_shape, **{**reshaped, "sha256": np.array(digest(reshaped))})
    for path, message in [(truncated, "truncated.npz' is not a valid QLearningLFA file"),
                          (garbage, "garbage.npz' is not a valid QLearningLFA file"),
                          (other, "other.npz' is not a valid QLearningLFA file"),
                          (wrong_version, rf"v99\.npz'.*version 99.*reads version {_VERSION}"),
                          (wrong_kind, "holds 'uavirl_edu.DQN'"),
                          (bad_shape, r"'theta'.*\(36, 3\).*\(n, 1188\)")]:
        with pytest.raises(ValueError, match=message):
            QLearningLFA.load(path)
    with pytest.raises(FileNotFoundError):
        QLearningLFA.load(tmp_path / "missing.npz")


def test_recorded_episodes_add_up_to_the_returns(env):
    model = QLearningLFA(n_episodes=120, random_state=2).fit(env, W)
    cells, powers = model.episode_cells_, model.episode_powers_
    assert cells.shape == powers.shape == (120, env.config.hop_limit + 1)
    assert np.all(cells[:, 0] == env.config.source_cell) and np.all(powers[:, 0] == 0)
    reward = env.features.values @ W  # [cell, hops, power]
    for episode in range(120):
        steps = np.flatnonzero(cells[episode] >= 0)[1:]
        total = reward[cells[episode, steps], steps, powers[episode, steps]].sum()
        assert total == pytest.approx(model.episode_returns_[episode])
        last = cells[episode, steps[-1]]
        assert last == env.config.destination_cell or steps[-1] == env.config.hop_limit


def test_callback_reports_every_n_episodes_without_changing_the_training(env):
    calls = []
    model = QLearningLFA(n_episodes=250, random_state=3).fit(
        env, W, callback=lambda n, returns: calls.append((n, returns)), callback_every=100)
    assert [n for n, _ in calls] == [100, 200, 250]  # every 100 episodes and the last
    for n, returns in calls:
        np.testing.assert_array_equal(returns, model.episode_returns_[:n])
    plain = QLearningLFA(n_episodes=250, random_state=3).fit(env, W)
    np.testing.assert_array_equal(model.theta_, plain.theta_)
    np.testing.assert_array_equal(model.episode_returns_, plain.episode_returns_)
    calls.clear()
    QLearningLFA(n_episodes=200, random_state=3).fit(env, W, callback=lambda *a: calls.append(a),
                                                     callback_every=100)
    assert [n for n, _ in calls] == [100, 200]  # the last is not reported twice


@pytest.mark.parametrize("every", [0, -5, 2.5, True, "10"])
def test_bad_callback_every_raises(env, every):
    with pytest.raises(ValueError, match=r"callback_every = .*integer"):
        QLearningLFA(n_episodes=5).fit(env, W, callback=print, callback_every=every)


def test_callback_must_be_callable(env):
    with pytest.raises(ValueError, match=r"callback = 3.*None or a function"):
        QLearningLFA(n_episodes=5).fit(env, W, callback=3)


def test_eval_every_returns_the_best_greedy_flight(env):
    """eval_every: the returned model's greedy flight from the source earns at least as
    much as that of the model of the last episode."""
    from uavirl_edu.evaluation import discounted_return

    last = QLearningLFA(n_episodes=400, random_state=2, eval_every=None).fit(env, W)
    best = QLearningLFA(n_episodes=400, random_state=2, eval_every=10).fit(env, W)
    assert (discounted_return(env, rollout(env, best), W, 0.99)
            >= discounted_return(env, rollout(env, last), W, 0.99) - 1e-9)
    np.testing.assert_array_equal(last.episode_returns_, best.episode_returns_)
    with pytest.raises(ValueError, match="eval_every = 0 is invalid"):
        QLearningLFA(n_episodes=5, eval_every=0).fit(env, W)


# -- crafted files ---------------------------------------------------------------------------
@pytest.fixture(scope="module")
def saved(tiny, tmp_path_factory):
    """A small fitted model and its file's arrays."""
    model = QLearningLFA(n_episodes=20, random_state=0).fit(tiny, W)
    path = model.save(tmp_path_factory.mktemp("saved") / "q.npz")
    with np.load(path, allow_pickle=False) as data:
        return model, {name: data[name] for name in data.files}


def write_signed(path, fields, **changes) -> None:
    """Write ``fields`` with ``changes`` and a checksum recomputed over them (a crafted file
    that passes the checksum, so the field checks must catch it)."""
    fields = {**fields, **changes}
    np.savez(path, **{**fields, "sha256": np.array(digest(fields))})


def params_with(fields, **changes) -> np.ndarray:
    return np.array(json.dumps({**json.loads(str(fields["params"])), **changes}))


def test_save_returns_the_path_and_stores_a_checksum(saved, tmp_path):
    model, fields = saved
    path = model.save(tmp_path / "sub" / "q.npz")
    assert path == tmp_path / "sub" / "q.npz" and path.is_file()
    assert str(fields["sha256"]) == digest(fields) and len(str(fields["sha256"])) == 64
    assert int(fields["version"]) == _VERSION == 5


def test_an_edited_file_fails_its_checksum(saved, tmp_path):
    _, fields = saved
    theta = fields["theta"].copy()
    theta[0, 0] += 1.0
    path = tmp_path / "q.npz"
    np.savez(path, **{**fields, "theta": theta})
    with pytest.raises(ValueError, match=r"q\.npz'.*QLearningLFA file.*'sha256'.*checksum"):
        QLearningLFA.load(path)


def test_a_file_of_the_previous_format_version_is_not_supported(saved, tmp_path):
    _, fields = saved
    path = tmp_path / "v4.npz"
    np.savez(path, **{**fields, "version": np.array(4)})  # 4 had no observation encoding
    with pytest.raises(ValueError, match=r"v4\.npz'.*QLearningLFA file.*'version'.*"
                       r"version 4.*not supported"):
        QLearningLFA.load(path)


def test_a_generator_seed_is_stored_as_none_and_an_integer_as_int(tiny, tmp_path):
    for seed, stored in [(np.random.default_rng(0), None), (np.int64(7), 7)]:
        model = QLearningLFA(n_episodes=3, random_state=seed).fit(tiny, W)
        assert QLearningLFA.load(model.save(tmp_path / "q.npz")).random_state == stored


@pytest.mark.parametrize("name, change, message", [
    ("theta", lambda f: np.where(np.arange(f["theta"].size).reshape(f["theta"].shape) == 3,
                                 np.nan, f["theta"]),
     r"field 'theta' holds nan at \(0, 3\), expected finite numbers"),
    ("theta", lambda f: f["theta"].astype(np.int64), r"field 'theta' has dtype int64"),
    ("theta", lambda f: f["theta"][:7], r"field 'theta' has shape \(7, \d+\), expected "
     r"\(n_actions, \d+\) with n_actions a positive multiple of 6"),
    ("theta", lambda f: f["theta"][:, :-1], r"field 'theta' has shape \(36, \d+\), expected"),
    ("params", lambda f: params_with(f, gamma=5),
     r"field 'params' holds an invalid parameter: gamma = 5 is invalid: expected a number in "
     r"\[0, 1\]"),
    ("params", lambda f: params_with(f, learning_rate=float("nan")),
     r"field 'params' holds an invalid parameter: learning_rate = nan is invalid"),
    ("params", lambda f: params_with(f, gamma=True), r"field 'params' holds gamma = True: "
     "expected None, a number"),
    ("params", lambda f: params_with(f, random_state="seven"),
     r"field 'params' holds random_state = 'seven': expected an integer or None"),
    ("params", lambda f: params_with(f, n_episodes=10**12),
     r"field 'params' holds an invalid parameter: n_episodes = 1000000000000 is invalid: "
     "field 'episode_returns' holds 20 returns"),
    ("params", lambda f: params_with(f, colour="red"),
     r"field 'params' unexpected parameters \['colour'\]"),
    ("params", lambda f: np.array("[1, 2"), r"field 'params' is not valid JSON"),
    ("params", lambda f: np.array("[1, 2]"), r"field 'params' is a list, expected a dict"),
    ("params", lambda f: np.array(3.0), r"field 'params' = array\(3.\) is invalid: expected a "
     "text"),
    ("episode_returns", lambda f: f["episode_returns"][:-1],
     r"field 'params' holds an invalid parameter: n_episodes = 20 is invalid: field "
     "'episode_returns' holds 19 returns"),
    ("episode_returns", lambda f: np.full(20, np.inf), r"field 'episode_returns' holds inf"),
    ("weights", lambda f: f["weights"][:4], r"field 'weights' has shape \(4,\), expected \(5,\)"),
    ("weights", lambda f: f["weights"].astype(complex), r"field 'weights' has dtype complex128"),
    ("basis_observations", lambda f: f["basis_observations"][::-1],
     r"field 'basis_observations' holds \d+ rows, expected at least one, distinct, sorted"),
    ("basis_observations", lambda f: f["basis_observations"][:, :4],
     r"field 'basis_observations' has shape \(\d+, 4\), expected \(n, 5\)"),
    ("format", lambda f: np.array(["uavirl_edu.QLearningLFA"]),
     r"field 'format' = array\(\['uavirl_edu.QLearningLFA'\], .*expected a text"),
    ("version", lambda f: np.array(4.0), r"field 'version' = array\(4.\) is invalid: expected "
     "an integer"),
])
def test_crafted_fields_are_rejected_naming_file_and_field(saved, tmp_path, name, change,
                                                           message):
    _, fields = saved
    path = tmp_path / "crafted.npz"
    write_signed(path, fields, **{name: change(fields)})
    with pytest.raises(ValueError, match=f"crafted.npz' is not a valid QLearningLFA file: "
                       f"{message}"):
        QLearningLFA.load(path)


def test_a_signed_copy_of_the_fields_loads_equal(saved, tmp_path):
    model, fields = saved
    path = tmp_path / "copy.npz"
    write_signed(path, fields)
    loaded = QLearningLFA.load(path)
    assert loaded.get_params() == model.get_params()
    np.testing.assert_array_equal(loaded.theta_, model.theta_)


def test_missing_unexpected_and_pickled_arrays(saved, tmp_path):
    _, fields = saved
    path = tmp_path / "q.npz"
    np.savez(path, **{name: value for name, value in fields.items() if name != "weights"})
    with pytest.raises(ValueError, match=r"q.npz.*missing arrays \['weights'\]"):
        QLearningLFA.load(path)
    np.savez(path, **fields, notes=np.array("hello"))
    with pytest.raises(ValueError, match=r"q.npz.*unexpected arrays \['notes'\]"):
        QLearningLFA.load(path)
    np.savez(path, **{**fields, "theta": np.array([{"a": 1}], dtype=object)})
    with pytest.raises(ValueError, match=r"q.npz.*field 'theta' holds Python objects"):
        QLearningLFA.load(path)


def test_a_directory_is_not_a_model_file(tmp_path):
    with pytest.raises(IsADirectoryError, match="is a directory, not a QLearningLFA file"):
        QLearningLFA.load(tmp_path)
