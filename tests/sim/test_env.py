"""env.py: the Gymnasium contract, the episode rules and the action encoding."""

import gymnasium
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

from uavirl_edu import MOVES, SimConfig, UAVEnv, decode_action, encode_action

INFO_KEYS = {"cell", "hops", "power_index", "power_mw", "throughput_bps", "interference_mw",
             "snr_db", "rate_loss_bps", "distance_to_destination", "neighbour_ues"}


@pytest.mark.parametrize("config", [None, SimConfig(ue_layout="random", ue_mobility=True)])
def test_gymnasium_check_env_passes(config):
    check_env(UAVEnv(config, weights=[0.1, -0.2, 1.0, 0.3, -0.5]), skip_render_check=True)


def test_gymnasium_make_and_render_check():
    env = gymnasium.make("UAVIRL-v0", render_mode="rgb_array")
    check_env(env.unwrapped)
    obs, info = env.reset(seed=0)
    assert env.observation_space.contains(obs) and env.action_space.n == 36
    env.close()


def test_spaces_and_action_encoding():
    env = UAVEnv()
    assert env.action_space == gymnasium.spaces.Discrete(36)
    assert env.observation_space.shape == (5,) and env.observation_space.dtype == np.float32
    for action in range(36):
        move, power = decode_action(action)
        assert encode_action(move, power) == action == power * 6 + move
    assert decode_action(encode_action(MOVES["SE"], 4)) == (2, 4)
    np.testing.assert_array_equal(env.tables.move_of_action, np.arange(36) % 6)
    np.testing.assert_array_equal(env.tables.power_of_action, np.arange(36) // 6)


@pytest.mark.parametrize("call, match", [
    (lambda: encode_action(6, 0), r"move = 6.*0\.\.5"),
    (lambda: encode_action(0, 6), r"power_index = 6.*0\.\.5"),
    (lambda: encode_action(0, 2, n_powers=2), r"power_index = 2 .*0\.\.1"),
    (lambda: decode_action(36), r"action = 36.*0\.\.35"),
    (lambda: decode_action(-1), r"action = -1 is invalid"),
    (lambda: decode_action(True), r"action = True is invalid"),
    (lambda: encode_action(True, 0), r"move = True is invalid"),
    (lambda: encode_action(0, np.bool_(True)), r"power_index = np\.True_ is invalid"),
])
def test_encoding_errors(call, match):
    with pytest.raises(ValueError, match=match):
        call()


def run(env, actions, seed, start=None):
    options = None if start is None else {"start_cell": start}
    obs, info = env.reset(seed=seed, options=options)
    steps = [(obs, 0.0, False, False, info)]
    for action in actions:
        steps.append(env.step(action))
        if steps[-1][2] or steps[-1][3]:
            break
    return steps


def assert_same_steps(a, b):
    assert len(a) == len(b)
    for (obs_a, r_a, te_a, tr_a, info_a), (obs_b, r_b, te_b, tr_b, info_b) in zip(a, b):
        np.testing.assert_array_equal(obs_a, obs_b)
        assert (r_a, te_a, tr_a, info_a) == (r_b, te_b, tr_b, info_b)


@pytest.mark.parametrize("config", [SimConfig(), SimConfig(ue_layout="random", ue_seed=2,
                                                           ue_mobility=True, ue_step_m=4.0)])
def test_same_seed_same_rollout(config):
    actions = np.random.default_rng(0).integers(36, size=8)
    weights = [0.2, -0.1, 1.0, 0.5, -0.7]
    a = run(UAVEnv(config, weights), actions, seed=11)
    b = run(UAVEnv(config, weights), actions, seed=11)
    assert_same_steps(a, b)
    env = UAVEnv(config, weights)  # resetting with the same seed replays the episode
    assert_same_steps(run(env, actions, seed=11), run(env, actions, seed=11))


def test_mobility_depends_on_the_seed():
    env = UAVEnv(SimConfig(ue_layout="random", ue_mobility=True, ue_step_m=4.0))
    actions = [encode_action(MOVES["N"], 5)] * 3
    a, b = run(env, actions, seed=1), run(env, actions, seed=2)
    assert a[-1][4]["interference_mw"] != b[-1][4]["interference_mw"]


def test_terminated_at_destination_on_the_shortest_path():
    env = UAVEnv(weights=[0, 0, 1, 0, 0])
    moves = ["NE", "NE", "NE", "NE", "N", "N"]
    steps = run(env, [encode_action(MOVES[m], 1) for m in moves], seed=0)
    assert [s[4]["cell"] for s in steps] == [0, 6, 11, 17, 22, 23, 24]
    assert [s[2] for s in steps] == [False] * 6 + [True]
    assert not any(s[3] for s in steps)
    assert [s[1] for s in steps] == [0.0] * 6 + [1.0]  # reward w . phi(s'): success feature
    assert steps[-1][4]["distance_to_destination"] == 0 and steps[-1][0][2] == 1.0


def test_truncated_at_hop_limit():
    env = UAVEnv(SimConfig(hop_limit=3))
    steps = run(env, [encode_action(MOVES["N"], 0)] * 10, seed=0)
    assert len(steps) == 4
    assert [s[3] for s in steps] == [False, False, False, True]
    assert not any(s[2] for s in steps)
    assert steps[-1][4]["hops"] == 3 and steps[-1][0][1] == 1.0


def test_off_grid_move_stays_and_uses_a_step():
    env = UAVEnv()
    env.reset(seed=0)
    obs, _, terminated, truncated, info = env.step(encode_action(MOVES["S"], 2))
    assert (info["cell"], info["hops"], info["power_index"]) == (0, 1, 2)
    assert env.state == (0, 1, 2) and not (terminated or truncated)
    assert env.world.uav.path == [0, 0]


def test_invalid_action_and_step_after_end():
    env = UAVEnv()
    env.reset(seed=0)
    for bad in (36, -1, 2.0, "N", None, True, np.bool_(False)):
        with pytest.raises(ValueError, match=r"action = .*integer in 0\.\.35"):
            env.step(bad)
    with pytest.raises(RuntimeError, match="call reset"):
        UAVEnv().step(0)  # never reset
    run(env, [encode_action(MOVES["S"], 0)] * 8, seed=0)
    with pytest.raises(RuntimeError, match="after the episode ended"):
        env.step(0)


def test_start_cell_option():
    env = UAVEnv()
    obs, info = env.reset(seed=0, options={"start_cell": 5})
    assert info["cell"] == 5 and info["hops"] == 0 and env.state == (5, 0, 0)
    assert env.world.uav.path == [5]
    np.testing.assert_array_equal(obs, env.tables.features(5, 0, 0).astype(np.float32))
    obs, info = env.reset(seed=0, options={"start_cell": np.int64(12)})
    assert info["cell"] == 12
    env.reset(options={"start_cell": 24})  # already at the destination: nothing to do
    with pytest.raises(RuntimeError, match="after the episode ended"):
        env.step(0)
    for bad in (25, -1, 1.5, "0", True):
        with pytest.raises(ValueError, match=r"options\['start_cell'\] = .* 0\.\.24"):
            env.reset(options={"start_cell": bad})


def test_a_rejected_action_leaves_the_world_unchanged():
    # with moving UEs a step moves them: a rejected step must not
    env = UAVEnv(SimConfig(ue_mobility=True))
    env.reset(seed=0)
    before = env.world.ue_positions_m.copy()
    with pytest.raises(ValueError, match="action = True is invalid"):
        env.step(True)
    np.testing.assert_array_equal(env.world.ue_positions_m, before)
    assert env.state == (0, 0, 0)


@pytest.mark.parametrize("config", ["paper", {"n_rows": 5}, 5])
def test_config_must_be_a_simconfig(config):
    with pytest.raises(ValueError, match=r"config = .*None.*SimConfig"):
        UAVEnv(config=config)


def test_info_keys_and_values_match_the_world():
    env = UAVEnv()
    env.reset(seed=0)
    *_, info = env.step(encode_action(MOVES["NE"], 3))
    assert set(info) == INFO_KEYS
    tables = env.world.tables
    assert info["cell"] == 6 and info["power_mw"] == env.config.powers_mw[3]
    assert info["throughput_bps"] == tables.throughput_bps[6, 3]
    assert info["interference_mw"] == tables.interference_mw[6, 3]
    assert info["snr_db"] == tables.snr_db[6, 3]
    assert info["neighbour_ues"] == tables.neighbour_ue_counts[6]
    assert info["distance_to_destination"] == 5


def test_weights_and_reward():
    w = np.array([-1.0, -0.5, 1.0, 0.4, -0.8])
    env = UAVEnv(weights=w)
    env.reset(seed=0)
    obs, reward, *_ = env.step(encode_action(MOVES["N"], 5))
    assert reward == pytest.approx(float(obs.astype(float) @ w), rel=1e-6)
    env.set_weights(None)
    assert env.weights is None and env.step(0)[1] == 0.0
    for bad in ([1.0, 2.0], [0, 0, 0, 0, np.nan], [[1, 2, 3, 4, 5]]):
        with pytest.raises(ValueError, match="weights = .*5 finite numbers"):
            UAVEnv(weights=bad)


def test_mdp_tables_match_step():
    env = UAVEnv()
    t = env.tables
    for cell in range(24):  # every cell but the destination, where an episode is over
        for action in range(36):
            env.reset(options={"start_cell": cell})
            _, _, _, _, info = env.step(action)
            assert info["cell"] == t.next_cell[cell, action]
            assert info["power_index"] == t.power_of_action[action]
    assert (t.source_cell, t.destination_cell, t.hop_limit, t.n_actions) == (0, 24, 8, 36)


def test_render_rgb_array():
    env = UAVEnv(render_mode="rgb_array")
    run(env, [encode_action(MOVES["NE"], 5), encode_action(MOVES["N"], 0)], seed=0)
    frame = env.render()
    assert frame.dtype == np.uint8 and frame.ndim == 3 and frame.shape[2] == 3
    assert frame.shape[0] > 100 and frame.shape[1] > 100
    assert len(np.unique(frame.reshape(-1, 3), axis=0)) > 10  # a drawing, not a blank canvas
    assert UAVEnv().render() is None
    with pytest.raises(ValueError, match="render_mode = 'human' is invalid"):
        UAVEnv(render_mode="human")


@pytest.mark.parametrize("options, match", [
    ({"start_cel": 3}, r"options = \{'start_cel': 3\} is invalid: unknown key\(s\) 'start_cel'; "
                       r"expected only \['start_cell'\]"),
    ({"start_cell": 3, "seed": 1}, r"unknown key\(s\) 'seed'"),
    ([1, 2], r"options = \[1, 2\] is invalid: expected None or a dict"),
    ("start_cell", r"options = 'start_cell' is invalid: expected None or a dict"),
    (("start_cell", 3), r"options = \('start_cell', 3\) is invalid"),
])
def test_reset_refuses_options_it_does_not_read(options, match):
    env = UAVEnv()
    env.reset(seed=0, options={"start_cell": 5})
    with pytest.raises(ValueError, match=match):
        env.reset(options=options)
    assert env.state == (5, 0, 0)  # a refused reset changes nothing
    assert env.reset(options={})[1]["cell"] == 0  # no option: the source


@pytest.mark.parametrize("weights", [["1", "0", "0", "0", "0"], [1e308] * 5,
                                     [True, True, False, False, True]])
def test_weights_that_are_not_real_numbers_or_overflow_are_refused(weights):
    with pytest.raises(ValueError, match="weights = .*5 finite numbers"):
        UAVEnv(weights=weights)


def test_weights_whose_reward_table_is_not_finite_are_refused():
    # the reference code's hops feature reaches 5: 5 * 1e308 overflows though sum |w| does not
    from uavirl_edu.sim.env import reference_code_env
    with pytest.raises(ValueError, match=r"weights = .* is invalid: the reward w \. phi\(s\) "
                                         "overflows"):
        reference_code_env(weights=[0.0, 1e308, 0.0, 0.0, 0.0])
    env = UAVEnv(weights=[1.0, 0.0, 0.0, 0.0, 0.0])
    with pytest.raises(ValueError, match="weights = "):
        env.set_weights([np.nan] * 5)
    np.testing.assert_array_equal(env.weights, [1.0, 0.0, 0.0, 0.0, 0.0])  # kept
    assert np.all(np.isfinite(UAVEnv(weights=[1e307] * 5)._reward_table))


def test_render_of_a_large_grid_draws_a_frame_without_a_label_per_cell():
    env = UAVEnv(SimConfig(n_rows=100, n_cols=100, destination_cell=9999, ue_layout="random"),
                 render_mode="rgb_array")
    run(env, [encode_action(MOVES["NE"], 5)], seed=0)
    frame = env.render()
    assert frame.dtype == np.uint8 and len(np.unique(frame.reshape(-1, 3), axis=0)) > 10