"""Property-based checks of the error contracts (hypothesis, derandomized).

(a) Loading a corrupted file (truncated at a random byte, random bytes flipped, a field
replaced by a random value of a random dtype and shape) either gives back the original
content or raises a ValueError naming the file; no other exception escapes. A crafted file
(a field replaced where no checksum guards it, or with the checksum recomputed) may load as
other content only when that content is well-formed: it saves and loads back the same.
(b) ``UAVEnv.step`` after ``reset`` takes an integer action in range and rejects anything
else with a ValueError or TypeError naming the action.
(c) ``SimConfig(**kwargs)`` either builds a config whose ``UAVEnv`` tables are all finite,
or raises a ValueError or TypeError naming a field.
"""

from __future__ import annotations

import dataclasses
import math
import re
import resource
import signal
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import torch
from hypothesis import HealthCheck, Phase, given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

from uavirl_edu import (OptimalExpert, SimConfig, Trajectory, UAVEnv, demonstrate, fast_mode,
                        load_trajectories, save_trajectories)
from uavirl_edu.learners import DQN, QLearningLFA
from uavirl_edu._internal.loading import FileCheck, digest
from uavirl_edu.learners.dqn import _as_arrays

FAST = fast_mode()


def property_settings(examples: int) -> settings:
    """Derandomized settings (the same draws on every run, no example database), with
    ``examples`` draws, half of them in fast mode, which also skips shrinking."""
    return settings(
        max_examples=max(examples // 2, 4) if FAST else examples, deadline=None,
        derandomize=True, database=None, print_blob=False,
        phases=(Phase.explicit, Phase.generate) if FAST else tuple(Phase),
        suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large,
                               HealthCheck.function_scoped_fixture])


TINY = SimConfig(n_rows=2, n_cols=3, hop_limit=3, ue_layout="random", n_ues=12, ue_seed=9,
                 source_cell=0, destination_cell=5)
W_TINY = np.array([-0.5, -0.5, 1.0, 0.0, -1.0])


# -- (a) corrupted files ---------------------------------------------------------------------
def same_trajectories(a: list[Trajectory], b: Any) -> bool:
    return a == b and all(x.infos == y.infos for x, y in zip(a, b))


def same_qlearning(a: QLearningLFA, b: Any) -> bool:
    return a.get_params() == b.get_params() and all(
        np.array_equal(getattr(a, name), getattr(b, name))
        for name in ("theta_", "episode_returns_", "weights_", "basis_observations_"))


def same_dqn(a: DQN, b: Any) -> bool:
    x, y = a.q_network_.state_dict(), b.q_network_.state_dict()
    return (a.get_params() == b.get_params() and x.keys() == y.keys()
            and all(torch.equal(x[k], y[k]) for k in x)
            and np.array_equal(a.episode_losses_, b.episode_losses_, equal_nan=True)
            and all(np.array_equal(getattr(a, n), getattr(b, n))
                    for n in ("weights_", "episode_returns_"))
            and (a.n_gradient_steps_, a.best_episode_) == (b.n_gradient_steps_, b.best_episode_))


class Saved:
    """A valid file of one kind: the object saved, its file's bytes, and how to load, save
    and compare objects of that kind."""

    def __init__(self, name: str, original: Any, data: bytes, load: Callable[[Path], Any],
                 save: Callable[[Any, Path], Path], same: Callable[[Any, Any], bool],
                 suffix: str) -> None:
        self.name, self.original, self.data, self.suffix = name, original, data, suffix
        self.load, self.save, self.same = load, save, same

    def __repr__(self) -> str:
        return f"<valid {self.name} file, {len(self.data)} bytes>"


@pytest.fixture(scope="module")
def workdir(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return tmp_path_factory.mktemp("properties")


@pytest.fixture(scope="module")
def saved(workdir: Path) -> dict[str, Saved]:
    """One small valid file of each kind."""
    env = UAVEnv(TINY, weights=W_TINY)
    demos = demonstrate(env, OptimalExpert().fit(env), 3, np.random.default_rng(0), wind=0.3)
    demos.append(Trajectory(np.zeros((2, 5)), np.array([7])))  # one without infos
    kinds = {
        "trajectories": (demos, load_trajectories, lambda obj, path: save_trajectories(path, obj),
                         same_trajectories, ".npz"),
        "qlearning": (QLearningLFA(n_episodes=12, random_state=0).fit(env), QLearningLFA.load,
                      lambda obj, path: obj.save(path), same_qlearning, ".npz"),
        "dqn": (DQN(n_episodes=12, learning_starts=5, random_state=0).fit(env), DQN.load,
                lambda obj, path: obj.save(path), same_dqn, ".pt"),
    }
    files = {}
    for kind, (original, load, save, same, suffix) in kinds.items():
        data = save(original, workdir / f"valid{suffix}").read_bytes()
        files[kind] = Saved(kind, original, data, load, save, same, suffix)
    return files


KINDS = ["trajectories", "qlearning", "dqn"]


def load_same_or_value_error(file: Saved, path: Path, crafted: bool) -> None:
    """Load ``path``: a ValueError naming the file, or the original content; a ``crafted``
    file (a field replaced in a file without a checksum, or with its checksum recomputed)
    may also load as other content, which must then be well-formed: it saves and loads back
    the same."""
    try:
        loaded = file.load(path)
    except ValueError as error:
        assert str(path) in str(error), f"the error does not name the file: {error}"
        return
    if file.same(file.original, loaded):
        return
    assert crafted, "a damaged file loaded with other content"
    again = file.load(file.save(loaded, path.with_name(f"again{file.suffix}")))
    assert file.same(loaded, again), "a crafted file loaded as content that does not round-trip"


@pytest.mark.parametrize("kind", KINDS)
@property_settings(100)
@given(data=st.data())
def test_a_truncated_file_loads_the_same_or_raises_value_error(saved, workdir, kind, data):
    file = saved[kind]
    path = workdir / f"truncated{file.suffix}"
    path.write_bytes(file.data[:data.draw(st.integers(0, len(file.data) - 1), label="cut")])
    load_same_or_value_error(file, path, crafted=False)


@pytest.mark.parametrize("kind", KINDS)
@property_settings(150)
@given(data=st.data())
def test_a_file_with_flipped_bytes_loads_the_same_or_raises_value_error(saved, workdir, kind,
                                                                        data):
    file = saved[kind]
    damaged = bytearray(file.data)
    flips = data.draw(st.lists(st.tuples(st.integers(0, len(damaged) - 1),
                                         st.integers(1, 255)), min_size=1, max_size=8),
                      label="flips")
    for position, mask in flips:
        damaged[position] ^= mask
    path = workdir / f"flipped{file.suffix}"
    path.write_bytes(bytes(damaged))
    load_same_or_value_error(file, path, crafted=False)  # the zip's CRCs guard every byte


DTYPES = [np.bool_, np.int8, np.uint8, np.int32, np.int64, np.uint64, np.float16, np.float32,
          np.float64, np.complex128, np.dtype("<U3"), np.dtype("S3")]


def random_arrays(like: np.ndarray | None = None) -> st.SearchStrategy[np.ndarray]:
    """Arrays of a random dtype and shape (or, when ``like`` is given, also of its dtype
    and shape with random values), and object arrays (which ``np.savez`` pickles)."""
    any_array = st.sampled_from(DTYPES).flatmap(lambda dtype: hnp.arrays(
        dtype, hnp.array_shapes(min_dims=0, max_dims=3, min_side=0, max_side=4)))
    choices = [any_array, st.just(np.array([None, {"a": 1}], dtype=object))]
    if like is not None and like.dtype.kind in "biufcUS":
        choices.append(hnp.arrays(like.dtype, like.shape))
    return st.one_of(*choices)


def random_tensors(like: torch.Tensor | None = None) -> st.SearchStrategy[torch.Tensor]:
    return random_arrays(None if like is None else like.numpy()).filter(
        lambda a: a.dtype.kind in "biufc" and a.dtype != np.uint64).map(torch.from_numpy)


SCALARS = st.one_of(st.none(), st.booleans(), st.integers(-2**70, 2**70),
                    st.floats(allow_nan=True, allow_infinity=True), st.text(max_size=6))
PLAIN_VALUES = st.one_of(SCALARS, random_tensors(), st.lists(SCALARS, max_size=4),
                         st.tuples(SCALARS), st.dictionaries(st.text(max_size=6), SCALARS,
                                                             max_size=3))
"""Values a ``weights_only`` torch file can hold, tensors among them."""


def replace_npz(data: st.DataObject, source: bytes, path: Path, resign: bool) -> None:
    """Rewrite an ``.npz`` file with one array replaced by a random one (or removed), and
    its checksum (if any) recomputed when ``resign``."""
    path.write_bytes(source)
    with np.load(path, allow_pickle=False) as archive:
        arrays = {name: archive[name] for name in archive.files}
    name = data.draw(st.sampled_from(sorted(arrays)), label="field")
    if data.draw(st.integers(0, 9), label="remove") == 0:
        del arrays[name]
    else:
        arrays[name] = data.draw(random_arrays(arrays[name]), label="value")
    if resign and "sha256" in arrays and name != "sha256":
        arrays["sha256"] = np.array(digest(arrays))
    with open(path, "wb") as handle:  # (given a name, np.savez would append ".npz")
        np.savez(handle, **arrays)


def replace_payload(data: st.DataObject, source: bytes, path: Path, resign: bool) -> None:
    """Rewrite a torch file with one entry (of the payload, its params or its state_dict)
    replaced by a random value (or removed), and its checksum recomputed when ``resign``."""
    path.write_bytes(source)
    payload = torch.load(path, weights_only=True)
    where = data.draw(st.sampled_from(["payload", "params", "state_dict"]), label="where")
    target = payload if where == "payload" else payload[where]
    key = data.draw(st.sampled_from(sorted(target)), label="field")
    if data.draw(st.integers(0, 9), label="remove") == 0:
        del target[key]
    else:
        like = target[key] if isinstance(target[key], torch.Tensor) else None
        target[key] = data.draw(st.one_of(PLAIN_VALUES, random_tensors(like)), label="value")
    if resign and key != "sha256":
        try:
            payload["sha256"] = digest(_as_arrays(FileCheck(path, "DQN"), payload))
        except ValueError:
            pass  # not tensors where tensors belong: the loader rejects it before the checksum
    torch.save(payload, path)


@pytest.mark.parametrize("kind", KINDS)
@property_settings(200)
@given(data=st.data())
def test_a_file_with_a_field_replaced_loads_the_same_or_raises_value_error(saved, workdir,
                                                                          kind, data):
    file = saved[kind]
    resign = data.draw(st.booleans(), label="resign")
    path = workdir / f"replaced{file.suffix}"
    (replace_payload if kind == "dqn" else replace_npz)(data, file.data, path, resign)
    load_same_or_value_error(file, path, crafted=resign or kind == "trajectories")


# -- (b) actions -----------------------------------------------------------------------------
@pytest.fixture(scope="module")
def env() -> UAVEnv:
    return UAVEnv(TINY, weights=W_TINY)


INTEGER_DTYPES = [np.int8, np.int16, np.int32, np.int64, np.uint8, np.uint16, np.uint32,
                  np.uint64]
ACTIONS = st.one_of(
    st.integers(-3, 40), st.integers(-2**80, 2**80),
    st.sampled_from(INTEGER_DTYPES).flatmap(lambda t: hnp.from_dtype(np.dtype(t)).map(t)),
    st.booleans(), st.sampled_from([np.True_, np.False_]),
    st.floats(allow_nan=True, allow_infinity=True), st.floats(0, 35),
    hnp.from_dtype(np.dtype(np.float32)).map(np.float32), st.complex_numbers(max_magnitude=40),
    hnp.arrays(st.sampled_from([np.int64, np.float64, np.bool_]),
               hnp.array_shapes(min_dims=0, max_dims=2, max_side=3)),
    st.none(), st.text(max_size=4), st.sampled_from(["3", "0", b"1"]),
    st.lists(st.integers(0, 35), max_size=3), st.tuples(st.integers(0, 35)))


def is_action(value: object, n_actions: int) -> bool:
    """The contract: a Python or NumPy integer (not a bool) in 0..n_actions - 1."""
    return (isinstance(value, (int, np.integer)) and not isinstance(value, (bool, np.bool_))
            and 0 <= value < n_actions)


@property_settings(300)
@given(action=ACTIONS)
def test_step_takes_an_action_in_range_and_rejects_anything_else_naming_it(env, action):
    env.reset()
    before = env.state
    if is_action(action, env.action_space.n):
        obs, reward, terminated, truncated, info = env.step(action)
        assert env.observation_space.contains(obs) and math.isfinite(reward)
        assert type(terminated) is bool and type(truncated) is bool
        assert info["cell"] == env.state[0] and env.state[1] == 1
        return
    with pytest.raises((ValueError, TypeError), match="action"):
        env.step(action)
    assert env.state == before  # a rejected action changes nothing


# -- (c) configurations ----------------------------------------------------------------------
FIELDS = [f.name for f in dataclasses.fields(SimConfig)]
"""Every field of the dataclass, the derived ``n_cells`` (not an argument) included."""
FIELD_PATTERN = re.compile(r"\b(" + "|".join(FIELDS) + r")\b")
TEXTS = ["random", "reference", "los", "probabilistic", "urban", "suburban", "paper",
         "reference-code", "dense_urban", ""]
HUGE = [10**9, 10**12, 2**63, 10**30, -10**12, 1e300, -1e300, 1e-300, 5e-324, 1e308]
CONFIG_VALUES = st.one_of(
    st.booleans(), st.none(), st.integers(-3, 30), st.sampled_from(HUGE),
    st.floats(allow_nan=True, allow_infinity=True), st.sampled_from([math.nan, math.inf,
                                                                     -math.inf, 0.0, -0.0]),
    st.floats(0.1, 1e4), st.sampled_from(TEXTS), st.text(max_size=5),
    st.lists(st.one_of(st.floats(allow_nan=True, allow_infinity=True), st.integers(-5, 300)),
             max_size=4),
    st.lists(st.floats(1.0, 500.0), min_size=1, max_size=4).map(lambda v: tuple(sorted(v))),
    st.sampled_from([np.int64(3), np.float32(60.0), np.bool_(True), np.float64(np.nan)]),
    st.dictionaries(st.text(max_size=3), st.integers(), max_size=2))


class OutOfBudget(Exception):
    """Building a UAVEnv took more time or memory than a test allows."""


@contextmanager
def budget(seconds: int, extra_bytes: int = 3 << 30) -> Iterator[None]:
    """Run the block with at most ``seconds`` of wall time and ``extra_bytes`` more address
    space; past them it raises :class:`OutOfBudget` (or MemoryError) instead of taking the
    machine down."""
    def expire(signum: int, frame: object) -> None:
        raise OutOfBudget(f"more than {seconds} s")

    soft, hard = resource.getrlimit(resource.RLIMIT_AS)
    with open("/proc/self/statm") as statm:
        used = int(statm.read().split()[0]) * resource.getpagesize()
    limit = used + extra_bytes if hard == resource.RLIM_INFINITY else min(used + extra_bytes,
                                                                          hard)
    previous = signal.signal(signal.SIGALRM, expire)
    resource.setrlimit(resource.RLIMIT_AS, (limit, hard))
    signal.alarm(seconds)
    try:
        yield
    finally:
        signal.alarm(0)
        signal.signal(signal.SIGALRM, previous)
        resource.setrlimit(resource.RLIMIT_AS, (soft, hard))


def all_tables_finite(env: UAVEnv) -> bool:
    """Whether every numeric table of the environment (features, bounds, channel tables,
    rewards) is finite."""
    arrays = [env.features.values, np.asarray(env.features.low), np.asarray(env.features.high),
              env._reward_table, env.observation_space.low, env.observation_space.high]
    arrays += [value for value in vars(env.world.tables).values()
               if isinstance(value, np.ndarray)]
    return all(np.isfinite(np.asarray(a, dtype=float)).all() for a in arrays)


def check_config_contract(kwargs: dict[str, Any]) -> None:
    try:
        config = SimConfig(**kwargs)
    except (ValueError, TypeError) as error:
        assert FIELD_PATTERN.search(str(error)), f"the error names no field: {error!r}"
        return
    try:
        with budget(20):
            env = UAVEnv(config)
    except (OutOfBudget, MemoryError) as error:
        raise AssertionError(f"SimConfig(**{kwargs!r}) was accepted, but its UAVEnv takes "
                             f"{error or 'more memory than allowed'}") from error
    assert all_tables_finite(env), f"SimConfig(**{kwargs!r}) gives non-finite tables"


def base_configs() -> st.SearchStrategy[dict[str, Any]]:
    """The paper's world, or a random UE layout (so that the grid may change)."""
    return st.sampled_from([{}, {"ue_layout": "random"}])


@pytest.mark.parametrize("field", FIELDS)
@property_settings(40)
@given(data=st.data())
def test_a_config_field_of_any_value_is_valid_or_rejected_naming_a_field(field, data):
    kwargs = {**data.draw(base_configs(), label="base"),
              field: data.draw(CONFIG_VALUES, label=field)}
    check_config_contract(kwargs)


@property_settings(100)
@given(data=st.data())
def test_several_config_fields_are_valid_or_rejected_naming_a_field(data):
    names = data.draw(st.lists(st.sampled_from(FIELDS), min_size=2, max_size=4, unique=True),
                      label="fields")
    kwargs = {**data.draw(base_configs(), label="base"),
              **{name: data.draw(CONFIG_VALUES, label=name) for name in names}}
    check_config_contract(kwargs)
