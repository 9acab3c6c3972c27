"""Inputs that are not regular readable files are refused at once, by name."""

import os

import numpy as np
import pytest
import scipy.io

import cmtool.io._files as files
from cmtool import Channel, Recording, RecordingError
from cmtool.io import (
    detect_format,
    open_recording,
    read_csv,
    read_mat,
    read_recording,
    write_recording,
)

READERS = {
    "read_recording": lambda p: read_recording(p),
    "detect_format": detect_format,
    "open_recording": open_recording,
    "read_csv": lambda p: read_csv(p, fs=1.0),
    "read_mat": lambda p: read_mat(p, fs=1.0),
}


@pytest.mark.parametrize("reader", READERS)
def test_a_fifo_is_refused_without_blocking(tmp_path, reader, no_hang):
    fifo = tmp_path / "rec.h5"
    os.mkfifo(fifo)
    with pytest.raises(RecordingError, match=r"'.*rec\.h5' is a FIFO \(named pipe\), not a "
                                             "regular file"):
        READERS[reader](fifo)


@pytest.mark.parametrize("reader", READERS)
def test_a_character_device_is_refused(reader):
    with pytest.raises(RecordingError, match="'/dev/null' is a device, not a regular file"):
        READERS[reader]("/dev/null")


@pytest.mark.parametrize("reader", READERS)
def test_missing_and_folder(tmp_path, reader):
    with pytest.raises(RecordingError, match="No such file"):
        READERS[reader](tmp_path / "nope.h5")
    with pytest.raises(RecordingError, match="is a directory, not a recording"):
        READERS[reader](tmp_path)


@pytest.mark.parametrize("reader", READERS)
def test_permission_denied_is_said_as_such(tmp_path, reader, monkeypatch):
    # root reads any file, so the denial is simulated where the reader opens the file
    path = tmp_path / "r.h5"
    write_recording(Recording(data=np.ones((1, 10)), fs=10.0,
                              channels=[Channel(name="a", unit="g")]), path)
    real_open = os.open

    def deny(p, flags, *args):
        if os.fspath(p) == os.fspath(path):
            raise PermissionError(13, "Permission denied")
        return real_open(p, flags, *args)

    monkeypatch.setattr(files.os, "open", deny)
    with pytest.raises(RecordingError, match=r"Cannot read '.*r\.h5': Permission denied"):
        READERS[reader](path)


@pytest.mark.skipif(os.geteuid() == 0, reason="root reads files without read permission")
def test_a_file_without_read_permission(tmp_path):
    path = tmp_path / "r.mat"
    scipy.io.savemat(path, {"a": np.ones(10)})
    path.chmod(0o200)
    with pytest.raises(RecordingError, match="Permission denied"):
        read_recording(path, fs=1.0)


def test_a_file_locked_by_another_process_is_named_once(tmp_path, capsys):
    # a reader's message names the file (a command that reads one file prints it as is);
    # the batch commands print the file themselves and leave the reader's name out
    from cmtool.cli import main
    from cmtool.exceptions import RecordingLockedError

    from badfiles import held_open_for_writing, write_valid_h5

    path = write_valid_h5(tmp_path / "w.h5")
    message = ("w.h5 is locked by another process (being written?); try again once that "
               "process has closed it.")
    with held_open_for_writing(path):
        with pytest.raises(RecordingLockedError) as info:
            read_recording(path)
        assert str(info.value) == message
        assert main(["inspect", str(path)]) == 2
        assert capsys.readouterr().err == f"cmtool inspect: error: {message}\n"
