"""learners.persistence: one signed, atomically written file layout for the policy learners."""

import numpy as np
import pytest
import torch

from uavirl_edu.learners import DQN, QLearningLFA
from uavirl_edu.learners.dqn_file import DQN_FILE
from uavirl_edu.learners.persistence import ModelFile
from uavirl_edu.learners.qlearning_file import QLEARNING_FILE
from uavirl_edu._internal.loading import FileCheck, digest

W = np.array([-0.5, -0.5, 1.0, 0.0, -1.0])  # the weights of small_env (conftest.py)
LAYOUT = ModelFile(format="tests.Toy", version=3, what="Toy",
                   fields=("format", "version", "values", "sha256"))



def write_toy(path, values):
    fields = {"format": np.array(LAYOUT.format), "version": np.array(LAYOUT.version),
              "values": np.asarray(values, dtype=float)}
    return LAYOUT.write(path, fields, lambda handle, arrays: np.savez(handle, **arrays),
                        stored=np.array)


def read_toy(path):
    check = LAYOUT.checker(path)
    fields = check.npz()
    LAYOUT.check_header(check, check.text("format", fields["format"]),
                        check.integer("version", fields["version"]))
    check.members(fields, LAYOUT.fields)
    check.checksum(fields)
    return fields["values"]


def test_a_written_file_reads_back_signed(tmp_path):
    path = write_toy(tmp_path / "toy.npz", [1.0, 2.5])
    assert path == tmp_path / "toy.npz"
    np.testing.assert_array_equal(read_toy(path), [1.0, 2.5])
    with np.load(path) as data:
        assert str(data["sha256"]) == digest(dict(data))


def test_an_edited_field_fails_the_checksum_naming_the_file(tmp_path):
    path = write_toy(tmp_path / "toy.npz", [1.0, 2.5])
    with np.load(path) as data:
        fields = dict(data)
    np.savez(path, **{**fields, "values": np.array([1.0, 3.5])})
    with pytest.raises(ValueError, match="toy.npz' is not a valid Toy file: .*sha256"):
        read_toy(path)


def test_corrupted_bytes_are_a_value_error_naming_the_file(tmp_path):
    path = write_toy(tmp_path / "toy.npz", np.arange(100.0))
    data = bytearray(path.read_bytes())
    data[len(data) // 2] ^= 0xFF
    path.write_bytes(bytes(data))
    with pytest.raises(ValueError, match="toy.npz' is not a valid Toy file"):
        read_toy(path)


@pytest.mark.parametrize("fmt, version, message", [
    ("tests.Other", 3, r"field 'format' holds 'tests.Other': not a Toy file \(expected "
     r"'tests.Toy'\)"),
    ("tests.Toy", 2, r"field 'version' says format version 2, which is not supported: this "
     "version of uavirl_edu reads version 3"),
    (["tests.Toy"], 3, r"field 'format' holds \['tests.Toy'\]: not a Toy file"),
    ("tests.Toy", True, r"field 'version' says format version True"),
])
def test_the_header_names_what_is_wrong(fmt, version, message):
    with pytest.raises(ValueError, match=message):
        LAYOUT.check_header(FileCheck("x.npz", "Toy"), fmt, version)


def test_a_failed_write_leaves_the_old_file_and_no_temp_file(tmp_path):
    path = write_toy(tmp_path / "toy.npz", [1.0])
    before = path.read_bytes()

    def broken(handle, fields):
        handle.write(b"half a file")
        raise RuntimeError("disk full")

    with pytest.raises(RuntimeError, match="disk full"):
        LAYOUT.write(path, {"values": np.zeros(3)}, broken)
    assert path.read_bytes() == before
    assert sorted(p.name for p in tmp_path.iterdir()) == ["toy.npz"]


def test_both_learners_use_the_shared_layout(small_env, tmp_path):
    q = QLearningLFA(n_episodes=5, random_state=0).fit(small_env, W)
    dqn = DQN(n_episodes=3, learning_starts=1, random_state=0).fit(small_env, W)
    with np.load(q.save(tmp_path / "q.npz")) as data:
        assert set(data.files) == set(QLEARNING_FILE.fields)
        assert str(data["format"]) == QLEARNING_FILE.format
    payload = torch.load(dqn.save(tmp_path / "dqn.pt"), weights_only=True)
    assert list(payload) == list(DQN_FILE.fields)
    assert (payload["format"], payload["version"]) == (DQN_FILE.format, DQN_FILE.version)
    obs = small_env.tables.features.values.reshape(-1, 5)
    np.testing.assert_array_equal(QLearningLFA.load(tmp_path / "q.npz").q_values(obs),
                                  q.q_values(obs))
    np.testing.assert_array_equal(DQN.load(tmp_path / "dqn.pt").q_values(obs),
                                  dqn.q_values(obs))


# -- hostile files: refused before anything large is allocated -------------------------------
@pytest.fixture(scope="module")
def dqn_payload(small_env, tmp_path_factory):
    """The payload of a small fitted DQN's file (features: 5 inputs, 30 x 30, 36 actions)."""
    model = DQN(n_episodes=3, learning_starts=1, random_state=0).fit(small_env, W)
    return torch.load(model.save(tmp_path_factory.mktemp("dqn") / "dqn.pt"), weights_only=True)


def resigned(path, payload):
    """``payload`` with its checksum recomputed (anyone can: it has no key)."""
    from uavirl_edu.learners.dqn_file import _as_arrays
    return {**payload, "sha256": digest(_as_arrays(FileCheck(path, "DQN"), payload))}


def with_tensor(payload, name, value):
    if name in payload["state_dict"]:
        return {**payload, "state_dict": {**payload["state_dict"], name: value}}
    return {**payload, name: value}


@pytest.fixture
def no_layer_built(monkeypatch):
    """Fail the test if the loader builds any ``nn.Linear``."""
    built = []
    real = torch.nn.Linear

    def spy(fan_in, fan_out, *args, **kwargs):
        built.append((fan_in, fan_out))
        return real(fan_in, fan_out, *args, **kwargs)

    monkeypatch.setattr(torch.nn, "Linear", spy)
    yield built
    assert built == [], f"layers were built before the file was refused: {built}"


VIEWS = [  # a tensor that does not hold its own values: its view of a storage
    ("0.weight", lambda: torch.zeros(1).expand(4000, 4000), r"\(4000, 4000\) and "
     r"strides \(0, 0\) over a storage of 4 bytes at offset 0 \(64000000 bytes needed\)"),
    ("0.weight", lambda: torch.zeros(1).expand(30, 5), r"strides \(0, 0\) over a storage of 4 "
     "bytes"),
    ("0.weight", lambda: torch.zeros(30, 10)[:, ::2], r"\(30, 5\) and strides "
     r"\(10, 2\) over a storage of 1200 bytes"),
    ("0.bias", lambda: torch.zeros(31)[1:], r"over a storage of 124 bytes at offset 1 \(120 "
     "bytes needed\\)"),
    ("0.bias", lambda: torch.zeros(40)[:30], r"over a storage of 160 bytes at offset 0 \(120 "
     r"bytes needed\)"),
    ("episode_returns", lambda: torch.zeros(1, dtype=torch.float64).expand(3),
     r"strides \(0,\) over a storage of 8 bytes"),
]


@pytest.mark.parametrize("name, view, message", VIEWS)
def test_a_tensor_viewing_a_storage_is_refused_before_its_values_are_read(
        dqn_payload, tmp_path, no_layer_built, name, view, message):
    import tracemalloc
    path = tmp_path / "dqn.pt"
    torch.save(with_tensor(dqn_payload, name, view()), path)
    field = f"state_dict\\[{name}\\]" if name != "episode_returns" else name
    tracemalloc.start()
    try:
        with pytest.raises(ValueError, match=f"dqn.pt' is not a valid DQN file: field '{field}' "
                           f"has shape .*{message}.*: expected a contiguous tensor holding its "
                           "own values"):
            DQN.load(path)
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert peak < 50 * 2**20


def test_tensors_sharing_a_storage_are_refused(dqn_payload, tmp_path, no_layer_built):
    shared = torch.zeros(30)
    path = tmp_path / "dqn.pt"
    payload = with_tensor(with_tensor(dqn_payload, "0.bias", shared), "2.bias", shared)
    torch.save(payload, path)  # the file stores one storage for both
    with pytest.raises(ValueError, match=r"dqn.pt' is not a valid DQN file: field "
                       r"'state_dict\[2.bias\]' shares its storage with field "
                       r"'state_dict\[0.bias\]'"):
        DQN.load(path)


def test_hidden_sizes_beyond_the_stored_tensors_build_no_layer(dqn_payload, tmp_path,
                                                               no_layer_built):
    path = tmp_path / "dqn.pt"
    payload = with_tensor(with_tensor(dqn_payload, "0.weight", torch.zeros(6000, 5)),
                          "0.bias", torch.zeros(6000))  # the first layer as the sizes say
    payload = {**payload, "params": {**payload["params"], "hidden_sizes": (6000, 6000)}}
    torch.save(resigned(path, payload), path)
    with pytest.raises(ValueError, match=r"dqn.pt' is not a valid DQN file: field "
                       r"'state_dict\[2.weight\]' has shape \(30, 30\), expected "
                       r"\(6000, 6000\)"):
        DQN.load(path)


def test_a_markov_world_beyond_the_stored_tensors_builds_no_layer(dqn_payload, tmp_path,
                                                                  no_layer_built):
    path = tmp_path / "dqn.pt"
    payload = {**dqn_payload, "params": {**dqn_payload["params"], "observation": "markov"},
               "n_cells": 10**6}
    torch.save(resigned(path, payload), path)
    with pytest.raises(ValueError, match=r"dqn.pt' is not a valid DQN file: field "
                       r"'state_dict\[0.weight\]' has shape \(30, 5\), expected \(30, 1000006\)"):
        DQN.load(path)


def test_more_layers_than_tensors_are_refused_before_naming_them(dqn_payload, tmp_path,
                                                                 no_layer_built):
    path = tmp_path / "dqn.pt"
    payload = {**dqn_payload, "params": {**dqn_payload["params"], "hidden_sizes": (30,) * 10**5}}
    torch.save(resigned(path, payload), path)
    with pytest.raises(ValueError, match=r"dqn.pt' is not a valid DQN file: field 'state_dict' "
                       r"holds 6 tensors, fewer than the 100001 layers of hidden_sizes"):
        DQN.load(path)


def test_a_pickled_part_beyond_its_bound_is_refused_before_unpickling(dqn_payload, tmp_path,
                                                                      monkeypatch):
    from uavirl_edu.learners.dqn_file import MAX_PICKLE_BYTES
    path = tmp_path / "dqn.pt"
    torch.save({**dqn_payload, "padding": "x" * (MAX_PICKLE_BYTES + 1)}, path)
    monkeypatch.setattr(torch, "load", lambda *args, **kwargs: pytest.fail("unpickled"))
    with pytest.raises(ValueError, match=r"dqn.pt' is not a valid DQN file: its pickled part "
                       rf"\(data.pkl\) has \d+ bytes, more than the {MAX_PICKLE_BYTES} bytes"):
        DQN.load(path)


def nested(depth):
    value = []
    for _ in range(depth):
        value = [value]
    return value


def save_deep(path, payload):
    import sys
    limit = sys.getrecursionlimit()
    sys.setrecursionlimit(limit + 20_000)
    try:
        torch.save(payload, path)
    finally:
        sys.setrecursionlimit(limit)


@pytest.mark.parametrize("name, message", [
    ("format", r"field 'format' holds <a list nested too deeply to show>: not a DQN file"),
    ("n_cells", r"field 'n_cells' holds values nested too deeply to read"),
])
def test_a_field_nested_too_deeply_is_a_file_error(dqn_payload, tmp_path, name, message):
    from uavirl_edu._internal.loading import FileError
    path = tmp_path / "dqn.pt"
    save_deep(path, {**dqn_payload, name: nested(3000)})
    with pytest.raises(FileError, match=f"dqn.pt' is not a valid DQN file: {message}"):
        DQN.load(path)


@pytest.mark.parametrize("load", [DQN.load, QLearningLFA.load])
@pytest.mark.parametrize("path", [None, 123, b"model.pt"])
def test_a_path_that_is_not_a_path_is_a_value_error_naming_it(load, path):
    with pytest.raises(ValueError, match=r"path = .* is invalid: expected a file path \(a str "
                       r"or an os.PathLike\)"):
        load(path)
