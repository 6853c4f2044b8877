"""The model layer: which radio model and which feature model the world computes with.

:class:`~uavirl_edu.sim.config.SimConfig` names its models by string (``radio_model``,
``feature_model``, one of ``RADIO_MODELS`` / ``FEATURE_MODELS``); :func:`radio_model` and
:func:`feature_model` turn the name into the model. Two implementations of each interface
stand side by side:

- ``"paper"`` (:mod:`.paper`): eqs. (1)-(9) and the features of section 3.1;
- ``"reference-code"`` (:mod:`.reference_code`): what the authors' public code computes.

Another model can be added with :func:`register_radio_model` / :func:`register_feature_model`
(a config selects it once its name is also among the config's ``RADIO_MODELS`` /
``FEATURE_MODELS``).
"""

from __future__ import annotations

from typing import TypeVar

from .base import (FEATURE_NAMES, N_FEATURES, FeatureModel, FeatureTable, NeighbourUEPairs,
                   RadioGeometry, RadioModel, RadioTables, check_finite)
from .paper import PaperFeatures, PaperRadio
from .reference_code import ReferenceCodeFeatures, ReferenceCodeRadio

__all__ = ["FEATURE_NAMES", "N_FEATURES", "RadioGeometry", "NeighbourUEPairs", "RadioTables",
           "FeatureTable", "RadioModel", "FeatureModel", "check_finite", "PaperRadio",
           "PaperFeatures", "ReferenceCodeRadio", "ReferenceCodeFeatures", "radio_model",
           "feature_model", "radio_model_names", "feature_model_names", "register_radio_model",
           "register_feature_model"]

_Model = TypeVar("_Model", RadioModel, FeatureModel)

_RADIO_MODELS: dict[str, RadioModel] = {m.name: m for m in (PaperRadio(), ReferenceCodeRadio())}
_FEATURE_MODELS: dict[str, FeatureModel] = {
    m.name: m for m in (PaperFeatures(), ReferenceCodeFeatures())}


def _look_up(parameter: str, name: str, registry: dict[str, _Model]) -> _Model:
    if not isinstance(name, str) or name not in registry:
        raise ValueError(f"{parameter} = {name!r} is invalid: expected one of {list(registry)}")
    return registry[name]


def _register(parameter: str, name: str, model: _Model, interface: type, members: str,
              registry: dict[str, _Model]) -> None:
    if not isinstance(name, str) or not name or name in registry:
        raise ValueError(f"name = {name!r} is invalid: expected a new {parameter} name, none "
                         f"of {list(registry)}")
    if not isinstance(model, interface):
        raise ValueError(f"model = {model!r} is invalid: expected a {interface.__name__} "
                         f"({members})")
    registry[name] = model


def radio_model(name: str) -> RadioModel:
    """The radio model called ``name`` (``SimConfig.radio_model``)."""
    return _look_up("radio_model", name, _RADIO_MODELS)


def feature_model(name: str) -> FeatureModel:
    """The feature model called ``name`` (``SimConfig.feature_model``)."""
    return _look_up("feature_model", name, _FEATURE_MODELS)


def radio_model_names() -> tuple[str, ...]:
    """The names :func:`radio_model` knows, in registration order."""
    return tuple(_RADIO_MODELS)


def feature_model_names() -> tuple[str, ...]:
    """The names :func:`feature_model` knows, in registration order."""
    return tuple(_FEATURE_MODELS)


def register_radio_model(name: str, model: RadioModel) -> None:
    """Make :func:`radio_model` return ``model`` for ``name`` (a name not yet taken)."""
    _register("radio_model", name, model, RadioModel,
              "name, table_fields, link_gain(), tables()", _RADIO_MODELS)


def register_feature_model(name: str, model: FeatureModel) -> None:
    """Make :func:`feature_model` return ``model`` for ``name`` (a name not yet taken)."""
    _register("feature_model", name, model, FeatureModel, "name, expert_weights, table()",
              _FEATURE_MODELS)
