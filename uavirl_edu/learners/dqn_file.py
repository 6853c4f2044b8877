"""The file of a trained DQN (Algorithm 3), written by ``torch.save`` and read back with
``torch.load(weights_only=True)``: the parameters, the network of Fig. 4 and the training
record, in the layout :data:`DQN_FILE`. :func:`save_dqn` and :func:`load_dqn` serve
``DQN.save`` and ``DQN.load``.
"""

from __future__ import annotations

import os
import zipfile
from pathlib import Path
from typing import Any

import numpy as np
import torch
from numpy.typing import NDArray
from torch import nn

from ..sim.env import N_MOVES
from ..sim.models import N_FEATURES
from .._internal.loading import FileCheck, check_params, plain_params, short_repr
from ..sim.observations import ObservationEncoding
from .persistence import Estimator, ModelFile

__all__ = ["DQN_FILE", "MAX_PICKLE_BYTES", "save_dqn", "load_dqn"]

DQN_FILE = ModelFile(
    format="uavirl_edu.DQN", version=3, what="DQN",
    fields=("format", "version", "params", "state_dict", "reward_weights", "episode_returns",
            "episode_losses", "n_gradient_steps", "best_episode", "n_cells", "hop_limit",
            "sha256"))
"""Format version 3: ``format``, ``version``, ``params`` (``observation`` among them),
``state_dict`` (the ``nn.Sequential``'s float32 tensors), ``reward_weights``,
``episode_returns``, ``episode_losses``, ``n_gradient_steps``, ``best_episode``, ``n_cells``
and ``hop_limit`` (the world of the observation encoding) and ``sha256``."""
_TENSOR_FIELDS = ("reward_weights", "episode_returns", "episode_losses")
MAX_PICKLE_BYTES = 1 << 20
"""Largest pickled part (``data.pkl``: everything but the tensors' values) a DQN file may
have (1 MiB); the fields it holds are numbers, texts, the parameters and the tensor names."""


def save_dqn(model: Any, path: str | os.PathLike) -> Path:
    """Write ``model``'s parameters and trained network with ``torch.save`` (atomically)."""
    state = {name: t.detach().clone() for name, t in model.q_network_.state_dict().items()}
    payload: dict[str, Any] = {
        "format": DQN_FILE.format, "version": DQN_FILE.version,
        "params": plain_params(model.get_params()),
        "state_dict": state,
        "reward_weights": torch.from_numpy(np.array(model.weights_, dtype=float)),
        "episode_returns": torch.from_numpy(np.array(model.episode_returns_, dtype=float)),
        "episode_losses": torch.from_numpy(np.array(model.episode_losses_, dtype=float)),
        "n_gradient_steps": int(model.n_gradient_steps_),
        "best_episode": int(model.best_episode_),
        "n_cells": int(model.observation_encoding_.n_cells),
        "hop_limit": int(model.observation_encoding_.hop_limit),
    }
    return DQN_FILE.write(path, payload, lambda handle, fields: torch.save(fields, handle),
                          as_read=lambda fields: _as_arrays(DQN_FILE.checker(path), fields))


def load_dqn(cls: type[Estimator], path: str | os.PathLike) -> Estimator:
    """Read a file written by :func:`save_dqn` with ``torch.load(weights_only=True)`` as a
    fitted ``cls``; every defect is a ``ValueError`` naming the file and the field.

    Nothing larger than the file is allocated: the pickled part is bounded
    (:data:`MAX_PICKLE_BYTES`) before it is unpickled, each tensor must hold its own values
    before any is read or hashed, and the network's sizes must match the stored tensors
    before any layer is built."""
    check = DQN_FILE.checker(path)
    check.existing_file()
    check.archive()
    _check_pickle_size(check)
    try:
        payload = torch.load(check.path, map_location="cpu", weights_only=True)
    except Exception as exc:  # a bad pickle opcode, a forbidden global, a bad record, ...
        raise check.error(f"it is not a readable DQN file, truncated or damaged ({exc})"
                          ) from exc
    if not isinstance(payload, dict):
        raise check.error(f"holds a {type(payload).__name__}: not a DQN file (expected a "
                          f"dict of format {DQN_FILE.format!r})")
    DQN_FILE.check_header(check, payload.get("format"), payload.get("version"))
    check.members(payload, DQN_FILE.fields, noun="fields")
    fields = _as_arrays(check, payload)
    check.checksum(fields)
    validate = cls._validate_params  # type: ignore[attr-defined]
    model = check_params(check, cls, payload["params"], validate)
    n_episodes = model.n_episodes
    encoding = ObservationEncoding(model.observation,
                                   check.integer("n_cells", payload["n_cells"], low=1),
                                   check.integer("hop_limit", payload["hop_limit"], low=1))
    net = _network(check, fields["state_dict"], model.hidden_sizes, encoding.size)
    model.weights_ = check.array("reward_weights", fields["reward_weights"], float,
                                 (N_FEATURES,))
    model.episode_returns_ = check.array("episode_returns", fields["episode_returns"],
                                         float, (n_episodes,))
    model.episode_losses_ = check.array("episode_losses", fields["episode_losses"], float,
                                        (n_episodes,), nan=True, low=0.0)
    model.n_gradient_steps_ = check.integer("n_gradient_steps", payload["n_gradient_steps"],
                                            low=0)
    model.best_episode_ = check.integer("best_episode", payload["best_episode"], low=0,
                                        high=n_episodes - 1)
    model.q_network_, model.observation_encoding_ = net, encoding
    return model


def _check_pickle_size(check: FileCheck) -> None:
    """The archive's pickled part (``data.pkl``) holds at most :data:`MAX_PICKLE_BYTES`
    (checked before it is unpickled)."""
    try:
        with zipfile.ZipFile(check.path) as archive:
            sizes = [member.file_size for member in archive.infolist()
                     if member.filename.rsplit("/", 1)[-1] == "data.pkl"]
    except (OSError, zipfile.BadZipFile) as error:
        raise check.corrupted(error) from error
    if sizes and max(sizes) > MAX_PICKLE_BYTES:
        raise check.error(f"its pickled part (data.pkl) has {max(sizes)} bytes, more than the "
                          f"{MAX_PICKLE_BYTES} bytes of the fields of a DQN file")


def _as_arrays(check: FileCheck, payload: dict[str, Any]) -> dict[str, Any]:
    """The payload with its tensors (``state_dict``'s and the arrays') as NumPy arrays;
    ValueError naming the field when one is not a tensor NumPy can hold, or does not hold
    its own values (see :func:`_tensor_array`)."""
    fields = dict(payload)
    state = payload.get("state_dict")
    if not (isinstance(state, dict) and state and all(isinstance(k, str) for k in state)):
        raise check.error(f"is a {type(state).__name__}, expected a non-empty dict of named "
                          "tensors", "state_dict")
    storages: dict[int, str] = {}
    fields["state_dict"] = {name: _tensor_array(check, f"state_dict[{name}]", value, storages)
                            for name, value in state.items()}
    for name in _TENSOR_FIELDS:
        fields[name] = _tensor_array(check, name, payload.get(name), storages)
    return fields


def _tensor_array(check: FileCheck, name: str, value: object,
                  storages: dict[int, str] | None = None) -> NDArray[Any]:
    """A plain CPU tensor's values as a NumPy array (sharing its memory).

    The tensor must hold its own values, checked before any is read: contiguous, from the
    start of a storage of exactly its size, and (with ``storages``, the address of each
    storage seen so far and the field holding it) sharing its storage with no other field.
    So no tensor has more values than the bytes the file stores (a view expanding one
    number to a large matrix is refused)."""
    if not isinstance(value, torch.Tensor):
        raise check.error(f"is a {type(value).__name__}, expected a tensor", name)
    if value.layout == torch.strided:
        _check_storage(check, name, value, storages)
    try:
        return value.detach().resolve_conj().resolve_neg().numpy()
    except (TypeError, RuntimeError) as error:  # bfloat16, sparse, quantized, meta, ...
        raise check.error(f"is a {value.dtype} {value.layout} tensor NumPy cannot hold "
                          f"({error})", name) from error


def _check_storage(check: FileCheck, name: str, value: torch.Tensor,
                   storages: dict[int, str] | None) -> None:
    """``value`` is contiguous and fills its own storage (see :func:`_tensor_array`)."""
    try:
        storage = value.untyped_storage()
        stored, address = storage.nbytes(), storage.data_ptr()
    except (RuntimeError, NotImplementedError) as error:  # a tensor without storage
        raise check.error(f"is a {value.dtype} tensor without readable storage ({error})",
                          name) from error
    needed = value.numel() * value.element_size()
    if not (value.is_contiguous() and value.storage_offset() == 0 and stored == needed):
        raise check.error(f"has shape {tuple(value.shape)} and strides {value.stride()} "
                          f"over a storage of {stored} bytes at offset "
                          f"{value.storage_offset()} ({needed} bytes needed): expected a "
                          "contiguous tensor holding its own values", name)
    if storages is not None and stored:
        if address in storages:
            raise check.error(f"shares its storage with field {storages[address]!r}: expected "
                              "every tensor to hold its own values", name)
        storages[address] = name


def _network(check: FileCheck, state: dict[str, NDArray[Any]],
             hidden_sizes: tuple[int, ...], n_inputs: int) -> nn.Sequential:
    """The ``nn.Sequential`` of Fig. 4 holding ``state``: Linear layers n_inputs (the size
    of the observation: 5 features, or the Markov observation) -> hidden_sizes -> n_actions
    (a positive multiple of 6) with ReLUs between, float32 finite tensors. Every tensor's
    shape is checked against the sizes before any layer is built, so the network is never
    larger than the tensors the file stores."""
    n_layers = len(hidden_sizes) + 1
    if n_layers > len(state):  # a weight and a bias per layer: before naming them
        raise check.error(f"holds {len(state)} tensors, fewer than the {n_layers} layers of "
                          f"hidden_sizes = {short_repr(hidden_sizes)} (expected a weight and a "
                          "bias per layer)", "state_dict")
    names = [f"{2 * layer}.{part}" for layer in range(n_layers) for part in ("weight", "bias")]
    check.members(state, names, noun="tensors", field="state_dict")
    out = state[names[-2]]
    n_actions = out.shape[0] if out.ndim == 2 else 0
    if not (n_actions and n_actions % N_MOVES == 0):
        raise check.error(f"has shape {out.shape}, expected (n_actions, {hidden_sizes[-1]}) "
                          f"with n_actions a positive multiple of {N_MOVES}",
                          f"state_dict[{names[-2]}]")
    sizes = (n_inputs, *hidden_sizes, n_actions)
    values: list[dict[str, NDArray[np.float32]]] = []
    for layer, (fan_in, fan_out) in enumerate(zip(sizes[:-1], sizes[1:])):  # before building
        values.append({part: check.array(f"state_dict[{2 * layer}.{part}]",
                                         state[f"{2 * layer}.{part}"], np.float32, shape)
                       for part, shape in (("weight", (fan_out, fan_in)),
                                           ("bias", (fan_out,)))})
    layers: list[nn.Module] = []
    for (fan_in, fan_out), stored in zip(zip(sizes[:-1], sizes[1:]), values):
        linear = nn.Linear(fan_in, fan_out)
        with torch.no_grad():
            for part, array in stored.items():
                getattr(linear, part).copy_(torch.from_numpy(array))
        layers += [linear, nn.ReLU()]
    return nn.Sequential(*layers[:-1]).eval()
