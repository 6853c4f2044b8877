"""The "reference-code" preset: the authors' code's channel and features reproduce its numbers."""

import gymnasium as gym
import numpy as np
import pytest
from gymnasium import spaces
from gymnasium.utils.env_checker import check_env

from uavirl_edu import MODEL_PRESETS, ApprenticeshipLearning, SimConfig, UAVEnv, feature_expectation
from uavirl_edu.sim.models import reference_code as rc
from uavirl_edu.expert import OptimalExpert
from uavirl_edu.sim.policies import ScriptedPolicy
from uavirl_edu.sim.trajectories import fly_authors_demonstration

# Constants the authors' code typed into its config (Config_requirement), to check that ours,
# derived from the UE layout, are the same.
CODE_MAX_DISTANCE, CODE_MIN_UE_NEIGHBORS, CODE_MAX_UE_NEIGHBORS = 6, 4, 29
CODE_MIN_INTERFERENCE, CODE_MAX_INTERFERENCE = 0.5123281666343314, 14.621335028196711


@pytest.fixture(scope="module")
def env(code_env):
    """In this module, ``env`` is the authors' code's world (conftest's ``code_env``)."""
    return code_env


def test_demonstration_reproduces_the_stored_feature_expectation(env):
    demo = fly_authors_demonstration(env)
    assert demo.cells == list(rc.DEMO_CELLS) and demo.terminal
    assert [env.config.powers_mw[p] for p in demo.power_indices[1:]] == list(rc.DEMO_POWERS_MW)
    mu = feature_expectation([demo], gamma=rc.FEATURE_GAMMA, form="reached")
    np.testing.assert_allclose(mu, rc.DEMO_MU, rtol=0, atol=1e-5)


def test_feature_expectation_matches_a_hand_computation(env):
    """The five features written out from the issue's formulas, one UE at a time."""
    world = env.world
    ue_cells = world.ue_cells
    powers = env.config.powers_mw
    hops = world.hop_distance_to_destination
    counts = [int(sum(world.adjacency[c, u] for u in ue_cells)) for c in range(25)]

    def interference(cell, power):
        total = 0.0
        for (x, y), u_cell in zip(world.ue_positions_m, ue_cells):
            if world.adjacency[cell, u_cell]:
                cx, cy = world.grid.centres_m[cell]
                d = np.sqrt((x - cx) ** 2 + (y - cy) ** 2 + 50.0 ** 2)
                total += power * 2 * 100.0 ** 2 / d ** 4
        return total

    def rate(power):
        return np.log2(1 + power * 2 * 100.0 ** 2 / 50.0 ** 4)

    i_min = interference(int(np.argmin(counts)), powers[0])
    i_max = interference(int(np.argmax(counts)), powers[-1])
    mu = np.zeros(5)
    for t, (cell, power) in enumerate(zip(rc.DEMO_CELLS[1:], rc.DEMO_POWERS_MW)):
        phi = [(hops[cell] / 6) ** 2, 5.0 * (cell == 24), ((counts[cell] - 4) / 25) ** 2,
               (rate(power) / rate(200.0)) ** 2,
               ((interference(cell, power) - i_min) / (i_max - i_min)) ** 2]
        mu += 0.999 ** t * np.array(phi)
    np.testing.assert_allclose(feature_expectation([fly_authors_demonstration(env)], 0.999,
                                                   "reached"), mu,
                               rtol=1e-6)


def test_bounds_are_derived_and_equal_the_codes_constants(env):
    t = env.world.tables
    assert env.world.hop_distance_to_destination.max() == CODE_MAX_DISTANCE
    assert (t.neighbour_ue_counts.min(), t.neighbour_ue_counts.max()) == (
        CODE_MIN_UE_NEIGHBORS, CODE_MAX_UE_NEIGHBORS)
    i_min, i_max = rc.interference_bounds(t.neighbour_ue_counts, t.interference_mw)
    # the stored UE positions have 6 decimals, hence agreement to ~1e-9, not exactly
    np.testing.assert_allclose([i_min, i_max], [CODE_MIN_INTERFERENCE, CODE_MAX_INTERFERENCE],
                               rtol=1e-8)
    assert (i_min, i_max) == (t.interference_mw.min(), t.interference_mw.max())


def test_channel_and_throughput_known_values(env):
    assert rc.channel_gain(50.0) == pytest.approx(2 * 100**2 / 50**4) == pytest.approx(0.0032)
    t = env.world.tables
    np.testing.assert_allclose(t.throughput_bps, np.log2(1 + 0.0032 * np.array(
        env.config.powers_mw))[None, :].repeat(25, axis=0))
    assert np.all(t.meets_threshold) and np.all(t.rate_loss_bps == 0.0)
    per_mw = t.interference_mw / np.array(env.config.powers_mw)  # linear in power
    np.testing.assert_allclose(per_mw, np.repeat(per_mw[:, :1], 6, axis=1))


@pytest.mark.parametrize("powers", [rc.POWERS_MW, (50.0, 100.0, 150.0, 200.0),
                                    (50.0, 150.0, 175.0, 200.0)])
def test_power_sets_with_the_codes_ends_all_reproduce_mu(powers):
    """The stored mu fixes only the powers used (150, 200 mW) and the ends (50, 200 mW)."""
    env = UAVEnv(SimConfig.from_model_preset("reference-code", powers_mw=powers))
    mu = feature_expectation([fly_authors_demonstration(env)], rc.FEATURE_GAMMA, "reached")
    np.testing.assert_allclose(mu, rc.DEMO_MU, atol=1e-5)


def test_other_ends_do_not_reproduce_mu():
    env = UAVEnv(SimConfig.from_model_preset("reference-code",
                                             powers_mw=(80.0, 110.0, 150.0, 200.0)))
    mu = feature_expectation([fly_authors_demonstration(env)], rc.FEATURE_GAMMA, "reached")
    assert abs(mu[4] - rc.DEMO_MU[4]) > 1e-3


def test_demonstration_needs_150_mw_which_the_paper_default_lacks():
    with pytest.raises(ValueError, match="demo_powers_mw holds 150.0 mW"):
        rc.demonstration_actions(UAVEnv().world.grid.neighbour_table, SimConfig().powers_mw)
    with pytest.raises(ValueError, match="13 is not adjacent to 3"):
        rc.demonstration_actions(UAVEnv().world.grid.neighbour_table, rc.POWERS_MW,
                                 cells=(2, 3, 13), demo_powers_mw=(50.0, 50.0))
    with pytest.raises(ValueError, match="expected one per move, 2"):
        rc.demonstration_actions(UAVEnv().world.grid.neighbour_table, rc.POWERS_MW,
                                 cells=(2, 3, 4), demo_powers_mw=(50.0,))


def test_scripted_policy_rejects_hops_past_its_script():
    with pytest.raises(ValueError, match=r"info\['hops'\] = 2 is invalid"):
        ScriptedPolicy([0, 1]).act(np.zeros(5, np.float32), {"hops": 2})


def test_observation_space_comes_from_the_feature_table(env):
    assert env.observation_space == spaces.Box(np.zeros(5, np.float32),
                                               np.array([1, 5, 1, 1, 1], np.float32))
    assert env.feature_names == rc.FEATURE_NAMES
    assert UAVEnv().observation_space == spaces.Box(0.0, 1.0, (5,), dtype=np.float32)
    values = env.features.values
    assert np.all(values >= 0) and np.all(values <= np.array(rc.FEATURE_HIGH))
    assert values[..., 1].max() == rc.SUCCESS_VALUE
    check_env(env, skip_render_check=True)


def test_feature_model_and_radio_model_switch_independently():
    mixed = UAVEnv(SimConfig(feature_model="reference-code"))  # the code's features, our channel
    assert mixed.feature_names == rc.FEATURE_NAMES
    assert np.all(mixed.features.values <= np.array(rc.FEATURE_HIGH))
    code_radio = UAVEnv(SimConfig(radio_model="reference-code"))  # our features, their channel
    assert code_radio.observation_space == spaces.Box(0.0, 1.0, (5,), dtype=np.float32)
    assert code_radio.world.tables.throughput_bps.max() < 1.0  # bit/s/Hz, not Mbit/s


def test_model_presets_select_whole_models():
    assert SimConfig.from_model_preset("paper") == SimConfig()
    cfg = SimConfig.from_model_preset("reference-code", hop_limit=9)
    assert (cfg.radio_model, cfg.feature_model, cfg.powers_mw, cfg.hop_limit) == (
        "reference-code", "reference-code", rc.POWERS_MW, 9)
    assert set(MODEL_PRESETS) == {"paper", "reference-code"}
    made = gym.make("UAVIRL-ReferenceCode-v0")
    assert made.unwrapped.config == SimConfig.from_model_preset("reference-code")
    with pytest.raises(ValueError, match="model preset = 'dense_urban' is invalid"):
        SimConfig.from_model_preset("dense_urban")
    with pytest.raises(ValueError, match="SimConfig.radio_model = 'two-ray' is invalid"):
        SimConfig(radio_model="two-ray")
    with pytest.raises(ValueError, match="SimConfig.feature_model = 'x' is invalid"):
        SimConfig(feature_model="x")


def test_apprenticeship_learning_with_the_codes_discounts(env):
    """Algorithm 1 with mu discounted by 0.999 and an exact learner discounting by 0.9."""
    demo = fly_authors_demonstration(env)
    al = ApprenticeshipLearning(OptimalExpert(gamma=rc.TD_GAMMA), gamma=rc.FEATURE_GAMMA,
                                mu_form="reached",
                                max_iter=10, random_state=0, progress=False).fit([demo], env)
    np.testing.assert_allclose(al.mu_expert_, rc.DEMO_MU, atol=1e-5)
    assert al.converged_ and al.hyper_distances_[-1] < 0.1
    plan = al.policy_.plan()
    assert plan.reaches_destination
    again = ApprenticeshipLearning(OptimalExpert(gamma=rc.TD_GAMMA), gamma=rc.FEATURE_GAMMA,
                                mu_form="reached",
                                   max_iter=10, random_state=0, progress=False).fit([demo], env)
    np.testing.assert_array_equal(again.weights_, al.weights_)
