"""The checks every reader makes before it opens an input file."""

from __future__ import annotations

import os
import re
import stat
from pathlib import Path

from .._validation import memory_shortfall
from ..exceptions import RecordingError, RecordingLockedError

__all__ = ["CONVERT_OPTIONS", "check_memory", "command_line_text", "convert_hint", "input_file",
           "locked_error", "name_text", "option_text"]

#: Options of the readers that the command line gives to ``cmtool convert`` only (diagnose,
#: trend and report read a file without them), with the value each takes.
CONVERT_OPTIONS = {"fs": "VALUE", "variable": "NAME", "unit": "UNIT", "delimiter": "CHAR"}


def name_text(path: Path) -> str:
    r"""Return the name of ``path`` as valid text, for what a reader stores about its file.

    A name whose bytes are not UTF-8 reaches Python with lone surrogates
    (``surrogateescape``: byte 0xff is ``'\udcff'``), which no UTF-8 file can hold;
    the importers write the name into the recording (``processing``, the
    ``original_file`` metadata), so such a character is written escaped,
    ``\udcff``, as stderr and the JSON outputs show it. Other names are unchanged.

    Examples
    --------
    >>> print(name_text(Path("d/r\udcff.csv")), name_text(Path("d/ab.csv")))
    r\udcff.csv ab.csv
    """
    return path.name.encode("utf-8", "backslashreplace").decode("utf-8")


def option_text(command_line: str, keyword: str) -> str:
    """Name a reader's option both ways: as the command line gives it, then as the reader's.

    ``keyword`` is one word, ``name=value``; :func:`command_line_text` leaves it out, so
    that a command says its options only.

    Examples
    --------
    >>> print(option_text("--unit m/s^2", "unit='m/s^2'"))
    --unit m/s^2 (unit='m/s^2' to the reader)
    """
    return f"{command_line} ({keyword} to the reader)"


_KEYWORD_TEXT = re.compile(r" \(\w+=[^\s()]* to the reader\)")


def command_line_text(message: str) -> str:
    """Return ``message`` without the reader's keywords of :func:`option_text`.

    Examples
    --------
    >>> print(command_line_text("give --unit m/s^2 (unit='m/s^2' to the reader)."))
    give --unit m/s^2.
    """
    return _KEYWORD_TEXT.sub("", message)


def convert_hint(path: str | os.PathLike[str], options: list[str]) -> str:
    """Say how the command line reads ``path`` with the reader ``options``: convert it first.

    Examples
    --------
    >>> print(convert_hint("d/x.mat", ["fs"]))
    on the command line, convert it with 'cmtool convert x.mat --fs VALUE -o OUT.h5'
    """
    given = " ".join(f"--{o} {CONVERT_OPTIONS[o]}" for o in options)
    return (f"on the command line, convert it with 'cmtool convert {Path(path).name} {given} "
            "-o OUT.h5'")


def input_file(path: str | os.PathLike[str]) -> Path:
    """Return ``path`` as a Path if it is a regular file that can be read, else raise.

    A FIFO, socket or device is refused before anything reads from it: reading
    a FIFO with no writer would block forever.

    Raises
    ------
    RecordingError
        If the file is missing, a folder, not a regular file, or not readable;
        the message names the file and the reason.
    """
    if isinstance(path, str | os.PathLike) and os.fspath(path) == "":
        raise RecordingError("The recording path is empty; give a file name.")  # Path('') is '.'
    try:
        path = Path(path)
        st = path.stat()
    except FileNotFoundError:
        if path.is_symlink():  # named by the link: the caller gave that path
            raise RecordingError(f"{str(path)!r} is a dangling symbolic link (to "
                                 f"{os.readlink(path)!r}, which does not exist).") from None
        # '-' is standard input to many tools: say that it is taken as a file name
        stdin = " (a file name: recordings are read from files, not standard input)" \
            if path.name == "-" else ""
        raise RecordingError(f"No such file: {str(path)!r}{stdin}.") from None
    except (OSError, ValueError, TypeError) as exc:
        reason = getattr(exc, "strerror", None) or str(exc)
        raise RecordingError(f"Cannot read {str(path)!r}: {reason}.") from None
    if stat.S_ISDIR(st.st_mode):
        raise RecordingError(f"{str(path)!r} is a directory, not a recording.")
    if not stat.S_ISREG(st.st_mode):
        kind = ("a FIFO (named pipe)" if stat.S_ISFIFO(st.st_mode) else
                "a socket" if stat.S_ISSOCK(st.st_mode) else "a device")
        raise RecordingError(f"{str(path)!r} is {kind}, not a regular file; give a "
                             "recording file.")
    try:  # a regular file opens at once; this finds a missing read permission
        os.close(os.open(path, os.O_RDONLY))
    except OSError as exc:
        raise RecordingError(f"Cannot read {str(path)!r}: {exc.strerror}.") from None
    return path


def check_memory(need: float, what: str) -> None:
    """Refuse to read ``what`` whole when its ``need`` bytes exceed the memory bound.

    The bound is :func:`cmtool._validation.memory_shortfall`'s, that of an
    in-memory simulation; ``need`` counts every copy the reader holds at once. A
    file declares its sizes in a few bytes (an HDF5 dataset holding only its fill
    value, a zlib stream of zeros), so the check comes before anything is
    allocated. Where the OS does not say, only an infinite need is refused.

    Raises
    ------
    RecordingError
        If ``need`` exceeds the bound; the message starts with ``what``.
    """
    shortfall = memory_shortfall(need)
    if shortfall is not None:
        raise RecordingError(f"{what} cannot be read whole: it would take {shortfall}.")


def locked_error(path: Path, exc: BaseException) -> RecordingLockedError | None:
    """Return the error for a file HDF5 cannot lock (another process writes it), else None.

    HDF5 locks a file it opens; a writer holds the lock until it closes the
    file, and a reader is refused with "unable to lock file" (errno 11 on
    Linux): the file is busy, not damaged.
    """
    if isinstance(exc, OSError) and "unable to lock file" in str(exc).lower():
        return RecordingLockedError(
            f"{path.name} is locked by another process (being written?); try again once "
            "that process has closed it.")
    return None
