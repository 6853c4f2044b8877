"""Property-based checks of the loaders' bounds (hypothesis, derandomized).

(a) A DQN file in which a tensor is replaced by a view of a storage (expanded, strided,
offset or a part of a larger storage) is refused naming that field, before any layer is
built, whatever the shape and the storage. (b) A trajectories file whose actions reach
:data:`~uavirl_edu.sim.trajectories.MAX_ACTIONS` (or the ``n_actions`` given) is refused naming
``acts``. (c) Every loader called with something that is not a path raises a ValueError
naming ``path``.
"""

from __future__ import annotations

import re
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import torch
from hypothesis import given
from hypothesis import strategies as st

from uavirl_edu import Trajectory, UAVEnv, load_trajectories, save_trajectories
from uavirl_edu.lab.experiment_file import load_results
from uavirl_edu.learners import DQN, QLearningLFA
from uavirl_edu.sim.trajectories import MAX_ACTIONS
from tests.test_properties import TINY, W_TINY, property_settings


@pytest.fixture(scope="module")
def workdir(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return tmp_path_factory.mktemp("loader_bounds")


@pytest.fixture(scope="module")
def payload(workdir: Path) -> dict[str, Any]:
    model = DQN(n_episodes=4, learning_starts=2, random_state=0).fit(UAVEnv(TINY, weights=W_TINY))
    return torch.load(model.save(workdir / "valid.pt"), weights_only=True)


@st.composite
def views(draw: st.DrawFn, dtype: torch.dtype, rows: int | None = None) -> torch.Tensor:
    """A 2-D tensor that is a view of a storage other than its own values: one number
    expanded, a strided slice, an offset slice or the start of a larger storage."""
    kind = draw(st.sampled_from(["expand", "stride", "offset", "prefix"]))
    rows = draw(st.integers(1, 64)) if rows is None else rows
    cols = draw(st.integers(2 if kind == "expand" and rows == 1 else 1, 64))
    if kind == "expand":
        return torch.zeros(1, dtype=dtype).expand(rows, cols)
    if kind == "stride":
        step = draw(st.integers(2, 4))
        return torch.zeros(rows, cols * step, dtype=dtype)[:, ::step]
    start = draw(st.integers(1, 8))
    base = torch.zeros(rows * cols + start, dtype=dtype)
    return (base[start:] if kind == "offset" else base[:rows * cols]).view(rows, cols)


@property_settings(60)
@given(data=st.data())
def test_a_tensor_viewing_a_storage_is_refused_naming_it_before_any_layer(payload, workdir,
                                                                         data):
    names = [*(f"state_dict[{name}]" for name in payload["state_dict"]), "episode_returns"]
    field = data.draw(st.sampled_from(names), label="field")
    if field == "episode_returns":
        crafted = {**payload, field: data.draw(views(torch.float64, rows=1), label="view")[0]}
    else:
        name = field[len("state_dict["):-1]
        view = data.draw(views(torch.float32), label="view")
        crafted = {**payload, "state_dict": {**payload["state_dict"], name: view}}
    path = workdir / "view.pt"
    torch.save(crafted, path)
    built: list[tuple[Any, ...]] = []
    real = torch.nn.Linear
    with pytest.MonkeyPatch.context() as patch:
        patch.setattr(torch.nn, "Linear", lambda *a, **k: built.append(a) or real(*a, **k))
        with pytest.raises(ValueError, match=f"{path.name}' is not a valid DQN file: field "
                           f"'{re.escape(field)}' has shape .*: expected a contiguous tensor "
                           "holding its own values"):
            DQN.load(path)
    assert built == []


@property_settings(40)
@given(action=st.integers(MAX_ACTIONS, np.iinfo(np.int64).max),
       n_actions=st.one_of(st.none(), st.integers(1, MAX_ACTIONS)))
def test_actions_beyond_the_bound_are_refused_naming_acts(workdir, action, n_actions):
    path = save_trajectories(workdir / "demos.npz",
                             [Trajectory(np.zeros((3, 5)), np.array([0, 0]))])
    with np.load(path) as stored:
        arrays = dict(stored)
    arrays["acts"] = np.array([0, action], dtype=np.int64)
    np.savez(path, **arrays)
    limit = MAX_ACTIONS if n_actions is None else n_actions
    with pytest.raises(ValueError, match=rf"demos.npz' is not a valid trajectories file: field "
                       rf"'acts' holds {action} at \(1,\), expected values <= {limit - 1}"):
        load_trajectories(path, n_actions=n_actions)


NOT_PATHS = st.one_of(st.integers(), st.floats(), st.binary(max_size=8), st.booleans(),
                      st.lists(st.text(max_size=4), max_size=2), st.dictionaries(
                          st.text(max_size=2), st.integers(), max_size=2), st.complex_numbers())
LOADERS = {"DQN.load": DQN.load, "QLearningLFA.load": QLearningLFA.load,
           "load_trajectories": load_trajectories, "load_results": load_results}


@pytest.mark.parametrize("loader", sorted(LOADERS))
@property_settings(30)
@given(path=NOT_PATHS)
def test_a_loader_given_no_path_raises_a_value_error_naming_path(loader, path):
    with pytest.raises(ValueError, match=r"^path = .* is invalid: expected .*a file path"):
        LOADERS[loader](path)
