"""Command-line interface: ``cmtool SUBCOMMAND ...``.

Each subcommand lives in its own module of this package, which defines
``add_parser(subparsers, parents)`` and ``run(args) -> int``; the modules parse
arguments, call the public library API and print what it returns. Nothing in
the library imports this package.

Exit codes: 0 when the command ran; 2 for bad input (a one-line message on
stderr naming the problem, as argparse does for usage errors); the Unix codes
130 after Ctrl-C (SIGINT), 143 after SIGTERM and 141 when the reader of stdout
went away (``| head -1``), with no traceback and no file left under its final
name (see ``_signals``), buffered output and --help's too; output that cannot be
written otherwise (a full disk, stdout closed) is an error (2); a signal that comes
while the package loads is held until :func:`main` starts
(``cmtool._defer_signals_while_loading``).
"""

from __future__ import annotations

import argparse
import errno
import importlib
import logging
import os
import re
import signal
import sys
from collections.abc import Sequence
from typing import Any

from .. import __version__
from ..exceptions import CmtoolError
from ._signals import EXIT_BROKEN_PIPE, Terminated, exit_code, silence_stdout, unix_signals

__all__ = ["main"]

# Subcommand name -> module in this package (imported lazily: start-up stays fast).
_COMMANDS = {
    "inspect": "inspect_cmd",
    "frequencies": "frequencies_cmd",
    "convert": "convert_cmd",
    "simulate": "simulate_cmd",
    "diagnose": "diagnose_cmd",
    "dataset": "dataset_cmd",
    "reproduce": "reproduce_cmd",
    "trend": "trend_cmd", "report": "report_cmd",
}


class _Parser(argparse.ArgumentParser):
    """An ArgumentParser whose usage errors are one line with exit code 2.

    A value such as ``-6.25e2``, ``-1E3`` or ``-inf`` is a (negative) number,
    never an option: argparse's own pattern knows only ``-625`` and ``-6.25``.
    """

    _NEGATIVE_NUMBER = re.compile(
        r"^-(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?$|^-(inf|infinity|nan)$", re.IGNORECASE)

    def __init__(self, *args: object, **kwargs: object) -> None:
        super().__init__(*args, **kwargs)  # type: ignore[arg-type]
        self._negative_number_matcher = self._NEGATIVE_NUMBER

    def parse_known_args(self, args: Any = None, namespace: Any = None) -> Any:
        # kept for error(): a file named '-x.h5' is taken for an option
        self._given = list(sys.argv[1:] if args is None else args)
        return super().parse_known_args(args, namespace)

    def error(self, message: str) -> None:
        from ..recording import one_line  # not at start-up: it loads numpy

        self.exit(2, one_line(f"{self.prog}: error: {message}{self._dash_hint(message)}")
                  + "\n")

    def _dash_hint(self, message: str) -> str:
        """Say how to give a file or value starting with '-' that was taken for an option.

        argparse said only "the following arguments are required: file" of
        ``cmtool inspect -x.h5``, and "argument -o/--output: expected one argument" of
        ``-o -x.h5``.
        """
        given = getattr(self, "_given", [])
        given = given[:given.index("--")] if "--" in given else given
        expected = re.fullmatch(r"argument (\S+): expected one argument", message)
        if expected:  # -o -x.h5: the value was read as an option
            names = expected.group(1).split("/")
            for option, value in zip(given, given[1:], strict=False):
                if option in names and self._read_as_option(value):
                    return (f"; {value!r} was read as an option: give a value that starts "
                            f"with '-' as {max(names, key=len)}={value}")
            return ""
        if not message.startswith(("the following arguments are required",
                                   "unrecognized arguments")):
            return ""
        for token in given:
            if self._read_as_option(token) and os.path.lexists(token):
                return (f"; {token!r} was read as an option: give a file whose name starts "
                        f"with '-' as ./{token}, or after a '--' that ends the options")
        return ""

    def _read_as_option(self, token: str) -> bool:
        """Whether argparse took ``token`` for an option that this parser does not have."""
        return (token.startswith("-") and token != "-"
                and token.split("=", 1)[0] not in self._option_string_actions
                and not self._NEGATIVE_NUMBER.match(token))

    def _print_message(self, message: str, file: Any = None) -> None:
        # argparse drops a failed write: --help and --version exited 0 having shown nothing
        # (stdout closed, a full disk, the reader gone); a failed write to stderr is dropped
        if not message or file is not sys.stdout:
            super()._print_message(message, file)
            return
        try:
            file.write(message)
        except BrokenPipeError:
            raise  # exit 141, as for every command
        except OSError as exc:
            self.exit(2, _stdout_error(self.prog, exc) + "\n")


def _verbosity_parent(suppress: bool) -> argparse.ArgumentParser:
    # -v/-q are accepted before and after the subcommand name; the subparser copy
    # uses SUPPRESS so that it does not reset what was given before the name.
    parent = argparse.ArgumentParser(add_help=False)
    default = argparse.SUPPRESS if suppress else 0
    parent.add_argument("-v", "--verbose", action="count", default=default,
                        help="more log output (-vv for debug)")
    parent.add_argument("-q", "--quiet", action="count", default=default,
                        help="quiet: no progress bar, progress lines or 'wrote FILE' "
                             "lines; the result that diagnose and trend print, warnings "
                             "and errors still show (report, simulate, convert, dataset: "
                             "the file written and the exit code are the result)")
    return parent


def _available_commands() -> dict[str, object]:
    modules = {}
    for name, module in _COMMANDS.items():
        try:
            modules[name] = importlib.import_module(f"{__name__}.{module}")
        except ModuleNotFoundError as exc:
            if exc.name != f"{__name__}.{module}":
                raise
    return modules


def build_parser() -> argparse.ArgumentParser:
    """Return the argument parser of ``cmtool`` with every subcommand."""
    parser = _Parser(
        prog="cmtool",
        description="Condition monitoring of rolling bearings, with both races turning.",
        parents=[_verbosity_parent(suppress=False)],
    )
    parser.add_argument("--version", action="version", version=f"cmtool {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    sub.required = True
    parents = [_verbosity_parent(suppress=True)]
    for module in _available_commands().values():
        module.add_parser(sub, parents)  # type: ignore[attr-defined]
    return parser


class _OneLineFormatter(logging.Formatter):
    """Log lines whose message has its control characters escaped, as the error lines have.

    Warnings quote file, folder, asset and channel names: a newline or ESC in one
    would forge a log line or drive the terminal. A traceback (``-vv``) is added
    after the message and keeps its lines.
    """

    def formatMessage(self, record: logging.LogRecord) -> str:
        from ..recording import one_line  # not at start-up: it loads numpy

        return one_line(super().formatMessage(record))


class _StderrHandler(logging.StreamHandler):  # type: ignore[type-arg]
    """Write each record to ``sys.stderr`` as it is then.

    A caller that runs :func:`main` more than once may replace ``sys.stderr`` in
    between (a service capturing each run, a test); a handler holding the first
    stream would write there, or fail once it is closed.
    """

    @property  # type: ignore[override]
    def stream(self) -> Any:
        return sys.stderr

    @stream.setter
    def stream(self, value: Any) -> None:  # StreamHandler sets it; the live one is used
        pass


def _configure_logging(verbose: int) -> None:
    # -q silences progress and 'wrote FILE' lines, never a warning (its help says so)
    level = max(logging.WARNING - 10 * verbose, logging.DEBUG)
    logger = logging.getLogger("cmtool")
    logger.setLevel(level)
    if not any(getattr(h, "_cmtool_cli", False) for h in logger.handlers):
        handler = _StderrHandler()
        handler.setFormatter(_OneLineFormatter("cmtool: %(levelname)s: %(message)s"))
        handler._cmtool_cli = True  # type: ignore[attr-defined]
        logger.addHandler(handler)


class _ClosedStdout:
    """``sys.stdout`` of a program started with its standard output closed (``>&-``).

    Python sets it to None then, and print() drops every line without a word: a
    command would exit 0 having shown nothing. Writing raises EBADF instead, said in
    one line with exit code 2; a command that prints nothing (``-q``) still runs.
    """

    encoding, errors = "utf-8", "backslashreplace"

    def write(self, text: str) -> int:
        raise OSError(errno.EBADF, "standard output is closed (>&-): nothing can be printed; "
                                   "give the command a standard output or redirect it to a file")

    def flush(self) -> None:
        pass


class _StdoutError(OSError):
    """A write to the program's stdout that failed (a full disk): said as such."""


class _NamedStdout:
    """``sys.stdout`` of the program, whose failed writes raise :class:`_StdoutError`.

    An OSError without a file name is otherwise that of any file: a full disk under
    stdout said only ``No space left on device``, as of a file the command writes.
    All else is the stream's own.
    """

    def __init__(self, stream: Any) -> None:
        self._stream = stream

    def write(self, text: str) -> int:
        return self._named(self._stream.write, text)

    def flush(self) -> None:
        self._named(self._stream.flush)

    @staticmethod
    def _named(call: Any, *args: Any) -> Any:
        try:
            return call(*args)
        except BrokenPipeError:
            raise  # the reader gone: exit 141
        except OSError as exc:
            raise _StdoutError(*exc.args) from exc

    def __getattr__(self, name: str) -> Any:
        return getattr(self._stream, name)


def _check_stdout() -> None:
    """Make the program's stdout name its failed writes; closed, refuse every write."""
    if sys.stdout is not None:
        sys.stdout = _NamedStdout(sys.stdout)  # type: ignore[assignment]
        return
    try:  # hold descriptor 1, on which a file opened later would receive C-level output
        fd = os.open(os.devnull, os.O_WRONLY)
        if fd != 1:  # stdin closed too: the lowest free descriptor was 0
            os.dup2(fd, 1)
            os.close(fd)
    except OSError:
        pass
    sys.stdout = _ClosedStdout()  # type: ignore[assignment]


def main(argv: Sequence[str] | None = None) -> int:
    """Run ``cmtool`` with ``argv`` (default: ``sys.argv[1:]``); return the exit code."""
    command = ["cmtool"]
    received: list[int] = []
    if argv is None:  # the program; a host calling main() keeps its own sys.stdout
        _check_stdout()
    try:
        # a name the terminal's encoding cannot show is written escaped, as on stderr
        # (only where it would raise: surrogateescape keeps undecodable names as bytes)
        if getattr(sys.stdout, "errors", None) == "strict":
            sys.stdout.reconfigure(errors="backslashreplace")
        # argv None: run as the program (the console script, python -m cmtool), which ends
        # when main returns
        with unix_signals(exiting=argv is None) as received:
            _raise_held_signal()
            code = _run(argv, command)
            if argv is None:
                code = _flushed(command, code)
    except KeyboardInterrupt:
        return _stopped(command, "interrupted", signal.SIGINT)
    except Terminated:
        return _stopped(command, "terminated", signal.SIGTERM)
    except BrokenPipeError:
        silence_stdout()
        return EXIT_BROKEN_PIPE
    if received:  # a signal whose exception Python dropped; the run went on to its end
        return _stopped(command, "interrupted", received[0])
    return code


def _flushed(command: list[str], code: int) -> int:
    """Flush the program's stdout; return ``code``, or 2 if the write failed (a full disk).

    Output to a pipe or a file is buffered: flushed only as the interpreter exits, a
    reader gone (``| head -0``) or a full disk gave Python's "Exception ignored" lines
    and exit code 120. A reader gone is raised (exit 141).
    """
    try:
        sys.stdout.flush()
    except BrokenPipeError:
        raise
    except OSError as exc:
        silence_stdout()  # the exit's own flush would fail again
        print(_stdout_error(" ".join(command), exc), file=sys.stderr)
        return 2
    return code


def _stdout_error(prog: str, exc: OSError) -> str:
    """Return the one-line error of a failed write to stdout (a full disk), named as such.

    ``No space left on device`` alone read as of an output file the command writes;
    a closed stdout's error says so itself.
    """
    from ..recording import one_line

    what = "" if isinstance(sys.stdout, _ClosedStdout) else "cannot write to standard output: "
    return one_line(f"{prog}: error: {what}{exc.strerror or exc}")


def _raise_held_signal() -> None:
    """Raise the first signal taken while the package loaded as the program (see cmtool)."""
    from .. import _signals_while_loading as held

    if held:
        signum = held[0]
        held.clear()
        raise KeyboardInterrupt if signum == signal.SIGINT else Terminated


def _stopped(command: list[str], what: str, signum: int) -> int:
    try:
        print(f"{' '.join(command)}: {what}", file=sys.stderr)
    except OSError:
        pass
    return exit_code(signum)


def _run(argv: Sequence[str] | None, command: list[str]) -> int:
    parser = build_parser()
    try:
        args = parser.parse_args(argv)
    except SystemExit as exc:  # usage errors (2), --help and --version (0)
        return exc.code if isinstance(exc.code, int) else 0
    command.append(args.command)
    _configure_logging(args.verbose)
    try:
        return int(args.run(args))
    except CmtoolError as exc:
        from ..recording import one_line
        from ._common import cli_message

        print(one_line(f"cmtool {args.command}: error: {cli_message(exc)}"), file=sys.stderr)
        return 2
    except BrokenPipeError:
        raise
    except _StdoutError as exc:  # printing, a full disk (unbuffered, or more than a buffer)
        silence_stdout()  # the exit's own flush would fail again
        print(_stdout_error(" ".join(command), exc), file=sys.stderr)
        return 2
    except OSError as exc:  # a file the command had to read or write; said in one line
        from ..recording import one_line

        where = f"{exc.filename}: " if exc.filename else ""
        print(one_line(f"cmtool {args.command}: error: {where}{exc.strerror or exc}"),
              file=sys.stderr)
        return 2
