"""channel.py: eq. (1)-(9) against known values and their monotonic behaviour."""

import numpy as np
import pytest

from uavirl_edu import PRESETS
from uavirl_edu.sim import channel

ELEVATIONS = np.linspace(0.0, 90.0, 181)
DISTANCES = np.linspace(1.0, 500.0, 200)


def test_dbm_conversions_round_trip_and_known_values():
    np.testing.assert_allclose(channel.dbm_to_mw([0.0, 10.0, -90.0, 3.0103]),
                               [1.0, 10.0, 1e-9, 2.0], rtol=1e-4)
    powers = np.array([1e-12, 2.0, 200.0])
    np.testing.assert_allclose(channel.dbm_to_mw(channel.mw_to_dbm(powers)), powers)
    assert channel.mw_to_dbm(1.0) == 0.0


def test_elevation_angle():
    np.testing.assert_allclose(channel.elevation_deg(50.0, [0.0, 50.0, 1e12]), [90.0, 45.0, 0.0],
                               atol=1e-6)


@pytest.mark.parametrize("name", sorted(PRESETS))
def test_los_probability_in_unit_interval_and_rising_with_elevation(name):
    env = PRESETS[name]
    p = channel.los_probability(ELEVATIONS, env.c1, env.c2)
    assert np.all((p >= 0.0) & (p <= 1.0))
    assert np.all(np.diff(p) >= 0)
    unsaturated = p[:-1] < 1.0 - 1e-9  # (suburban reaches 1 within float precision)
    assert np.all(np.diff(p)[unsaturated] > 0) and p[-1] > p[0] + 0.5
    # eq. (3) at theta = c1: 1 / (1 + c1)
    assert channel.los_probability(env.c1, env.c1, env.c2) == pytest.approx(1 / (1 + env.c1))


def test_los_probability_orders_environments():
    """At a mid elevation, LoS is likelier in a suburb than among high-rise buildings."""
    p = {name: float(channel.los_probability(30.0, e.c1, e.c2)) for name, e in PRESETS.items()}
    assert p["suburban"] > p["urban"] > p["dense_urban"] > p["high_rise_urban"]


def test_free_space_loss_known_value():
    # 20 log10(1000) + 20 log10(2e9) - 147.55 = 60 + 186.02 - 147.55
    assert channel.free_space_loss_db(1000.0, 2e9) == pytest.approx(98.4706, abs=1e-3)


def test_path_loss_rises_with_distance():
    env = PRESETS["dense_urban"]
    for loss in (channel.path_loss_los_db(DISTANCES, 2e9, env.eta_los_db),
                 channel.path_loss_nlos_db(DISTANCES, 2e9, env.eta_nlos_db)):
        assert np.all(np.diff(loss) > 0)
    for kind in ("probabilistic", "los"):
        total = channel.path_loss_db(50.0, DISTANCES, 2e9, env.c1, env.c2, env.eta_los_db,
                                     env.eta_nlos_db, kind)
        assert np.all(np.diff(total) > 0)


@pytest.mark.parametrize("name", sorted(PRESETS))
def test_probabilistic_loss_lies_between_los_and_nlos(name):
    env = PRESETS[name]
    height, horizontal = 50.0, DISTANCES
    distance = np.hypot(height, horizontal)
    los = channel.path_loss_los_db(distance, 2e9, env.eta_los_db)
    nlos = channel.path_loss_nlos_db(distance, 2e9, env.eta_nlos_db)
    mix = channel.path_loss_db(height, horizontal, 2e9, env.c1, env.c2, env.eta_los_db,
                               env.eta_nlos_db)
    assert np.all((los <= mix) & (mix <= nlos))
    p = channel.los_probability(channel.elevation_deg(height, horizontal), env.c1, env.c2)
    np.testing.assert_allclose(mix, p * los + (1 - p) * nlos)  # eq. (4)
    np.testing.assert_allclose(channel.path_loss_db(height, horizontal, 2e9, env.c1, env.c2,
                                                    env.eta_los_db, env.eta_nlos_db, "los"),
                               los)


def test_unknown_channel_rejected():
    with pytest.raises(ValueError, match="channel = 'nlos'"):
        channel.path_loss_db(50.0, 10.0, 2e9, 1.0, 1.0, 0.0, 0.0, "nlos")


def test_channel_gain_and_snr():
    assert channel.channel_gain(100.0, 100.0) == pytest.approx(1e-8)
    # 200 mW over 4 RBs, gain 1e-8, noise -90 dBm = 1e-9 mW: SNR 50 * 1e-8 / 1e-9 = 500
    assert channel.snr_per_rb(200.0, 1e-8, -90.0, 4) == pytest.approx(500.0)


def test_throughput_increases_with_power():
    powers = np.linspace(50.0, 200.0, 6)
    snr = channel.snr_per_rb(powers, 1e-8, -90.0, 4)
    rate = channel.throughput_bps(snr, 180e3, 4)
    assert np.all(np.diff(rate) > 0)
    assert rate[0] == pytest.approx(4 * 180e3 * np.log2(1 + snr[0]))  # eq. (6)


def test_interference_is_linear_in_power():
    powers = np.linspace(50.0, 200.0, 6)
    gains = np.array([[1e-8], [3e-9]])
    interference = channel.interference_per_ue_mw(powers, gains, 4, rbs_shared=2)
    np.testing.assert_allclose(interference, 2 * powers / 4 * gains)  # eq. (7)
    per_mw = interference / powers
    np.testing.assert_allclose(per_mw, np.broadcast_to(per_mw[:, :1], per_mw.shape))
    doubled = channel.interference_per_ue_mw(2 * powers, gains, 4, rbs_shared=2)
    np.testing.assert_allclose(doubled, 2 * interference)


def test_ue_sinr_rate_and_rate_loss():
    noise_mw = channel.dbm_to_mw(-90.0)
    interference = np.array([0.0, 1e-9, 1e-8, 1e-6])
    sinr = channel.ue_sinr(2.0, 1e-8, interference, -90.0)
    np.testing.assert_allclose(sinr, 2e-8 / (interference + noise_mw))  # eq. (8)
    assert np.all(np.diff(sinr) < 0)
    rate = channel.ue_rate_bps(sinr, 180e3)
    np.testing.assert_allclose(rate, 180e3 * np.log2(1 + sinr))  # eq. (9)
    loss = channel.ue_rate_loss_bps(2.0, 1e-8, interference, -90.0, 180e3)
    assert loss[0] == pytest.approx(0.0, abs=1e-9)
    assert np.all(np.diff(loss) > 0)
    np.testing.assert_allclose(loss, rate[0] - rate)
    assert np.all(loss < rate[0])  # a UE cannot lose more than its clean rate
