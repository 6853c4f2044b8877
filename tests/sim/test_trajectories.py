"""Trajectory validation, rollouts, and safe .npz files of demonstrations."""

from __future__ import annotations

import zipfile

import numpy as np
import pytest

import uavirl_edu._internal.loading as files_module
import uavirl_edu.sim.trajectories as trajectories_module
from uavirl_edu import (OptimalExpert, Trajectory, UAVEnv, demonstrate, load_trajectories, rollout,
                        save_trajectories)
from uavirl_edu._internal.loading import MAX_FILE_BYTES
from uavirl_edu.sim.trajectories import TRAJECTORY_FORMAT_VERSION


@pytest.fixture(scope="module")
def demos(env, expert) -> list[Trajectory]:
    windy = demonstrate(env, expert, 5, np.random.default_rng(0), wind=0.3)
    bare = Trajectory(np.zeros((3, 5)), np.array([1, 2]), terminal=False)  # no infos
    return [*windy, bare]


def rewrite(path, **changes) -> None:
    """Rewrite a saved file with some arrays replaced (None: removed)."""
    with np.load(path, allow_pickle=False) as data:
        arrays = {name: data[name] for name in data.files}
    for name, value in changes.items():
        if value is None:
            arrays.pop(name)
        else:
            arrays[name] = value
    np.savez(path, **arrays)


# -- Trajectory ------------------------------------------------------------------------------
def test_trajectory_validates_itself():
    with pytest.raises(ValueError, match="one more row than acts, got 2 and 2"):
        Trajectory(np.zeros((2, 5)), np.array([0, 1]))
    with pytest.raises(ValueError, match="2-D array"):
        Trajectory(np.zeros(5), np.zeros(0))
    with pytest.raises(ValueError, match="finite"):
        Trajectory(np.full((2, 5), np.nan), np.array([0]))
    with pytest.raises(ValueError, match="acts >= 0"):
        Trajectory(np.zeros((2, 5)), np.array([-1]))
    with pytest.raises(ValueError, match="one entry per state"):
        Trajectory(np.zeros((2, 5)), np.array([0]), infos=({"cell": 0},))


def test_trajectory_equality_compares_arrays_not_infos():
    a = Trajectory(np.ones((2, 5)), np.array([3]), infos=({"cell": 0}, {"cell": 1}))
    b = Trajectory(np.ones((2, 5)), np.array([3]))
    assert a == b and a != Trajectory(np.ones((2, 5)), np.array([4]))
    assert a != Trajectory(np.ones((2, 5)), np.array([3]), terminal=True)
    with pytest.raises(TypeError):
        hash(a)


def test_rollout_records_every_state():
    env = UAVEnv()
    traj = rollout(env, OptimalExpert().fit(env))
    assert len(traj.infos) == len(traj) + 1 and traj.terminal
    assert traj.cells[0] == 0 and traj.cells[-1] == 24
    assert traj.metric("power_mw").shape == (len(traj) + 1,)


# -- save and load ---------------------------------------------------------------------------
def test_round_trip_keeps_arrays_infos_and_types(tmp_path, demos):
    path = save_trajectories(tmp_path / "demos.npz", demos)
    back = load_trajectories(path)
    assert back == demos
    for original, loaded in zip(demos, back):
        assert loaded.infos == original.infos
        for info in loaded.infos:
            assert isinstance(info["cell"], int) and isinstance(info["power_mw"], float)
    assert [p.name for p in tmp_path.iterdir()] == ["demos.npz"]  # no temp file left


def test_round_trip_of_an_empty_list(tmp_path):
    assert load_trajectories(save_trajectories(tmp_path / "none.npz", [])) == []


def test_files_hold_no_pickled_objects(tmp_path, demos):
    path = save_trajectories(tmp_path / "demos.npz", demos)
    with np.load(path, allow_pickle=False) as data:
        assert all(data[name].dtype != object for name in data.files)
        assert int(data["format_version"]) == TRAJECTORY_FORMAT_VERSION


def test_failed_write_leaves_the_old_file_untouched(tmp_path, demos, monkeypatch):
    path = save_trajectories(tmp_path / "demos.npz", demos[:1])
    before = path.read_bytes()
    real_write_array = np.lib.format.write_array
    calls = []

    def fail_midway(fp, array, *args, **kwargs):
        calls.append(1)
        if len(calls) == 3:  # two arrays written, then the disk "fills up"
            fp.write(b"partial")
            raise OSError("No space left on device")
        return real_write_array(fp, array, *args, **kwargs)

    monkeypatch.setattr(np.lib.format, "write_array", fail_midway)
    with pytest.raises(OSError, match="No space left"):
        save_trajectories(path, demos)
    assert path.read_bytes() == before
    calls.clear()
    with pytest.raises(OSError, match="No space left"):
        save_trajectories(tmp_path / "new.npz", demos)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["demos.npz"]  # nothing half-written


def test_missing_file(tmp_path):
    with pytest.raises(FileNotFoundError, match="nowhere.npz"):
        load_trajectories(tmp_path / "nowhere.npz")


def test_truncated_file(tmp_path, demos):
    path = save_trajectories(tmp_path / "demos.npz", demos)
    data = path.read_bytes()
    path.write_bytes(data[: len(data) // 2])
    with pytest.raises(ValueError, match="demos.npz.*truncated or corrupted"):
        load_trajectories(path)


def test_corrupted_file(tmp_path, demos):
    path = save_trajectories(tmp_path / "demos.npz", demos)
    data = bytearray(path.read_bytes())
    with zipfile.ZipFile(path) as archive:  # flip bytes inside the compressed obs array
        info = archive.getinfo("obs.npy")
    header = info.header_offset
    name_len, extra_len = (int.from_bytes(data[header + k:header + k + 2], "little")
                           for k in (26, 28))
    start = header + 30 + name_len + extra_len + info.compress_size // 2
    data[start:start + 4] = bytes(255 - b for b in data[start:start + 4])
    path.write_bytes(bytes(data))
    with pytest.raises(ValueError, match="demos.npz.*truncated or corrupted"):
        load_trajectories(path)


def test_not_a_zip_file(tmp_path):
    path = tmp_path / "text.npz"
    path.write_text("hello")
    with pytest.raises(ValueError, match="text.npz.*truncated or corrupted"):
        load_trajectories(path)


def test_wrong_version(tmp_path, demos):
    path = save_trajectories(tmp_path / "demos.npz", demos)
    rewrite(path, format_version=np.array(99))
    with pytest.raises(ValueError, match="demos.npz.*format version 99.*reads version 1"):
        load_trajectories(path)


def test_wrong_kind(tmp_path, demos):
    path = save_trajectories(tmp_path / "demos.npz", demos)
    rewrite(path, kind=np.array("something else"))
    with pytest.raises(ValueError, match="demos.npz.*kind"):
        load_trajectories(path)


@pytest.mark.parametrize("name", ["acts", "n_states", "info:cell"])
def test_missing_array(tmp_path, demos, name):
    path = save_trajectories(tmp_path / "demos.npz", demos)
    rewrite(path, **{name: None})
    with pytest.raises(ValueError, match=f"demos.npz.*missing arrays \\['{name}'\\]"):
        load_trajectories(path)


def test_inconsistent_sizes(tmp_path, demos):
    path = save_trajectories(tmp_path / "demos.npz", demos)
    rewrite(path, n_states=np.array([2, 2]))
    with pytest.raises(ValueError, match="demos.npz.*array sizes disagree"):
        load_trajectories(path)


def test_invalid_trajectory_inside(tmp_path):
    path = save_trajectories(tmp_path / "demos.npz",
                             [Trajectory(np.zeros((2, 5)), np.array([0]))])
    rewrite(path, acts=np.array([-3]))
    with pytest.raises(ValueError, match="demos.npz.*trajectory 0: expected acts >= 0"):
        load_trajectories(path)


def test_save_checks_its_input(tmp_path):
    good = Trajectory(np.zeros((2, 5)), np.array([0]))
    with pytest.raises(ValueError, match="trajs\\[1\\] = list is invalid"):
        save_trajectories(tmp_path / "x.npz", [good, []])
    with pytest.raises(ValueError, match="\\[4, 5\\] features"):
        save_trajectories(tmp_path / "x.npz", [good, Trajectory(np.zeros((2, 4)), np.array([0]))])
    mixed = Trajectory(np.zeros((2, 5)), np.array([0]), infos=({"cell": 0}, {"hops": 1}))
    with pytest.raises(ValueError, match=r"info keys \['hops'\].*same keys"):
        save_trajectories(tmp_path / "x.npz", [mixed])
    unknown = Trajectory(np.zeros((2, 5)), np.array([0]), infos=({"x": 1.0}, {"x": np.nan}))
    with pytest.raises(ValueError, match="info key 'x' holds nan.*finite"):
        save_trajectories(tmp_path / "x.npz", [unknown])
    text = Trajectory(np.zeros((2, 5)), np.array([0]), infos=({"note": "a"}, {"note": "b"}))
    with pytest.raises(ValueError, match="info key 'note' holds <U1 values"):
        save_trajectories(tmp_path / "x.npz", [text])
    assert not list(tmp_path.iterdir())


def test_module_exports():
    assert {"save_trajectories", "load_trajectories"} <= set(trajectories_module.__all__)


# -- crafted files ---------------------------------------------------------------------------
def test_a_directory_is_not_a_trajectories_file(tmp_path):
    with pytest.raises(IsADirectoryError, match=f"'{tmp_path}' is a directory, not a "
                       "trajectories file"):
        load_trajectories(tmp_path)


def test_saved_files_stay_below_the_size_bound(tmp_path, demos):
    path = save_trajectories(tmp_path / "demos.npz", demos)
    assert path.stat().st_size < MAX_FILE_BYTES


def test_a_header_declaring_more_rows_than_the_file_holds(tmp_path, demos):
    path = save_trajectories(tmp_path / "demos.npz", demos)
    with np.load(path, allow_pickle=False) as data:
        arrays = {name: data[name] for name in data.files}
    with zipfile.ZipFile(path, "w") as archive:  # obs.npy: a header of 10^12 rows, 80 bytes
        for name, array in arrays.items():
            with archive.open(f"{name}.npy", "w") as member:
                if name == "obs":
                    np.lib.format.write_array_header_1_0(member, {
                        "descr": "<f8", "fortran_order": False, "shape": (10**12, 5)})
                    member.write(bytes(80))
                else:
                    np.lib.format.write_array(member, array)
    with pytest.raises(ValueError, match=r"demos.npz.*field 'obs' declares shape "
                       r"\(1000000000000, 5\).*but its data has 80 bytes"):
        load_trajectories(path)


def test_members_declaring_more_than_the_size_bound(tmp_path, demos, monkeypatch):
    path = save_trajectories(tmp_path / "demos.npz", demos)
    size = path.stat().st_size  # compressed: the members hold more
    monkeypatch.setattr(files_module, "MAX_FILE_BYTES", size)
    with pytest.raises(ValueError, match=rf"demos.npz.*members declare \d+ bytes, more than "
                       rf"{size}"):
        load_trajectories(path)


def test_a_file_past_the_size_bound_is_refused_unread(tmp_path, demos, monkeypatch):
    path = save_trajectories(tmp_path / "demos.npz", demos)
    monkeypatch.setattr(files_module, "MAX_FILE_BYTES", 100)
    with pytest.raises(ValueError, match=r"demos.npz.*has \d+ bytes, more than the 100"):
        load_trajectories(path)


@pytest.mark.parametrize("name, value, message", [
    ("n_states", np.array(["4", "5"]), r"field 'n_states' has dtype <U1, expected integers"),
    ("n_states", np.array([4.0, 5.0]), r"field 'n_states' has dtype float64, expected integers"),
    ("n_states", np.array([[4]]), r"field 'n_states' has shape \(1, 1\), expected \(n,\)"),
    ("obs", np.full((2, 5), "a"), r"field 'obs' has dtype <U1, expected floating-point"),
    ("acts", np.array([1.5]), r"field 'acts' has dtype float64, expected integers"),
    ("acts", np.array([2**63], dtype=np.uint64), r"field 'acts' has dtype uint64"),
    ("terminal", np.array([1]), r"field 'terminal' has dtype int64, expected booleans"),
    ("has_infos", np.array(["yes"]), r"field 'has_infos' has dtype <U3, expected booleans"),
    ("info_keys", np.array([1, 2]), r"field 'info_keys' has dtype int64, expected text"),
    ("format_version", np.array("1"), r"field 'format_version' says format version 1, this"),
    ("format_version", np.array([1]), r"field 'format_version' says format version of shape"),
    ("kind", np.array(["uavirl_edu.trajectories"]), r"field 'kind' = 'an array of shape \(1,\)'"),
    ("obs", np.array([None, 1.0], dtype=object), r"field 'obs' holds Python objects.*refused"),
])
def test_a_field_of_the_wrong_dtype_or_shape(tmp_path, name, value, message):
    path = save_trajectories(tmp_path / "one.npz", [Trajectory(np.zeros((2, 5)), np.array([0]))])
    rewrite(path, **{name: value})
    with pytest.raises(ValueError, match=f"one.npz' is not a valid trajectories file: {message}"):
        load_trajectories(path)


def test_every_field_is_range_and_consistency_checked(tmp_path, demos):
    path = save_trajectories(tmp_path / "demos.npz", demos)
    with np.load(path, allow_pickle=False) as data:
        good = {name: data[name] for name in data.files}
    n_states = good["n_states"]
    nan_obs = good["obs"].copy()
    nan_obs[3, 1] = np.nan
    cases = [
        ({"n_states": np.concatenate([[0], n_states[1:]])},
         r"field 'n_states' holds 0 at \(0,\), expected values >= 1"),
        ({"n_states": np.full(n_states.size, 2**62)},
         r"field 'n_states' holds 4611686018427387904 states for one trajectory, but obs has "
         r"\d+ rows: the array sizes disagree"),
        ({"obs": nan_obs}, r"field 'obs' holds nan at \(3, 1\), expected finite numbers"),
        ({"obs": good["obs"][:-1]}, r"field 'obs' has shape .*: the array sizes disagree"),
        ({"terminal": good["terminal"][:-1]}, r"field 'terminal' has shape .*sizes disagree"),
        ({"info:cell": good["info:cell"][:-1]}, r"field 'info:cell' has shape .*sizes disagree"),
        ({"info:cell": good["info:cell"] + 0j}, r"field 'info:cell' has dtype complex128, "
         r"expected numbers"),
        ({"info:snr_db": np.full_like(good["info:snr_db"], np.inf)},
         r"field 'info:snr_db' holds inf at \(0,\), expected finite numbers"),
        ({"info_keys": good["info_keys"][::-1]}, r"field 'info_keys' = .* expected distinct "
         "keys in sorted order"),
        ({"extra": np.zeros(3)}, r"unexpected arrays \['extra'\]"),
    ]
    for changes, message in cases:
        np.savez(path, **{**good, **changes})
        with pytest.raises(ValueError, match=f"demos.npz' is not a valid trajectories file: "
                           f"{message}"):
            load_trajectories(path)
    np.savez(path, **good)
    assert load_trajectories(path) == demos  # the untouched arrays still load


def test_narrower_dtypes_that_cast_safely_load(tmp_path):
    original = [Trajectory(np.full((3, 5), 0.5), np.array([1, 35]), terminal=True)]
    path = save_trajectories(tmp_path / "one.npz", original)
    rewrite(path, obs=np.full((3, 5), 0.5, dtype=np.float32), acts=np.array([1, 35], np.uint8),
            n_states=np.array([3], np.int32))
    assert load_trajectories(path) == original


# -- hostile input ---------------------------------------------------------------------------
def test_actions_beyond_any_world_are_refused_naming_the_field(tmp_path):
    path = save_trajectories(tmp_path / "demos.npz",
                             [Trajectory(np.zeros((3, 5)), np.array([0, 1]))])
    rewrite(path, acts=np.array([1, 10**9]))
    with pytest.raises(ValueError, match=r"demos.npz' is not a valid trajectories file: field "
                       rf"'acts' holds 1000000000 at \(1,\), expected values <= "
                       rf"{trajectories_module.MAX_ACTIONS - 1}"):
        load_trajectories(path)


def test_max_actions_is_more_than_any_world_has():
    from uavirl_edu.sim.config import SimConfig

    n_powers = -(-trajectories_module.MAX_ACTIONS // 6)  # 6 * n_powers >= MAX_ACTIONS
    with pytest.raises(ValueError, match="expected tables of at most MAX_TABLE_BYTES"):
        SimConfig(n_rows=1, n_cols=2, hop_limit=1, n_ues=1, ue_layout="random", source_cell=0,
                  destination_cell=1, powers_mw=tuple(np.geomspace(1e-3, 1e3, n_powers)))


def test_n_actions_bounds_the_stored_actions(tmp_path):
    path = save_trajectories(tmp_path / "demos.npz",
                             [Trajectory(np.zeros((3, 5)), np.array([0, 35]))])
    assert load_trajectories(path, n_actions=36)[0].acts.tolist() == [0, 35]
    with pytest.raises(ValueError, match=r"demos.npz.*field 'acts' holds 35 at \(1,\), "
                       "expected values <= 29"):
        load_trajectories(path, n_actions=30)


@pytest.mark.parametrize("n_actions", [0, -6, True, 1.5, "36", 10**12])
def test_a_bad_n_actions_is_a_value_error_naming_it(tmp_path, n_actions):
    with pytest.raises(ValueError, match=r"n_actions = .* is invalid: expected None or an "
                       "integer in 1.."):
        load_trajectories(tmp_path / "nowhere.npz", n_actions=n_actions)


@pytest.mark.parametrize("path", [None, 123, 1.5, b"demos.npz", ["demos.npz"]])
def test_a_path_that_is_not_a_path_is_a_value_error_naming_it(path):
    with pytest.raises(ValueError, match=r"path = .* is invalid: expected a file path \(a str "
                       r"or an os.PathLike\)"):
        load_trajectories(path)
