"""The one atomic-write helper: complete files only, usual permissions, no leftovers."""

import errno
import hashlib
import os
import shutil
import signal
import subprocess
import sys
import textwrap

import pytest

import cmtool._atomic as atomic
from cmtool._atomic import (
    atomic_output,
    check_output_path,
    part_files,
    remove_stale_parts,
    write_bytes_atomic,
    write_text_atomic,
)
from cmtool.exceptions import CmtoolError, InvalidParameterError


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def _dead_pid() -> int:
    proc = subprocess.Popen([sys.executable, "-c", "pass"])
    proc.wait()
    return proc.pid


def test_writes_the_bytes_and_leaves_only_the_target(tmp_path):
    out = write_bytes_atomic(tmp_path / "a.bin", b"\x00\x01data")
    assert out.read_bytes() == b"\x00\x01data"
    assert [p.name for p in tmp_path.iterdir()] == ["a.bin"]


def test_text_is_encoded(tmp_path):
    write_text_atomic(tmp_path / "t.txt", "ü€", encoding="utf-8")
    assert (tmp_path / "t.txt").read_bytes() == "ü€".encode()


@pytest.mark.parametrize("mask", [0o022, 0o027, 0o002])
def test_permissions_follow_the_umask_not_0600(tmp_path, mask):
    old = os.umask(mask)
    try:
        write_bytes_atomic(tmp_path / "a", b"x")
    finally:
        os.umask(old)
    assert (tmp_path / "a").stat().st_mode & 0o777 == 0o666 & ~mask


def test_the_temporary_file_is_hidden_beside_the_target_with_pid(tmp_path):
    target = tmp_path / "out.h5"
    with atomic_output(target) as tmp:
        assert tmp.parent == tmp_path
        assert tmp.exists()  # created empty, so truncating writers can use it
        assert tmp.name.startswith(f".out.h5.{os.getpid()}.")
        assert tmp.name.endswith(".part")
        assert part_files(target) == [tmp]
        assert not target.exists()
        assert tmp.stat().st_mode & 0o777 == 0o666 & ~_umask()
    assert target.exists() and not tmp.exists()


@pytest.mark.parametrize("error", [RuntimeError("boom"), KeyboardInterrupt(), SystemExit(3)])
def test_any_exception_removes_the_temporary_file(tmp_path, error):
    target = tmp_path / "out.bin"
    with pytest.raises(type(error)), atomic_output(target) as tmp:
        tmp.write_bytes(b"half")
        raise error
    assert list(tmp_path.iterdir()) == []


def test_a_failed_replacement_keeps_the_old_file(tmp_path):
    target = tmp_path / "out.bin"
    target.write_bytes(b"old")
    with pytest.raises(KeyboardInterrupt), atomic_output(target, overwrite=True) as tmp:
        tmp.write_bytes(b"new, but interrupted")
        raise KeyboardInterrupt
    assert target.read_bytes() == b"old"
    assert [p.name for p in tmp_path.iterdir()] == ["out.bin"]


def test_existing_file_needs_overwrite(tmp_path):
    target = tmp_path / "a.txt"
    target.write_text("keep")
    with pytest.raises(InvalidParameterError, match=r"exists; refusing to overwrite.*--overwrite"):
        write_text_atomic(target, "new")
    assert target.read_text() == "keep"
    write_text_atomic(target, "new", overwrite=True)
    assert target.read_text() == "new"


def test_a_file_appearing_during_the_write_is_not_replaced(tmp_path):
    target = tmp_path / "a.txt"
    with pytest.raises(InvalidParameterError, match="exists; refusing"), \
            atomic_output(target) as tmp:
        tmp.write_text("mine")
        target.write_text("someone else's")
    assert target.read_text() == "someone else's"
    assert [p.name for p in tmp_path.iterdir()] == ["a.txt"]


def test_without_hard_links_the_rename_still_refuses_an_existing_file(tmp_path, monkeypatch):
    def no_link(src, dst):
        raise OSError(1, "Operation not permitted")  # EPERM, as on file systems without links

    monkeypatch.setattr(atomic.os, "link", no_link)
    write_text_atomic(tmp_path / "a.txt", "one")
    assert (tmp_path / "a.txt").read_text() == "one"
    with pytest.raises(InvalidParameterError, match="exists; refusing"), \
            atomic_output(tmp_path / "b.txt") as tmp:
        tmp.write_text("two")
        (tmp_path / "b.txt").write_text("first")
    assert (tmp_path / "b.txt").read_text() == "first"


@pytest.mark.parametrize("overwrite", [False, True])
def test_an_existing_folder_is_refused_before_any_work(tmp_path, overwrite):
    (tmp_path / "d").mkdir()
    ran = []
    with pytest.raises(InvalidParameterError, match=r"^Output '.*d' is an existing folder"):
        with atomic_output(tmp_path / "d", overwrite=overwrite):
            ran.append(1)
    assert ran == []
    assert [p.name for p in tmp_path.iterdir()] == ["d"]


def test_a_missing_parent_folder_is_named(tmp_path):
    with pytest.raises(InvalidParameterError, match=r"Folder '.*nodir' of the output .* does "
                                                    "not exist"):
        write_bytes_atomic(tmp_path / "nodir" / "a.bin", b"")


def test_a_parent_that_is_a_file_is_named(tmp_path):
    (tmp_path / "f").write_text("")
    with pytest.raises(InvalidParameterError, match=r"'.*f' is not a folder"):
        check_output_path(tmp_path / "f" / "a.bin")


def test_errors_are_one_line_cmtool_errors(tmp_path):
    (tmp_path / "d").mkdir()
    for bad in (tmp_path / "d", tmp_path / "x" / "y"):
        with pytest.raises(CmtoolError) as info:
            check_output_path(bad)
        assert "\n" not in str(info.value)


@pytest.mark.skipif(os.geteuid() == 0, reason="root may write into a read-only folder")
def test_a_read_only_folder_is_a_one_line_error(tmp_path):
    folder = tmp_path / "ro"
    folder.mkdir()
    folder.chmod(0o500)
    try:
        with pytest.raises(InvalidParameterError, match=r"Cannot write .*: Permission denied"):
            write_bytes_atomic(folder / "a", b"x")
    finally:
        folder.chmod(0o700)


def test_an_os_error_while_writing_is_a_one_line_error(tmp_path):
    with pytest.raises(InvalidParameterError, match=r"^Cannot write '.*a\.bin': No space"):
        with atomic_output(tmp_path / "a.bin"):
            raise OSError(28, "No space left on device")
    assert list(tmp_path.iterdir()) == []


def test_file_and_folder_are_flushed(tmp_path, monkeypatch):
    synced = []
    real = os.fsync

    def record(fd):
        st = os.fstat(fd)
        synced.append((st.st_dev, st.st_ino))
        real(fd)

    monkeypatch.setattr(atomic.os, "fsync", record)
    target = write_bytes_atomic(tmp_path / "a.bin", b"x")
    file_id = (target.stat().st_dev, target.stat().st_ino)
    dir_id = (tmp_path.stat().st_dev, tmp_path.stat().st_ino)
    assert file_id in synced and dir_id in synced
    assert synced.index(file_id) < synced.index(dir_id)


def test_stale_parts_of_dead_processes_are_removed_on_the_next_write(tmp_path):
    target = tmp_path / "out.h5"
    dead = tmp_path / f".out.h5.{_dead_pid()}.0123456789ab.part"
    alive = tmp_path / f".out.h5.{os.getpid()}.ba9876543210.part"
    other_target = tmp_path / f".other.h5.{_dead_pid()}.0123456789ab.part"
    for p in (dead, alive, other_target):
        p.write_bytes(b"half a file")
    write_bytes_atomic(target, b"x")
    assert not dead.exists()
    assert alive.exists()  # its writer may still be at work
    assert other_target.exists()  # another target's business


def test_a_name_near_the_file_name_limit_is_written_and_its_stale_parts_found(tmp_path):
    # the temporary name added 27 bytes: a 240-byte name was "File name too long"
    target = tmp_path / ("b" * 236 + ".csv")
    atomic.check_output(target)
    write_bytes_atomic(target, b"x")
    assert target.read_bytes() == b"x" and list(tmp_path.iterdir()) == [target]
    digest = hashlib.sha256(target.name.encode()).hexdigest()
    dead = tmp_path / f".{digest}.{_dead_pid()}.00ff.part"
    dead.write_text("")
    assert remove_stale_parts(target) == [dead]


def test_remove_stale_parts_names_what_it_removed(tmp_path):
    target = tmp_path / "r.md"
    dead = tmp_path / f".r.md.{_dead_pid()}.00ff.part"
    dead.write_text("")
    assert remove_stale_parts(target) == [dead]
    assert remove_stale_parts(target) == []


def test_a_stale_part_that_cannot_be_removed_is_named(tmp_path, monkeypatch):
    target = tmp_path / "r.md"
    dead = tmp_path / f".r.md.{_dead_pid()}.00ff.part"
    dead.write_text("")
    real_unlink = type(dead).unlink

    def refuse(self, *args, **kwargs):
        if self == dead:
            raise PermissionError(13, "Permission denied")
        return real_unlink(self, *args, **kwargs)

    monkeypatch.setattr(type(dead), "unlink", refuse)
    with pytest.raises(InvalidParameterError, match=r"Cannot remove the stale temporary file "
                                                    r"'.*00ff\.part'.*Permission denied"):
        write_text_atomic(target, "x")
    assert not target.exists()


_WRITER = textwrap.dedent("""
    import sys, time
    from cmtool._atomic import atomic_output
    with atomic_output(sys.argv[1]) as tmp:
        tmp.write_bytes(b"x" * 1000)
        print("writing", flush=True)
        time.sleep(60)
""")


@pytest.mark.parametrize("sig", [signal.SIGKILL, signal.SIGINT])
def test_a_killed_writer_leaves_no_final_file(tmp_path, sig):
    target = tmp_path / "out.bin"
    proc = subprocess.Popen([sys.executable, "-c", _WRITER, str(target)],
                            stdout=subprocess.PIPE, stderr=subprocess.DEVNULL)
    try:
        assert proc.stdout.readline() == b"writing\n"
        proc.send_signal(sig)
        proc.wait(timeout=30)
    finally:
        proc.kill()
        proc.wait()
        proc.stdout.close()
    assert not target.exists()
    leftovers = part_files(target)
    if sig == signal.SIGINT:
        assert leftovers == []  # KeyboardInterrupt: cleaned up at once
    else:
        assert len(leftovers) == 1  # SIGKILL cannot be caught ...
        write_bytes_atomic(target, b"done")  # ... the next write cleans up
        assert part_files(target) == []
        assert target.read_bytes() == b"done"


def test_a_pipe_is_never_replaced_even_with_overwrite(tmp_path):
    fifo = tmp_path / "out.h5"
    os.mkfifo(fifo)
    with pytest.raises(InvalidParameterError, match="is a device, pipe or socket, not a file"):
        check_output_path(fifo, overwrite=True)
    assert fifo.is_fifo()


def test_check_output_asks_the_folder_for_a_new_file_and_leaves_nothing(tmp_path, monkeypatch):
    out = tmp_path / "a.csv"
    assert atomic.check_output(out) == out
    assert not list(tmp_path.iterdir())  # the probe file is removed
    real = os.open

    def deny(path, flags, *args, **kwargs):  # a read-only folder, even for root
        if flags & os.O_CREAT:
            raise PermissionError(13, "Permission denied")
        return real(path, flags, *args, **kwargs)

    monkeypatch.setattr(os, "open", deny)
    with pytest.raises(InvalidParameterError, match=r"Cannot write '.*a.csv': Permission denied"):
        atomic.check_output(out)


def test_an_empty_output_path_is_refused_as_empty_not_as_the_current_folder():
    with pytest.raises(InvalidParameterError, match=r"^The CSV path is empty; give a file"):
        atomic.check_output("", suffixes=(".csv",), what="CSV")
    with pytest.raises(InvalidParameterError, match=r"^The output path is empty; give a file"):
        check_output_path("")


def test_the_probe_refuses_a_folder_that_takes_a_file_but_not_its_renaming(tmp_path,
                                                                            monkeypatch):
    # an append-only folder takes a new file, so the probe passed; the write failed at its end
    def refuse(src, dst):
        raise PermissionError(errno.EPERM, "Operation not permitted")

    monkeypatch.setattr(os, "rename", refuse)
    with pytest.raises(InvalidParameterError, match=r"^Cannot write '.*a\.csv': its folder "
                                                    r"takes a new file but refuses to rename or "
                                                    r"remove it \(Operation not permitted\)"):
        atomic.check_output(tmp_path / "a.csv")
    assert not list(tmp_path.iterdir())  # where it can be removed, the probe file is
    monkeypatch.undo()
    assert atomic.check_output(tmp_path / "a.csv") == tmp_path / "a.csv"
    assert not list(tmp_path.iterdir())


@pytest.mark.skipif(shutil.which("chattr") is None or os.geteuid() != 0,
                    reason="needs chattr and root")
def test_an_append_only_folder_is_refused_by_the_probe(tmp_path):
    folder = tmp_path / "log"
    folder.mkdir()
    if subprocess.run(["chattr", "+a", str(folder)], capture_output=True).returncode != 0:
        pytest.skip("the file system has no append-only attribute")
    try:
        with pytest.raises(InvalidParameterError, match="is the folder append-only"):
            atomic.check_output(folder / "a.csv")
        assert not (folder / "a.csv").exists()
    finally:
        subprocess.run(["chattr", "-a", str(folder)], check=True)


def test_process_alive_is_a_public_helper_of_the_module():
    # the dataset's clean-up imported the private _atomic._process_alive
    assert "process_alive" in atomic.__all__
    assert atomic.process_alive(os.getpid())
    assert atomic.process_alive(0)  # not a pid a temporary name holds: keep its file
    child = subprocess.Popen([sys.executable, "-c", "pass"])
    child.wait()  # reaped: its pid is free
    assert not atomic.process_alive(child.pid)


def test_a_publish_guard_that_raises_publishes_nothing_and_leaves_no_part(tmp_path):
    import contextlib
    import threading

    @contextlib.contextmanager
    def stopped():
        raise InvalidParameterError("stopped")
        yield

    target = tmp_path / "a.bin"
    with atomic.publish_guard(stopped), pytest.raises(InvalidParameterError, match="stopped"):
        atomic.write_bytes_atomic(target, b"1")
    assert sorted(tmp_path.iterdir()) == []
    with atomic.publish_guard(stopped):  # the guard is this thread's alone
        worker = threading.Thread(target=atomic.write_bytes_atomic, args=(target, b"2"))
        worker.start()
        worker.join()
    assert target.read_bytes() == b"2"
    atomic.write_bytes_atomic(target, b"3", overwrite=True)  # outside the block: no guard
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.bin"]
