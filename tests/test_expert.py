"""The exact expert: DP equals brute force, the default weights behave as documented, and
demonstrations (with and without wind) are closed-loop and seeded."""

from __future__ import annotations

import numpy as np
import pytest
from sklearn.base import clone
from sklearn.exceptions import NotFittedError

from uavirl_edu import (DEFAULT_EXPERT_WEIGHTS, OptimalExpert, Plan, SimConfig, UAVEnv, demonstrate,
                        paper_cost, rollout)
from uavirl_edu.expert import simple_paths
from uavirl_edu.sim.env import MDPTables

SMALL_GRIDS = {
    "3x3": SimConfig(n_rows=3, n_cols=3, destination_cell=8, hop_limit=3, ue_layout="random",
                     n_ues=12),
    "4x4": SimConfig(n_rows=4, n_cols=4, destination_cell=15, hop_limit=4, ue_layout="random",
                     n_ues=20),
}
PAPER = {"alpha": 1e3, "beta": 1.0, "delta": 0.0}


@pytest.fixture(scope="module")
def small_envs() -> dict[str, UAVEnv]:
    return {name: UAVEnv(cfg) for name, cfg in SMALL_GRIDS.items()}


# -- brute force ------------------------------------------------------------------------------
def all_action_sequences(n_actions: int, steps: int) -> np.ndarray:
    """Every sequence of ``steps`` joint actions, one per row."""
    return np.stack(np.unravel_index(np.arange(n_actions ** steps), (n_actions,) * steps),
                    axis=1)


def brute_force_return(tables: MDPTables, weights, gamma: float, start: int,
                       hops: int = 0) -> float:
    """Best discounted return over every action sequence from (start, hops)."""
    reward = tables.features.values @ np.asarray(weights, dtype=float)
    seqs = all_action_sequences(tables.n_actions, tables.hop_limit - hops)
    cell = np.full(len(seqs), start)
    alive = np.ones(len(seqs), dtype=bool)
    total = np.zeros(len(seqs))
    for t in range(seqs.shape[1]):
        cell = np.where(alive, tables.next_cell[cell, seqs[:, t]], cell)
        step = reward[cell, hops + t + 1, tables.power_of_action[seqs[:, t]]]
        total += np.where(alive, gamma ** t * step, 0.0)
        alive &= cell != tables.destination_cell
    return float(total.max())


def brute_force_paper_walks(env: UAVEnv, start: int, alpha: float, beta: float,
                            delta: float) -> float:
    """Least cost of (10) over every action sequence (walks with revisits and off-grid
    stays allowed) that reaches the destination within the hop limit."""
    tables, radio = env.tables, env.world.tables
    seqs = all_action_sequences(tables.n_actions, tables.hop_limit)
    cell = np.full(len(seqs), start)
    alive = np.ones(len(seqs), dtype=bool)
    total = np.zeros(len(seqs))
    for t in range(seqs.shape[1]):
        cell = np.where(alive, tables.next_cell[cell, seqs[:, t]], cell)
        power = tables.power_of_action[seqs[:, t]]
        step = np.where(radio.meets_threshold[cell, power],
                        alpha * radio.interference_mw[cell, power] + beta + delta, np.inf)
        total += np.where(alive, step, 0.0)
        alive &= cell != tables.destination_cell
    return float(np.where(alive, np.inf, total).min())


def best_simple_path_cost(env: UAVEnv, path: tuple[int, ...], alpha: float, beta: float,
                          delta: float) -> float:
    """Cost (10) of a simple path with the best admissible power in every cell."""
    radio = env.world.tables
    step = np.where(radio.meets_threshold, alpha * radio.interference_mw, np.inf).min(axis=1)
    return float(step[list(path[1:])].sum() + (beta + delta) * (len(path) - 1))


def test_simple_paths_are_the_simple_walks_that_reach_the_destination(small_envs):
    env = small_envs["3x3"]
    tables, goal = env.tables, env.config.destination_cell
    walks = set()
    seqs = all_action_sequences(tables.n_actions, tables.hop_limit)
    for seq in seqs[(seqs < 6).all(axis=1)]:  # the moves at power 0
        cells = [env.config.source_cell]
        for action in seq:
            cells.append(int(tables.next_cell[cells[-1], action]))
            if cells[-1] == goal:
                break
        if cells[-1] == goal and len(set(cells)) == len(cells):
            walks.add(tuple(cells))
    paths = simple_paths(env)
    assert len(paths) == len(set(paths)) and set(paths) == walks
    assert simple_paths(env, max_moves=1) == []
    with pytest.raises(ValueError, match="start = 9 is invalid"):
        simple_paths(env, 9)
    with pytest.raises(ValueError, match="max_moves = -1 is invalid"):
        simple_paths(env, max_moves=-1)


# -- the reward objective --------------------------------------------------------------------
@pytest.mark.parametrize("grid", ["3x3", "4x4"])
def test_reward_dp_equals_brute_force_on_small_grids(small_envs, grid):
    env = small_envs[grid]
    rng = np.random.default_rng(3)
    weight_sets = [DEFAULT_EXPERT_WEIGHTS, *rng.uniform(-1, 1, size=(3, 5))]
    starts = range(env.config.n_cells) if grid == "3x3" else [env.config.source_cell, 5]
    for weights in weight_sets:
        expert = OptimalExpert(weights, gamma=0.9).fit(env)
        for start in starts:
            if start == env.config.destination_cell:
                continue
            expected = brute_force_return(env.tables, weights, 0.9, start)
            assert expert.value_[start, 0] == pytest.approx(expected, abs=1e-12)


def test_reward_dp_values_from_later_hops(small_envs):
    env = small_envs["3x3"]
    expert = OptimalExpert((0.3, -0.2, 0.8, 0.4, -0.7)).fit(env)
    for start in (0, 4, 6):
        for hops in (1, 2):
            expected = brute_force_return(env.tables, expert.weights_, 0.99, start, hops)
            assert expert.value_[start, hops] == pytest.approx(expected, abs=1e-12)


def test_plan_value_is_the_return_realised_in_the_environment(small_envs, env):
    for environment in (*small_envs.values(), env):
        expert = OptimalExpert().fit(environment)
        plan = expert.plan()
        environment.set_weights(DEFAULT_EXPERT_WEIGHTS)
        traj = rollout(environment, expert)
        realised = float(sum(0.99 ** t * (np.asarray(DEFAULT_EXPERT_WEIGHTS) @ phi)
                             for t, phi in enumerate(traj.obs[1:])))
        assert realised == pytest.approx(plan.value, abs=1e-6)  # obs are float32
        assert tuple(traj.cells) == plan.cells
        assert tuple(traj.acts) == plan.actions


def test_ties_go_to_the_lowest_action_id(env):
    expert = OptimalExpert(np.zeros(5)).fit(env)
    live = expert.policy_[:env.config.destination_cell, :env.config.hop_limit]
    assert np.all(live == 0)
    assert np.all(expert.value_ == 0.0)


def test_policy_table_shapes_and_terminal_states(env):
    expert = OptimalExpert().fit(env)
    n_cells, limit, dest = env.config.n_cells, env.config.hop_limit, env.config.destination_cell
    assert expert.policy_.shape == expert.value_.shape == (n_cells, limit + 1)
    assert expert.q_.shape == (n_cells, limit + 1, env.action_space.n)
    assert np.all(expert.policy_[dest] == -1) and np.all(expert.policy_[:, limit] == -1)
    assert np.all(expert.value_[dest] == 0) and np.all(expert.value_[:, limit] == 0)
    assert expert.episode_returns_.shape == (0,)
    live = np.delete(expert.policy_[:, :limit], dest, axis=0)
    assert live.min() >= 0 and live.max() < env.action_space.n


# -- the default weights ---------------------------------------------------------------------
def test_default_plan(env):
    plan = OptimalExpert().fit(env).plan()
    assert isinstance(plan, Plan) and plan.reaches_destination
    assert plan.cells == (0, 1, 2, 3, 9, 14, 19, 24)
    assert plan.powers_mw == (170.0, 140.0, 140.0, 110.0, 200.0, 140.0, 200.0)
    assert len(plan) == len(plan.moves) == len(plan.power_indices) == 7
    assert np.linalg.norm(DEFAULT_EXPERT_WEIGHTS) <= 1.0
    with pytest.raises(AttributeError):
        plan.value = 0.0  # frozen


def test_default_expert_uses_more_power_over_sparse_neighbourhoods(env):
    expert = OptimalExpert().fit(env)
    counts = env.world.tables.neighbour_ue_counts
    order = np.argsort(counts, kind="stable")
    # the power chosen when entering each cell, read off the policy table at hop 1
    power = np.full(env.config.n_cells, -1)
    for cell in range(env.config.n_cells):
        for prev in range(env.config.n_cells):
            a = expert.policy_[prev, 0]
            if a >= 0 and env.tables.next_cell[prev, a] == cell:
                power[cell] = env.tables.power_of_action[a]
    best = (env.features.values[:, 1] @ np.asarray(DEFAULT_EXPERT_WEIGHTS)).argmax(axis=1)
    assert np.all(np.diff(best[order]) <= 0)  # non-increasing in the neighbour-UE count
    assert best[counts.argmin()] == env.config.n_powers - 1 and best[counts.argmax()] == 0
    entered = power >= 0
    assert np.array_equal(power[entered], best[entered])  # the policy uses those powers


def test_default_expert_detours_around_dense_cells(env):
    plan = OptimalExpert().fit(env).plan()
    counts = env.world.tables.neighbour_ue_counts
    shortest = [p for p in simple_paths(env, 0) if len(p) - 1 == 6]
    assert shortest and all(counts[list(p)].max() >= 14 for p in shortest)
    assert len(plan) == 7 and counts[list(plan.cells)].max() < 14
    # a costlier hop removes the detour
    costly = OptimalExpert((-0.1, -0.2, 0.5, 0.2, -0.6)).fit(env).plan()
    assert len(costly) == 6 and costly.reaches_destination


def test_default_expert_reaches_the_destination_from_every_feasible_state(env):
    expert = OptimalExpert().fit(env)
    dist, limit = env.world.hop_distance_to_destination, env.config.hop_limit
    for cell in range(env.config.n_cells - 1):
        for hops in range(limit):
            if dist[cell] > limit - hops:
                continue
            c, h = cell, hops
            while c != env.config.destination_cell and h < limit:
                c, h = int(env.tables.next_cell[c, expert.action(c, h)]), h + 1
            assert c == env.config.destination_cell, (cell, hops)


# -- the paper's objective (10) --------------------------------------------------------------
@pytest.mark.parametrize("grid", ["3x3", "4x4"])
def test_paper_dp_equals_brute_force_over_all_walks(small_envs, grid):
    env = small_envs[grid]
    if grid == "3x3":
        params, starts = ((1e3, 1.0, 0.0), (5e3, 0.2, 0.3), (0.0, 1.0, 1.0)), range(8)
    else:  # 36**4 walks per start: a few starts with spare hops
        params, starts = ((1e3, 1.0, 0.0),), (0, 5, 10)
    for alpha, beta, delta in params:
        expert = OptimalExpert(objective="paper", alpha=alpha, beta=beta, delta=delta).fit(env)
        for start in starts:
            walks = brute_force_paper_walks(env, start, alpha, beta, delta)
            paths = min(best_simple_path_cost(env, p, alpha, beta, delta)
                        for p in simple_paths(env, start))
            assert expert.value_[start, 0] == pytest.approx(walks, rel=1e-12)
            assert walks == pytest.approx(paths, rel=1e-12)  # revisits never pay
            plan = expert.plan(start)
            assert len(set(plan.cells)) == len(plan.cells)


@pytest.mark.parametrize("threshold", [10.0e6, 12.3e6])
def test_paper_dp_equals_simple_path_enumeration_on_the_default_grid(threshold):
    env = UAVEnv(SimConfig(throughput_threshold_bps=threshold))
    admissible = env.world.tables.meets_threshold
    assert admissible.all() == (threshold == 10.0e6)  # the larger threshold binds
    expert = OptimalExpert(objective="paper", **PAPER).fit(env)
    for start in (0, 5, 12):
        paths = simple_paths(env, start)
        best = min(best_simple_path_cost(env, p, **PAPER) for p in paths)
        plan = expert.plan(start)
        assert plan.value == pytest.approx(best, rel=1e-12)
        assert plan.cells in paths  # a simple path: no revisits
        assert paper_cost(env, plan.cells, plan.power_indices, **PAPER) == \
            pytest.approx(plan.value, rel=1e-12)
        assert all(admissible[c, p] for c, p in zip(plan.cells[1:], plan.power_indices))
        lowest = int(np.argmax(admissible[0]))
        assert set(plan.power_indices) == {lowest}  # throughput is not in (10): least power


def test_paper_objective_infeasible_states_fall_back_towards_the_destination(env):
    expert = OptimalExpert(objective="paper", **PAPER).fit(env)
    limit = env.config.hop_limit
    assert np.isinf(expert.value_[0, limit - 2])  # 6 moves needed, 2 left
    action = expert.action(0, limit - 2)
    nxt = env.tables.next_cell[0, action]
    assert env.world.hop_distance_to_destination[nxt] == 5
    impossible = OptimalExpert(objective="paper").fit(
        UAVEnv(SimConfig(throughput_threshold_bps=1e9)))
    plan = impossible.plan()
    assert np.isinf(plan.value) and plan.reaches_destination and len(plan) == 6


def test_paper_cost_is_the_dp_value_of_the_plan(small_envs):
    env = small_envs["4x4"]
    params = {"alpha": 5e3, "beta": 0.2, "delta": 0.3}
    plan = OptimalExpert(objective="paper", **params).fit(env).plan(5)
    assert paper_cost(env, plan.cells, plan.power_indices, **params) == \
        pytest.approx(plan.value, rel=1e-12)


def test_paper_cost_checks_its_input(env):
    with pytest.raises(ValueError, match=r"T\+1 cells and T power indices"):
        paper_cost(env, [0, 1, 2], [0], **PAPER)


# -- act, plan, sklearn ----------------------------------------------------------------------
def test_act_reads_the_policy_table_and_recovers_from_any_state(env):
    expert = OptimalExpert().fit(env)
    obs, info = env.reset(options={"start_cell": 5})
    assert expert.act(obs, info) == expert.policy_[5, 0]
    plan = expert.plan(5)
    assert plan.cells[0] == 5 and plan.reaches_destination
    info = dict(info, hops=3, cell=10)
    assert expert.act(obs, info) == expert.policy_[10, 3]


def test_sklearn_contract(env):
    expert = OptimalExpert(objective="paper", alpha=2.0)
    assert expert.get_params()["alpha"] == 2.0
    twin = clone(OptimalExpert((1, 0, 0, 0, 0))).fit(env, weights=(0, 0, 1, 0, 0))
    assert np.array_equal(twin.weights_, [0, 0, 1, 0, 0])  # fit's weights win
    assert np.array_equal(OptimalExpert().fit(env).weights_, DEFAULT_EXPERT_WEIGHTS)


@pytest.mark.parametrize("kwargs, match", [
    ({"objective": "best"}, "objective = 'best' is invalid"),
    ({"alpha": -1.0}, "alpha = -1.0 is invalid"),
    ({"beta": float("nan")}, "beta = nan is invalid"),
    ({"beta": 0.0, "delta": 0.0}, r"beta = 0\.0 and delta = 0\.0.*beta \+ delta > 0"),
    ({"gamma": 0.0}, "gamma = 0.0 is invalid"),
    ({"weights": (1.0, 2.0)}, r"weights = \(1\.0, 2\.0\).*5 finite"),
    ({"weights": (1, 1, 1, 1, 1), "objective": "paper"}, "is invalid with objective='paper'"),
])
def test_bad_parameters_raise(env, kwargs, match):
    with pytest.raises(ValueError, match=match):
        OptimalExpert(**kwargs).fit(env)


def test_bad_calls_raise(env):
    with pytest.raises(NotFittedError, match="not fitted"):
        OptimalExpert().plan()
    expert = OptimalExpert().fit(env)
    with pytest.raises(ValueError, match="start_cell = 25 is invalid"):
        expert.plan(25)
    with pytest.raises(ValueError, match="cell = 24 is the destination"):
        expert.action(24, 0)
    with pytest.raises(ValueError, match="hops = 8 is invalid"):
        expert.action(0, 8)
    with pytest.raises(ValueError, match="cell = -1 is invalid"):
        expert.action(-1, 0)
    # booleans are not cells, hop counts or counts
    with pytest.raises(ValueError, match="start_cell = True is invalid"):
        expert.plan(True)
    with pytest.raises(ValueError, match="hops = False is invalid"):
        expert.action(0, False)
    with pytest.raises(ValueError, match="n = True is invalid"):
        demonstrate(env, expert, True, np.random.default_rng(0))
    with pytest.raises(ValueError, match="wind = True is invalid"):
        demonstrate(env, expert, 2, np.random.default_rng(0), wind=True)


# -- demonstrations and wind -----------------------------------------------------------------
def test_demonstrations_without_wind_are_copies_of_the_optimal_trajectory(env):
    expert = OptimalExpert().fit(env)
    demos = demonstrate(env, expert, 4, np.random.default_rng(0))
    plan = expert.plan()
    assert len(demos) == 4 and all(d == demos[0] for d in demos)
    assert tuple(demos[0].cells) == plan.cells and tuple(demos[0].acts) == plan.actions
    assert demos[0].terminal


def test_windy_demonstrations_are_seeded_closed_loop_and_varied(env):
    expert = OptimalExpert().fit(env)
    first = demonstrate(env, expert, 12, np.random.default_rng(7), wind=0.3)
    again = demonstrate(env, expert, 12, np.random.default_rng(7), wind=0.3)
    other = demonstrate(env, expert, 12, np.random.default_rng(8), wind=0.3)
    assert first == again and first != other
    assert len({tuple(d.cells) for d in first}) > 3
    adjacency = env.world.grid.adjacency()
    for demo in first:
        for t, action in enumerate(demo.acts):  # the expert acts on the state it is in
            assert action == expert.policy_[demo.cells[t], demo.infos[t]["hops"]]
            planned = env.tables.next_cell[demo.cells[t], action]
            landed = demo.cells[t + 1]
            assert landed == planned or adjacency[planned, landed]
        assert [info["hops"] for info in demo.infos] == list(range(len(demo) + 1))


def test_full_wind_pushes_after_every_move_that_does_not_end_the_episode(env):
    expert = OptimalExpert().fit(env)
    demo = demonstrate(env, expert, 1, np.random.default_rng(1), wind=1.0)[0]
    for t, action in enumerate(demo.acts[:-1]):
        assert demo.cells[t + 1] != env.tables.next_cell[demo.cells[t], action]


def test_push_keeps_hops_and_power_and_can_end_the_episode(env):
    env.reset()
    env.step(3 * 6 + 1)  # NE at power 3 into cell 6
    obs, reward, terminated, truncated, info = env.push(7)
    assert (info["cell"], info["hops"], info["power_index"]) == (7, 1, 3)
    assert not (terminated or truncated) and env.world.uav.path == [0, 6, 7]
    assert np.array_equal(obs, env.features.values[7, 1, 3].astype(np.float32))
    *_, terminated, _, _ = env.push(24)
    assert terminated
    with pytest.raises(RuntimeError, match="push\\(\\) called after the episode ended"):
        env.push(3)
    env.reset()
    with pytest.raises(ValueError, match="cell = 25 is invalid"):
        env.push(25)


@pytest.mark.parametrize("kwargs, match", [
    ({"n": 0}, "n = 0 is invalid"),
    ({"wind": 1.5}, "wind = 1.5 is invalid"),
    ({"rng": 3}, r"rng = 3.*numpy\.random\.Generator"),
])
def test_demonstrate_checks_its_arguments(env, kwargs, match):
    args = {"n": 2, "rng": np.random.default_rng(0), "wind": 0.1, **kwargs}
    with pytest.raises(ValueError, match=match):
        demonstrate(env, OptimalExpert().fit(env), **args)


def test_the_default_weights_follow_the_feature_model():
    from uavirl_edu.sim.models.paper import DEFAULT_EXPERT_WEIGHTS
    from uavirl_edu.sim.models.reference_code import REFERENCE_CODE_EXPERT_WEIGHTS
    from uavirl_edu.expert import default_expert_weights
    from uavirl_edu.sim.models import FEATURE_NAMES
    from uavirl_edu.sim.models.reference_code import FEATURE_NAMES as CODE_FEATURE_NAMES

    paper = dict(zip(FEATURE_NAMES, DEFAULT_EXPERT_WEIGHTS))
    code = dict(zip(CODE_FEATURE_NAMES, REFERENCE_CODE_EXPERT_WEIGHTS))
    assert all(code[name] == paper[name] for name in set(paper) & set(code))  # same by name
    config = SimConfig.from_model_preset("reference-code")
    assert default_expert_weights(config) == REFERENCE_CODE_EXPERT_WEIGHTS
    assert default_expert_weights(SimConfig()) == DEFAULT_EXPERT_WEIGHTS
    env = UAVEnv(config)
    expert = OptimalExpert().fit(env)
    np.testing.assert_array_equal(expert.weights_, REFERENCE_CODE_EXPERT_WEIGHTS)
    assert rollout(env, expert).terminal  # the paper's weights in this order hover instead
    paper_order = OptimalExpert(weights=DEFAULT_EXPERT_WEIGHTS).fit(env)
    assert not rollout(env, paper_order).terminal
