"""features.py: the five features of section 3.1 stay in [0, 1], bounds taken from the world."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from uavirl_edu import FEATURE_NAMES, SimConfig, UAVEnv, World, feature_table
from uavirl_edu.sim.features import check_weights

CONFIGS = {
    "paper": SimConfig(),
    "los": SimConfig(channel="los", preset="suburban"),
    "random-ues": SimConfig(ue_layout="random", ue_seed=3, n_ues=40),
    "mobile-ues": SimConfig(ue_layout="random", ue_seed=1, ue_mobility=True, ue_step_m=3.0),
    "3x4": SimConfig(n_rows=3, n_cols=4, destination_cell=11, ue_layout="random", n_ues=20,
                     hop_limit=5, powers_mw=(10.0, 300.0)),
}
ENVS = {name: UAVEnv(cfg) for name, cfg in CONFIGS.items()}


@settings(max_examples=60, deadline=None, database=None)
@given(name=st.sampled_from(sorted(ENVS)), start=st.integers(0, 24), seed=st.integers(0, 2**31),
       actions=st.lists(st.integers(0, 35), min_size=8, max_size=8))
def test_features_in_unit_interval_on_random_rollouts(name, start, seed, actions):
    env = ENVS[name]
    start %= env.config.n_cells
    n_actions = env.action_space.n
    obs, info = env.reset(seed=seed, options={"start_cell": start})
    observations = [obs]
    done = start == env.config.destination_cell
    for action in actions:
        if done:
            break
        obs, _, terminated, truncated, info = env.step(action % n_actions)
        observations.append(obs)
        done = terminated or truncated
        assert obs[2] == float(info["cell"] == env.config.destination_cell)  # success
        assert obs[1] == pytest.approx(info["hops"] / env.config.hop_limit)
    observations = np.array(observations)
    assert observations.dtype == np.float32 and observations.shape[1] == len(FEATURE_NAMES)
    assert np.all((observations >= 0.0) & (observations <= 1.0))


@pytest.mark.parametrize("name", sorted(CONFIGS))
def test_bounds_derived_from_the_world(name):
    world = World(CONFIGS[name])
    values = feature_table(world).values
    assert values.shape == (world.config.n_cells, world.config.hop_limit + 1,
                            world.config.n_powers, 5)
    assert np.all((values >= 0.0) & (values <= 1.0))
    for k in range(5):  # every feature spans exactly [0, 1] over the state space
        assert values[..., k].min() == 0.0 and values[..., k].max() == 1.0


def test_feature_definitions_on_the_default_world():
    world = World()
    table = feature_table(world)
    tables = world.tables
    hop = world.hop_distance_to_destination
    np.testing.assert_allclose(table.values[:, 0, 0, 0], hop / hop.max())
    np.testing.assert_allclose(table.values[0, :, 0, 1], np.arange(9) / 8)
    np.testing.assert_array_equal(np.flatnonzero(table.values[:, 0, 0, 2]), [24])
    thr = tables.throughput_bps
    np.testing.assert_allclose(table.values[:, 3, :, 3], (thr - thr.min()) / np.ptp(thr))
    intf = tables.interference_mw
    np.testing.assert_allclose(table.values[:, 3, :, 4], (intf - intf.min()) / np.ptp(intf))
    assert table(0, 0, 0)[0] == 1.0 and table(24, 6, 5)[2] == 1.0


def test_interference_feature_is_neighbour_ues_times_power():
    """Every neighbour BS is sqrt(3) R away, so eq. (7) summed over the neighbour UEs is
    (UEs in neighbour cells) x power x one gain: the normalised feature is independent of the
    altitude and the channel, while the raw interference is not."""
    for altitude in (20.0, 50.0, 120.0):
        world = World(SimConfig(altitude_m=altitude))
        load = world.tables.neighbour_ue_counts[:, None] * np.asarray(world.config.powers_mw)
        expected = (load - load.min()) / np.ptp(load)
        np.testing.assert_allclose(feature_table(world).values[:, 0, :, 4], expected)
    low, high = World(SimConfig(altitude_m=20.0)), World(SimConfig(altitude_m=120.0))
    assert np.all(low.tables.interference_mw > high.tables.interference_mw)


def test_a_world_without_ues_has_zero_interference_feature():
    values = feature_table(World(SimConfig(ue_layout="random", n_ues=0))).values
    assert np.all(values[..., 4] == 0.0)
    assert values[..., 3].max() == 1.0


@pytest.mark.parametrize("weights", [
    ["1", "0", "0", "0", "0"],  # numeric strings
    [1, 2, 3, 4, "5"],
    "abcde",
    [1j, 0, 0, 0, 0],  # complex
    [True, False, True, False, True],  # booleans
    [1e308] * 5,  # finite, but w . phi overflows
    [10 ** 400, 0, 0, 0, 0],  # an integer beyond float
    [[1, 2], [3]],  # ragged
    {"distance": 1.0},
    None,
])
def test_check_weights_refuses_what_is_not_five_real_numbers(weights):
    with pytest.raises(ValueError, match=r"weights = .* is invalid: expected 5 finite numbers"):
        check_weights(weights)


def test_check_weights_takes_real_numbers_of_any_numeric_type():
    from fractions import Fraction
    for weights in ([1, 2, 3, 4, 5], np.float32([1, 2, 3, 4, 5]), np.arange(5),
                    [Fraction(1), 2.0, np.int64(3), 4, np.float64(5)], [-1e300] * 5):
        w = check_weights(weights)
        assert w.dtype == np.float64 and w.shape == (5,)
        np.testing.assert_array_equal(w, np.asarray(weights, dtype=float))
