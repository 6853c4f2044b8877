"""learners.persistence: one signed, atomically written file layout for the policy learners."""

import numpy as np
import pytest
import torch

from uavirl_edu.learners import DQN, QLearningLFA
from uavirl_edu.learners.dqn_file import DQN_FILE
from uavirl_edu.learners.persistence import ModelFile
from uavirl_edu.learners.qlearning_file import QLEARNING_FILE
from uavirl_edu.loading import FileCheck, digest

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
