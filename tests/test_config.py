"""SimConfig: the paper's defaults, presets, and one ValueError per kind of bad value."""

import dataclasses

import numpy as np
import pytest

from uavirl_edu import CHANNELS, PRESETS, SimConfig


def test_defaults_are_the_papers_table_2():
    cfg = SimConfig()
    assert (cfg.n_cells, cfg.n_ues, cfg.altitude_m) == (25, 75, 50.0)
    assert cfg.powers_mw[0] == 50.0 and cfg.powers_mw[-1] == 200.0 and cfg.n_powers == 6
    assert (cfg.frequency_hz, cfg.noise_dbm, cfg.ue_power_mw, cfg.antenna_gain) == (
        2e9, -90.0, 2.0, 100.0)
    env = cfg.environment
    assert (env.c1, env.c2, env.eta_los_db, env.eta_nlos_db) == (12.076, 0.114, 1.6, 23.0)
    assert (cfg.source_cell, cfg.destination_cell, cfg.hop_limit) == (0, 24, 8)
    assert cfg.channel == "probabilistic" and set(CHANNELS) == {"probabilistic", "los"}


def test_presets_cover_al_hourani_environments():
    assert set(PRESETS) == {"suburban", "urban", "dense_urban", "high_rise_urban"}
    c1 = [PRESETS[name].c1 for name in ("suburban", "urban", "dense_urban", "high_rise_urban")]
    assert c1 == sorted(c1)  # more built-up environments block LoS more


def test_frozen_and_replace_validates():
    cfg = SimConfig()
    with pytest.raises(dataclasses.FrozenInstanceError):
        cfg.altitude_m = 10.0  # type: ignore[misc]
    assert cfg.replace(channel="los").channel == "los"
    assert cfg.replace(channel="los") != cfg
    with pytest.raises(ValueError, match="altitude_m = -1"):
        cfg.replace(altitude_m=-1.0)


def test_numpy_scalars_are_accepted_and_stored_as_python_numbers():
    cfg = SimConfig(n_ues=np.int64(75), altitude_m=np.float32(60.0),
                    powers_mw=np.array([50.0, 100.0]))
    assert type(cfg.n_ues) is int and type(cfg.altitude_m) is float
    assert cfg.powers_mw == (50.0, 100.0)
    assert SimConfig(n_ues=np.int64(75)) == SimConfig()


@pytest.mark.parametrize("changes, match", [
    ({"powers_mw": (50.0, -10.0)}, r"powers_mw = \(50.0, -10.0\).*> 0 mW"),
    ({"powers_mw": ()}, r"powers_mw = \(\).*non-empty"),
    ({"powers_mw": "50"}, r"powers_mw = '50'"),
    ({"powers_mw": (100.0, 50.0)}, r"powers_mw = \(100.0, 50.0\).*increasing"),
    ({"powers_mw": (50.0, 50.0)}, r"powers_mw = \(50.0, 50.0\).*distinct"),
    ({"destination_cell": 25}, r"destination_cell = 25.*0\.\.24"),
    ({"source_cell": -1}, r"source_cell = -1.*0\.\.24"),
    ({"source_cell": 24}, r"destination_cell = 24.*other than source_cell"),
    ({"altitude_m": 0.0}, r"altitude_m = 0.0.*> 0"),
    ({"altitude_m": -5.0}, r"altitude_m = -5.0.*> 0"),
    ({"altitude_m": float("inf")}, r"altitude_m = inf.*finite"),
    ({"altitude_m": True}, r"altitude_m = True"),
    ({"preset": "jungle"}, r"preset = 'jungle'.*dense_urban"),
    ({"channel": "nlos"}, r"channel = 'nlos'.*probabilistic"),
    ({"n_rows": 0}, r"n_rows = 0.*positive"),
    ({"n_rows": 2.5}, r"n_rows = 2.5.*integer"),
    ({"n_rows": 1, "n_cols": 1, "source_cell": 0, "destination_cell": 0}, r"n_rows = 1"),
    ({"hop_limit": 0}, r"hop_limit = 0.*positive"),
    ({"cell_radius_m": 0.0}, r"cell_radius_m = 0.0"),
    ({"frequency_hz": -2e9}, r"frequency_hz = -2000000000.0"),
    ({"noise_dbm": float("nan")}, r"noise_dbm = nan.*finite"),
    ({"n_resource_blocks": 0}, r"n_resource_blocks = 0.*positive"),
    ({"rbs_shared_per_ue": 5}, r"rbs_shared_per_ue = 5.*at most n_resource_blocks = 4"),
    ({"throughput_threshold_bps": -1.0}, r"throughput_threshold_bps = -1.0.*>= 0"),
    ({"n_ues": -3, "ue_layout": "random"}, r"n_ues = -3.*>= 0"),
    ({"ue_seed": -1}, r"ue_seed = -1.*>= 0"),
    ({"ue_layout": "grid"}, r"ue_layout = 'grid'.*random"),
    ({"n_ues": 10}, r"ue_layout = 'reference'.*n_ues = 75"),
    ({"n_rows": 3, "n_cols": 4, "destination_cell": 11}, r"ue_layout = 'reference'.*5x5"),
    ({"cell_radius_m": 20.0}, r"ue_layout = 'reference'.*radius"),
    ({"ue_mobility": 1}, r"ue_mobility = 1.*True or False"),
    ({"ue_step_m": -0.5}, r"ue_step_m = -0.5.*>= 0"),
    ({"feature_model": "deep"}, r"feature_model = 'deep'.*paper"),
])
def test_each_invalid_value_names_field_value_and_allowed(changes, match):
    with pytest.raises(ValueError, match=match):
        SimConfig(**changes)


def test_destination_off_a_non_default_grid():
    with pytest.raises(ValueError, match=r"destination_cell = 24.*0\.\.11 on a 3x4 grid"):
        SimConfig(n_rows=3, n_cols=4, ue_layout="random")
    cfg = SimConfig(n_rows=3, n_cols=4, destination_cell=11, ue_layout="random", n_ues=20)
    assert cfg.n_cells == 12
