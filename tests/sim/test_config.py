"""SimConfig: the paper's defaults, presets, and one ValueError per kind of bad value."""

import dataclasses
import re
import tracemalloc

import numpy as np
import pytest

from uavirl_edu import CHANNELS, MOVE_NAMES, PRESETS, SimConfig
from uavirl_edu.sim import config as config_module
from uavirl_edu.sim.config import MAX_TABLE_BYTES, PHYSICAL_RANGES
from uavirl_edu.sim.models import N_FEATURES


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


@pytest.mark.parametrize("name", ["preset", "channel", "ue_layout", "radio_model",
                                  "feature_model"])
@pytest.mark.parametrize("value", [["urban"], 3, None, {"paper": 1}])
def test_choice_fields_reject_non_strings_naming_field_value_and_choices(name, value):
    with pytest.raises(ValueError, match=rf"SimConfig\.{name} = .*string, one of \["):
        SimConfig(**{name: value})


@pytest.mark.parametrize("changes, match", [
    ({"frequency_hz": 1e-300}, r"frequency_hz = 1e-300.*\[1e\+06, 3e\+11\] Hz"),
    ({"frequency_hz": 1e15}, r"frequency_hz = 1000000000000000.0.*\[1e\+06, 3e\+11\] Hz"),
    ({"altitude_m": 1e308}, r"altitude_m = 1e\+308.*\[1, 20000\] m"),
    ({"altitude_m": 1e-300}, r"altitude_m = 1e-300.*\[1, 20000\] m"),
    ({"noise_dbm": 1e6}, r"noise_dbm = 1000000.0.*\[-200, 30\] dBm"),
    ({"noise_dbm": -1e6}, r"noise_dbm = -1000000.0.*\[-200, 30\] dBm"),
    ({"antenna_gain": 1e300}, r"antenna_gain = 1e\+300.*\[0.001, 1e\+06\]"),
    ({"cell_radius_m": 1e300, "ue_layout": "random"},
     r"cell_radius_m = 1e\+300.*\[1, 100000\] m"),
    ({"rb_bandwidth_hz": 1e300}, r"rb_bandwidth_hz = 1e\+300.*\[1, 1e\+09\] Hz"),
    ({"ue_power_mw": 1e300}, r"ue_power_mw = 1e\+300.*\[1e-06, 10000\] mW"),
    ({"powers_mw": (50.0, 1e300)}, r"powers_mw = \(50.0, 1e\+300\).*\[1e-06, 10000\] mW"),
    ({"powers_mw": (1e-300, 50.0)}, r"powers_mw = \(1e-300, 50.0\).*\[1e-06, 10000\] mW"),
    ({"n_resource_blocks": 10 ** 400}, r"n_resource_blocks = 1000.*\[1, 10000\] RBs"),
])
def test_physical_fields_outside_their_range_are_refused(changes, match):
    with pytest.raises(ValueError, match=match):
        SimConfig(**changes)


def test_every_physical_range_holds_the_defaults_and_the_model_presets():
    for cfg in (SimConfig(), SimConfig.from_model_preset("reference-code")):
        for name, allowed in PHYSICAL_RANGES.items():
            value = getattr(cfg, name)
            assert all(allowed.low <= v <= allowed.high
                       for v in (value if isinstance(value, tuple) else (value,))), name


@pytest.mark.parametrize("name", ["n_rows", "n_cols", "source_cell", "destination_cell",
                                  "hop_limit", "n_resource_blocks", "rbs_shared_per_ue",
                                  "n_ues", "ue_seed"])
@pytest.mark.parametrize("flag", [True, False, np.True_])
def test_booleans_are_not_counts_or_cells(name, flag):
    with pytest.raises(ValueError, match=rf"SimConfig\.{name} = {flag!r}.*integer"):
        SimConfig(**{name: flag})


@pytest.mark.parametrize("name", ["altitude_m", "frequency_hz", "noise_dbm", "rb_bandwidth_hz",
                                  "throughput_threshold_bps", "ue_power_mw", "ue_step_m"])
def test_booleans_are_not_rates_or_physical_values(name):
    with pytest.raises(ValueError, match=rf"SimConfig\.{name} = True is invalid"):
        SimConfig(**{name: True})


@pytest.mark.parametrize("powers", [(True, 80.0), (50.0, np.True_), np.array([True, False])])
def test_booleans_are_not_powers(powers):
    with pytest.raises(ValueError, match=r"SimConfig\.powers_mw = .* is invalid"):
        SimConfig(powers_mw=powers)


def test_oversized_worlds_are_refused_before_any_allocation_naming_the_fields():
    tracemalloc.start()
    with pytest.raises(ValueError) as caught:
        SimConfig(hop_limit=10 ** 9)
    peak = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    assert peak < 2 ** 20
    message = str(caught.value)
    for field in ("n_rows = 5", "n_cols = 5", "hop_limit = 1000000000", "powers_mw = (50.0",
                  "n_ues = 75", "MAX_TABLE_BYTES = 2.0 GiB"):
        assert field in message, field
    assert re.search(r"these need [\d.]+ (GiB|MiB)", message)
    with pytest.raises(ValueError, match=r"n_rows = 400, n_cols = 400.*need 3\.\d GiB"):
        SimConfig(n_rows=400, n_cols=400, destination_cell=1, ue_layout="random",
                  n_ues=3 * 400 * 400)
    big = SimConfig(n_rows=300, n_cols=300, destination_cell=1, ue_layout="random",
                    n_ues=3 * 300 * 300)
    assert big.table_bytes() <= MAX_TABLE_BYTES


def test_table_bytes_covers_the_per_state_tables_of_an_environment():
    from uavirl_edu import UAVEnv

    cfg = SimConfig(n_rows=6, n_cols=7, destination_cell=41, ue_layout="random", n_ues=120,
                    hop_limit=15)
    env = UAVEnv(cfg, weights=np.ones(5))
    n_states = np.prod(env.features.values.shape[:3])
    flat_transitions = n_states * env.tables.n_actions * 8  # the learners' int64 next_state
    built = (env.features.values.nbytes + env._reward_table.nbytes + flat_transitions
             + env.tables.next_cell.nbytes)
    assert built <= cfg.table_bytes() <= 2 * built
    assert cfg.replace(hop_limit=31).table_bytes() > 1.9 * cfg.table_bytes()


def test_table_estimate_uses_the_packages_feature_and_move_counts():
    assert config_module._N_FEATURES == N_FEATURES
    assert config_module._N_MOVES == len(MOVE_NAMES)
