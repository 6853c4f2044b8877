"""The model layer's interface: both models of each kind satisfy it, the look-up names what
is allowed, and a third model plugs in through the registration functions."""

from __future__ import annotations

import numpy as np
import pytest

from uavirl_edu import SimConfig, UAVEnv, World, feature_table
from uavirl_edu.sim import models
from uavirl_edu.sim import config as config_module
from uavirl_edu.sim.models import reference_code
from uavirl_edu.sim.models import FeatureModel, FeatureTable, RadioGeometry, RadioModel, RadioTables
from uavirl_edu.sim.models import reference_code as models_reference_code


class ToyRadio:
    """Throughput equal to the power, interference = neighbour UEs x power, gain 1 / d^2."""

    name = "toy"
    table_fields = {"throughput_bps": ("powers_mw",)}

    def link_gain(self, config: SimConfig, horizontal_m) -> np.ndarray:
        return 1.0 / (config.altitude_m ** 2 + np.asarray(horizontal_m, dtype=float) ** 2)

    def tables(self, geometry: RadioGeometry, config: SimConfig) -> RadioTables:
        powers = np.asarray(config.powers_mw)
        counts = geometry.neighbour_ue_counts()
        rate = np.broadcast_to(powers, (geometry.n_cells, powers.size)).copy()
        return RadioTables(serving_gain=geometry.serving_link_gain.copy(),
                           snr_db=np.zeros_like(rate), throughput_bps=rate,
                           interference_mw=counts[:, None] * powers[None, :],
                           rate_loss_bps=np.zeros_like(rate), neighbour_ue_counts=counts,
                           meets_threshold=np.ones_like(rate, dtype=bool))


class ToyFeatures:
    """Every feature is the throughput of the state's (cell, power), whatever the hop count."""

    name = "toy"
    expert_weights = (0.0, 0.0, 0.0, 0.0, 1.0)

    def table(self, config: SimConfig, hop_distance, radio: RadioTables) -> FeatureTable:
        per_state = np.repeat(radio.throughput_bps[:, :, None], 5, axis=2)
        values = np.repeat(per_state[:, None], config.hop_limit + 1, axis=1)
        return FeatureTable(values, ("a", "b", "c", "d", "e"), (0.0,) * 5, (1e3,) * 5)


@pytest.fixture
def toy_models(monkeypatch):
    """Register the toy models (and let SimConfig accept their name) for one test."""
    monkeypatch.setattr(models, "_RADIO_MODELS", dict(models._RADIO_MODELS))
    monkeypatch.setattr(models, "_FEATURE_MODELS", dict(models._FEATURE_MODELS))
    monkeypatch.setattr(config_module, "RADIO_MODELS", (*config_module.RADIO_MODELS, "toy"))
    monkeypatch.setattr(config_module, "FEATURE_MODELS", (*config_module.FEATURE_MODELS, "toy"))
    models.register_radio_model("toy", ToyRadio())
    models.register_feature_model("toy", ToyFeatures())


@pytest.mark.parametrize("name", config_module.RADIO_MODELS)
def test_every_radio_model_a_config_names_satisfies_the_interface(name):
    model = models.radio_model(name)
    assert isinstance(model, RadioModel)
    assert model.name == name
    assert set(model.table_fields) <= {"snr_db", "throughput_bps", "interference_mw",
                                       "rate_loss_bps"}


@pytest.mark.parametrize("name", config_module.FEATURE_MODELS)
def test_every_feature_model_a_config_names_satisfies_the_interface(name):
    model = models.feature_model(name)
    assert isinstance(model, FeatureModel)
    assert model.name == name


def test_the_look_up_knows_exactly_the_config_names():
    assert models.radio_model_names() == config_module.RADIO_MODELS
    assert models.feature_model_names() == config_module.FEATURE_MODELS


@pytest.mark.parametrize("look_up, parameter", [(models.radio_model, "radio_model"),
                                                (models.feature_model, "feature_model")])
@pytest.mark.parametrize("name", ["reference_code", "", 3, None])
def test_an_unknown_name_is_refused_naming_the_parameter_and_the_allowed_names(
        look_up, parameter, name):
    with pytest.raises(ValueError, match=rf"^{parameter} = {name!r} is invalid: expected one "
                                         r"of \['paper', 'reference-code'\]$"):
        look_up(name)


@pytest.mark.parametrize("radio, features", [("paper", "paper"),
                                             ("reference-code", "reference-code"),
                                             ("paper", "reference-code")])
def test_world_and_features_are_the_named_models_on_the_world_geometry(radio, features):
    cfg = SimConfig(radio_model=radio, feature_model=features, ue_layout="random", ue_seed=2)
    world = World(cfg)
    tables = models.radio_model(radio).tables(world.geometry, cfg)
    for field in RadioTables.__dataclass_fields__:
        np.testing.assert_array_equal(getattr(world.tables, field), getattr(tables, field))
    x = np.linspace(0.0, 40.0, 9)
    np.testing.assert_array_equal(world.link_gain_at(x),
                                  models.radio_model(radio).link_gain(cfg, x))
    expected = models.feature_model(features).table(cfg, world.hop_distance_to_destination,
                                                    world.tables)
    table = feature_table(world)
    np.testing.assert_array_equal(table.values, expected.values)
    assert (table.names, table.low, table.high) == (expected.names, expected.low, expected.high)


def test_a_third_model_plugs_in_through_the_registration(toy_models):
    assert isinstance(models.radio_model("toy"), ToyRadio)
    cfg = SimConfig(radio_model="toy", feature_model="toy")
    world = World(cfg)
    np.testing.assert_array_equal(world.tables.throughput_bps[3], cfg.powers_mw)
    np.testing.assert_array_equal(world.serving_link_gain,
                                  np.full(cfg.n_cells, 1.0 / cfg.altitude_m ** 2))
    env = UAVEnv(cfg)
    obs, _ = env.reset(seed=0)
    assert env.features.names == ("a", "b", "c", "d", "e")
    np.testing.assert_array_equal(obs, np.full(5, cfg.powers_mw[0]))


def test_a_non_finite_table_of_a_third_model_names_its_fields(toy_models, monkeypatch):
    class Broken(ToyRadio):
        def tables(self, geometry, config):
            t = super().tables(geometry, config)
            return RadioTables(**{**t.__dict__, "throughput_bps": t.throughput_bps * np.inf})
    models.register_radio_model("broken", Broken())
    monkeypatch.setattr(config_module, "RADIO_MODELS", (*config_module.RADIO_MODELS, "broken"))
    with pytest.raises(ValueError, match=r"powers_mw = .* World.tables.throughput_bps finite"):
        World(SimConfig(radio_model="broken"))


def test_registration_refuses_a_taken_name_and_an_object_that_is_no_model(toy_models):
    with pytest.raises(ValueError, match=r"name = 'paper' is invalid: expected a new "
                                         r"radio_model name, none of \['paper', "):
        models.register_radio_model("paper", ToyRadio())
    with pytest.raises(ValueError, match=r"name = 'toy' is invalid: .*feature_model name"):
        models.register_feature_model("toy", ToyFeatures())
    with pytest.raises(ValueError, match=r"model = .* is invalid: expected a RadioModel "
                                         r"\(name, table_fields, link_gain\(\), tables\(\)\)"):
        models.register_radio_model("other", ToyFeatures())
    with pytest.raises(ValueError, match=r"model = 3 is invalid: expected a FeatureModel"):
        models.register_feature_model("other", 3)
    assert "other" not in models.radio_model_names() + models.feature_model_names()


def test_reference_code_module_re_exports_the_models_module():
    for name in reference_code.__all__:
        assert getattr(reference_code, name) is getattr(models_reference_code, name)
    assert set(reference_code.__all__) == set(models_reference_code.__all__)
