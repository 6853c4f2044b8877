"""io: atomic files and folders, and SIGTERM turned into a clean exit."""

import errno
import os
import signal
import subprocess
import sys
import textwrap
import time

import pytest

from uavirl_edu._internal.atomic_files import atomic_folder, atomic_write, exit_on_sigterm


def test_atomic_folder_replaces_its_own_files_and_keeps_the_others(tmp_path):
    out = tmp_path / "figures"
    out.mkdir()
    (out / "results.json").write_text("old")
    (out / "app_screenshot.png").write_text("someone else's")
    (out / "notes").mkdir()
    (out / "notes" / "a.txt").write_text("kept too")
    with atomic_folder(out) as staging:
        # the temp folder is inside out: only out must be writable
        assert staging.parent == out and not any(staging.iterdir())
        (staging / "results.json").write_text("new")
        assert (out / "results.json").read_text() == "old"  # nothing changes until the end
    assert (out / "results.json").read_text() == "new"
    assert (out / "app_screenshot.png").read_text() == "someone else's"
    assert (out / "notes" / "a.txt").read_text() == "kept too"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["figures"]  # no temp folder left
    assert sorted(p.name for p in out.iterdir()) == ["app_screenshot.png", "notes",
                                                     "results.json"]


def test_atomic_folder_creates_a_new_folder(tmp_path):
    with atomic_folder(tmp_path / "a" / "b") as staging:
        (staging / "x").write_text("1")
    assert (tmp_path / "a" / "b" / "x").read_text() == "1"
    assert sorted(p.name for p in (tmp_path / "a").iterdir()) == ["b"]


@pytest.mark.parametrize("error", [KeyboardInterrupt(), SystemExit(143), RuntimeError("boom")])
def test_an_interrupted_atomic_folder_leaves_the_old_one_untouched(tmp_path, error):
    out = tmp_path / "figures"
    out.mkdir()
    (out / "results.json").write_text("old")
    with pytest.raises(type(error)):
        with atomic_folder(out) as staging:
            (staging / "results.json").write_text("half")
            raise error
    assert sorted(p.name for p in tmp_path.iterdir()) == ["figures"]
    assert sorted(p.name for p in out.iterdir()) == ["results.json"]
    assert (out / "results.json").read_text() == "old"


def test_atomic_folder_refuses_a_file(tmp_path):
    target = tmp_path / "file"
    target.write_text("x")
    with pytest.raises(ValueError, match="path = .*file.* is an existing file"):
        with atomic_folder(target):
            pass
    assert target.read_text() == "x"


def test_atomic_folder_merges_subfolders_file_by_file(tmp_path):
    out = tmp_path / "figures"
    (out / "runs").mkdir(parents=True)
    (out / "runs" / "old.json").write_text("kept")
    (out / "runs" / "same.json").write_text("old")
    with atomic_folder(out) as staging:
        (staging / "runs").mkdir()
        (staging / "runs" / "same.json").write_text("new")
        (staging / "runs" / "added.json").write_text("added")
    assert {p.name: p.read_text() for p in (out / "runs").iterdir()} == {
        "old.json": "kept", "same.json": "new", "added.json": "added"}
    assert sorted(p.name for p in out.iterdir()) == ["runs"]


def test_atomic_folder_writes_through_a_symlink(tmp_path):
    real = tmp_path / "real"
    real.mkdir()
    (real / "mine.txt").write_text("kept")
    link = tmp_path / "linkfig"
    link.symlink_to(real, target_is_directory=True)
    with atomic_folder(link) as staging:
        (staging / "results.json").write_text("new")
    assert link.is_symlink() and link.resolve() == real.resolve()
    assert sorted(p.name for p in real.iterdir()) == ["mine.txt", "results.json"]


def test_atomic_folder_takes_a_name_as_long_as_the_file_system_allows(tmp_path):
    out = tmp_path / ("f" * 250)  # the temp folder's name does not grow with it
    with atomic_folder(out) as staging:
        (staging / "x").write_text("1")
    assert (out / "x").read_text() == "1"


@pytest.mark.skipif(os.name != "posix" or os.geteuid() == 0,
                    reason="root writes into read-only folders")
def test_atomic_folder_needs_only_the_folder_itself_writable(tmp_path):
    parent = tmp_path / "locked"
    out = parent / "figures"
    out.mkdir(parents=True)
    parent.chmod(0o500)
    try:
        with atomic_folder(out) as staging:
            (staging / "x").write_text("1")
        assert (out / "x").read_text() == "1"
    finally:
        parent.chmod(0o700)


def test_a_racing_writer_loses_no_file(tmp_path):
    out = tmp_path / "figures"
    out.mkdir()
    (out / "before.txt").write_text("already there")
    with atomic_folder(out) as first:
        (first / "results.json").write_text("first")
        with atomic_folder(out) as second:  # a second writer, done while the first writes
            (second / "other.json").write_text("second")
        (out / "by_hand.txt").write_text("written meanwhile")
    assert {p.name: p.read_text() for p in out.iterdir()} == {
        "before.txt": "already there", "results.json": "first", "other.json": "second",
        "by_hand.txt": "written meanwhile"}


def test_a_failed_atomic_folder_removes_the_folders_it_made(tmp_path):
    with pytest.raises(OSError, match="No space"):
        with atomic_folder(tmp_path / "new" / "figures") as staging:
            (staging / "a.png").write_text("half")
            raise OSError(errno.ENOSPC, "No space left on device")
    assert list(tmp_path.iterdir()) == []


def test_a_failed_atomic_write_removes_the_folders_it_made(tmp_path):
    def disk_full(handle):
        handle.write(b"x")
        raise OSError(errno.ENOSPC, "No space left on device")
    with pytest.raises(OSError, match="No space"):
        atomic_write(tmp_path / "new" / "figures" / "demo_map.png", disk_full)
    assert list(tmp_path.iterdir()) == []
    existing = tmp_path / "existing"
    existing.mkdir()
    with pytest.raises(OSError, match="No space"):
        atomic_write(existing / "demo_map.png", disk_full)
    assert existing.is_dir() and list(existing.iterdir()) == []  # not made here: kept


def test_exit_on_sigterm_restores_the_default_action():
    assert signal.getsignal(signal.SIGTERM) is signal.SIG_DFL
    with exit_on_sigterm():
        assert signal.getsignal(signal.SIGTERM) is not signal.SIG_DFL
        with pytest.raises(SystemExit) as stop:
            os.kill(os.getpid(), signal.SIGTERM)
            time.sleep(5)  # the handler raises before this ends
        assert stop.value.code == 128 + signal.SIGTERM
    assert signal.getsignal(signal.SIGTERM) is signal.SIG_DFL


def test_sigterm_during_a_write_leaves_no_temp_file(tmp_path):
    # a real SIGTERM to a process that is halfway through an atomic write
    script = textwrap.dedent(f"""
        import sys, time
        from uavirl_edu._internal.atomic_files import atomic_write
        def slow(handle):
            handle.write(b"x" * 1_000_000)
            print("writing", flush=True)
            time.sleep(30)
        atomic_write({str(tmp_path / "big.bin")!r}, slow)
    """)
    process = subprocess.Popen([sys.executable, "-c", script], stdout=subprocess.PIPE, text=True)
    try:
        assert process.stdout.readline().strip() == "writing"
        process.send_signal(signal.SIGTERM)
        assert process.wait(timeout=20) == 128 + signal.SIGTERM
    finally:
        process.kill()
    assert list(tmp_path.iterdir()) == []  # neither the file nor its hidden temp file


def test_atomic_write_replaces_whole_files_only(tmp_path):
    target = tmp_path / "f.bin"
    atomic_write(target, lambda handle: handle.write(b"old"))

    def fails(handle):
        handle.write(b"new but")
        raise OSError("disk full")
    with pytest.raises(OSError, match="disk full"):
        atomic_write(target, fails)
    assert target.read_bytes() == b"old"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["f.bin"]


def test_interrupt_once_raises_at_the_first_ctrl_c_and_ignores_the_next():
    import subprocess
    import sys
    import textwrap

    code = textwrap.dedent("""
        import os, signal, time
        from uavirl_edu._internal.atomic_files import interrupt_once
        signal.signal(signal.SIGINT, signal.default_int_handler)  # whatever was inherited
        interrupt_once()
        try:
            os.kill(os.getpid(), signal.SIGINT)
            time.sleep(5)
        except KeyboardInterrupt:
            print("interrupted")
        os.kill(os.getpid(), signal.SIGINT)  # ignored: the exit goes on
        time.sleep(0.1)
        print("exited cleanly")
    """)
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          timeout=60)
    assert done.returncode == 0, done.stderr
    assert done.stdout.split() == ["interrupted", "exited", "cleanly"]
