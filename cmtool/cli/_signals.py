"""SIGINT, SIGTERM and a closed stdout, handled the Unix way.

- SIGINT raises ``KeyboardInterrupt`` and SIGTERM raises :class:`Terminated`
  in the main thread, so every ``finally`` runs and a file being written is
  removed (``cmtool._atomic``); the exit codes are 130 and 143 (128 + the
  signal number), with one line on stderr and no traceback.
- A reader that goes away (``cmtool ... | head -1``) ends the command with
  exit code 141 (128 + SIGPIPE) and no message.

Python can drop an exception that a signal handler raises while a finaliser
or a C callback runs (h5py closes its objects in weakref callbacks): it
prints "Exception ignored" with a traceback and goes on. :func:`unix_signals`
hides that report and raises the exception again at the next opportunity.
"""

from __future__ import annotations

import _thread
import contextlib
import os
import signal
import sys
import threading
import time
from collections.abc import Iterator
from typing import Any

__all__ = ["EXIT_BROKEN_PIPE", "Terminated", "exit_code", "silence_stdout", "unix_signals"]

EXIT_BROKEN_PIPE = 128 + signal.SIGPIPE
# Delay before a dropped interrupt is raised again: the unraisable hook that starts
# the timer returns within microseconds, and a signal taken inside the hook would
# be dropped for good; a person pressing Ctrl-C does not notice 10 ms.
_AGAIN_AFTER_S = 0.01


class Terminated(BaseException):
    """SIGTERM arrived; like ``KeyboardInterrupt``, not an ``Exception``."""


def exit_code(signum: int) -> int:
    """Return the shell's exit code of a command ended by signal ``signum``."""
    return 128 + int(signum)


@contextlib.contextmanager
def unix_signals(*, exiting: bool = False) -> Iterator[list[int]]:
    """Turn SIGINT and SIGTERM into exceptions for the block; yield the signals received.

    Signals that the caller ignores (``nohup``, a background job) stay ignored.
    Outside the main thread, where Python cannot set handlers, nothing changes.
    With ``exiting`` (the process ends after the block), a block stopped by a
    signal leaves both ignored, not restored: a second Ctrl-C would otherwise
    raise again while the interpreter shuts down, with a traceback.
    """
    received: list[int] = []
    if threading.current_thread() is not threading.main_thread():
        yield received
        return

    again: list[int] = []  # signals raised once more (dropped in a finaliser, see hook)

    def on_signal(signum: int, frame: Any) -> None:
        if again:
            again.pop()
        elif received:
            # the run is already stopping: a second signal (a second Ctrl-C; `timeout` signals
            # the command and then its process group) would interrupt the clean-up, which
            # stops worker processes and removes partial files
            received.append(signum)
            return
        else:
            received.append(signum)
        raise KeyboardInterrupt if signum == signal.SIGINT else Terminated

    previous = {}
    for signum in (signal.SIGINT, signal.SIGTERM):
        if signal.getsignal(signum) is not signal.SIG_IGN:
            previous[signum] = signal.signal(signum, on_signal)
    old_hook = sys.unraisablehook
    lock = threading.Lock()
    active = [True]
    threads: list[threading.Thread] = []

    def interrupt_again(signum: int) -> None:
        time.sleep(_AGAIN_AFTER_S)  # the hook, which starts this thread, has returned by then
        with lock:
            if active[0]:
                again.append(signum)
                _thread.interrupt_main(signum)

    def hook(unraisable: Any) -> None:
        exc = unraisable.exc_value
        if isinstance(exc, KeyboardInterrupt | Terminated):
            # dropped inside a finaliser: raise it again in the main thread, quietly; from
            # another thread, since the handler would run inside this hook otherwise
            signum = signal.SIGINT if isinstance(exc, KeyboardInterrupt) else signal.SIGTERM
            thread = threading.Thread(target=interrupt_again, args=(signum,),
                                      name="cmtool-interrupt-again", daemon=True)
            threads.append(thread)
            thread.start()
            return
        old_hook(unraisable)

    sys.unraisablehook = hook
    try:
        yield received
    finally:
        with lock:
            active[0] = False
        for thread in threads:
            thread.join()
        sys.unraisablehook = old_hook
        for signum, handler in previous.items():
            signal.signal(signum, signal.SIG_IGN if exiting and received else handler)


def silence_stdout() -> None:
    """Point stdout at /dev/null, so that the final flush at exit does not fail again."""
    with contextlib.suppress(AttributeError, OSError, ValueError):
        fd = sys.stdout.fileno()
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, fd)
        os.close(devnull)
