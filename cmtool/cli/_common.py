"""Argument helpers shared by the subcommands."""

from __future__ import annotations

import argparse
import importlib.util
import math
import re
import sys
from collections.abc import Callable
from pathlib import Path

from ..bearing import BearingGeometry, OperatingCondition, get_bearing
from ..exceptions import InvalidParameterError

__all__ = [
    "MAX_SEED",
    "add_bearing_arguments",
    "bearing_from_args",
    "bounded_float",
    "bounded_int",
    "cli_message",
    "condition_from_args",
    "finite_float",
    "image_output",
    "plain_int",
    "recording_output",
    "rpm_or_ramp",
    "seed_int",
    "show_progress",
]

#: Largest seed: seeds are stored as 64-bit signed integers (HDF5 attributes, labels).
MAX_SEED = 2**63 - 1


def cli_message(exc: BaseException | str) -> str:
    """Return the message of ``exc`` (an error, or its text) as the command line says it.

    The library's refusal to replace a file says how to allow it both ways
    (:data:`cmtool._atomic.OVERWRITE_HINT`), and a reader names its options both ways
    (:func:`cmtool.io._files.option_text`); here only the options apply.
    """
    from .._atomic import OVERWRITE_HINT

    text = str(exc).replace(OVERWRITE_HINT, "(pass --overwrite)")
    if " to the reader)" in text:  # a reader's: cmtool.io is loaded already
        from ..io._files import command_line_text

        text = command_line_text(text)
    return text


# What a number on the command line may look like: float() and int() also take "1_000",
# " 12 " and "١٢" (other scripts' digits), which no one types as a number on purpose.
# The words inf and nan pass here so that they are refused as not finite, by name.
_PLAIN_FLOAT = re.compile(r"[-+]?(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?|[-+]?(inf|infinity|nan)",
                          re.IGNORECASE | re.ASCII)
_PLAIN_INT = re.compile(r"[-+]?\d+", re.ASCII)


def finite_float(text: str) -> float:
    """Argparse type: a finite float written plainly, with a one-line error otherwise.

    ``1_000``, surrounding blanks and non-ASCII digits are refused (float() takes
    them); so are ``inf``, ``nan`` and numbers beyond float range (``1e400``).
    ``-0`` is zero: its sign would be printed back (``inner -0 rpm``).
    """
    if not _PLAIN_FLOAT.fullmatch(text):
        raise argparse.ArgumentTypeError(f"not a number: {text!r}")
    value = float(text)
    if not math.isfinite(value):
        raise argparse.ArgumentTypeError(f"not a finite number: {text!r}")
    return value + 0.0  # -0.0 + 0.0 is 0.0; any other value is unchanged


def plain_int(text: str) -> int:
    """Return ``text`` as an int if it is written as plain decimal digits, else raise.

    Raises :class:`argparse.ArgumentTypeError` (``1_0``, ``1.0``, `` 3 `` are refused).
    """
    if not _PLAIN_INT.fullmatch(text):
        raise argparse.ArgumentTypeError(f"not an integer: {text!r}")
    return int(text)


def _bound_text(low: float | None, high: float | None, open_low: bool) -> str:
    if high is None:
        return f"{'>' if open_low else '>='} {low:g}"
    if low is None:
        return f"<= {high:g}"
    return f"in ({low:g}, {high:g}]" if open_low else f"from {low:g} to {high:g}"


def bounded_float(*, above: float | None = None, at_least: float | None = None,
                  at_most: float | None = None) -> Callable[[str], float]:
    """Argparse type: a finite float within bounds; the error names the value as typed.

    The command line checks the bounds the library would (with the option's name,
    which the library does not know), before anything is computed or imported.
    """
    low = above if above is not None else at_least

    def parse(text: str) -> float:
        value = finite_float(text)
        if (above is not None and not value > above) or \
                (at_least is not None and not value >= at_least) or \
                (at_most is not None and not value <= at_most):
            raise argparse.ArgumentTypeError(
                f"must be a number {_bound_text(low, at_most, above is not None)}, got {text!r}")
        return value

    return parse


def bounded_int(minimum: int) -> Callable[[str], int]:
    """Argparse type: a plain integer >= ``minimum``; the error names the value as typed."""
    def parse(text: str) -> int:
        value = plain_int(text)
        if value < minimum:
            raise argparse.ArgumentTypeError(f"must be an integer >= {minimum}, got {text!r}")
        return value

    return parse


def rpm_or_ramp(text: str) -> float | tuple[float, float]:
    """Argparse type: a speed ``A`` [rpm] or a linear ramp ``A:B`` (two finite numbers)."""
    if ":" not in text:
        return finite_float(text)
    parts = text.split(":")
    if len(parts) != 2:
        raise argparse.ArgumentTypeError(f"not a speed or a ramp FROM:TO: {text!r}")
    try:
        return finite_float(parts[0]), finite_float(parts[1])
    except argparse.ArgumentTypeError:
        raise argparse.ArgumentTypeError(f"not a speed or a ramp FROM:TO (two numbers, rpm): "
                                         f"{text!r}") from None


def seed_int(text: str) -> int:
    """Argparse type: a seed, an integer from 0 to :data:`MAX_SEED`."""
    value = plain_int(text)
    if not 0 <= value <= MAX_SEED:
        raise argparse.ArgumentTypeError(f"a seed is an integer from 0 to 2**63 - 1, got "
                                         f"{text}")
    return value


def image_output(path: str, *, overwrite: bool, option: str = "--plot") -> Path:
    """Return ``path`` if a PNG may be written there, else raise (before any work).

    The name must end in ``.png`` (the plot is rendered as PNG); the folder
    must exist; an existing file needs ``--overwrite``.
    """
    from .._atomic import check_output

    try:
        return check_output(path, suffixes=(".png",), overwrite=overwrite, what="plot")
    except InvalidParameterError as exc:
        raise InvalidParameterError(f"{option}: {exc}") from None


def recording_output(path: str, *, overwrite: bool, option: str = "-o") -> Path:
    """Return ``path`` if a cmtool recording may be written there, else raise (before any work).

    The name must end in ``.h5`` or ``.hdf5`` (:data:`cmtool.io.HDF5_SUFFIXES`, any
    case): the file is HDF5 whatever it is called, and ``trend`` and ``report`` take
    only those names from a folder, so a ``.csv`` name would hide it from them. The
    folder must exist; an existing file needs ``--overwrite``. Loads neither h5py nor
    scipy: ``simulate`` checks its output before them.
    """
    from .._atomic import HDF5_SUFFIXES, check_output

    try:
        return check_output(path, suffixes=HDF5_SUFFIXES, overwrite=overwrite,
                            what="HDF5 recording")
    except InvalidParameterError as exc:
        raise InvalidParameterError(f"{option}: {exc}") from None


def add_bearing_arguments(parser: argparse.ArgumentParser, *, required: bool,
                          ramps: bool = False, load_required: bool = False,
                          load: bool = True) -> None:
    """Add ``--bearing``, ``--inner-rpm``, ``--outer-rpm`` and ``--load-n``.

    With ``ramps`` the speeds may be linear ramps ``FROM:TO`` (:func:`rpm_or_ramp`)
    and ``--inner-rpm`` is optional (the command then checks that speeds are given).
    With ``load_required`` ``--load-n`` is required (the model needs a load). Without
    ``load`` the command uses no load: ``--load-n`` is left out of its help, and the
    command says it has no effect rather than ignore it silently.
    """
    parser.add_argument("--bearing", required=required, metavar="NAME|FILE",
                        help="catalogue name (nu1004, skf-6205, skf-6203, mfpt) or a "
                             ".toml/.json geometry file")
    ramp = " or a linear ramp FROM:TO over the duration" if ramps else ""
    parser.add_argument("--inner-rpm", type=rpm_or_ramp if ramps else finite_float,
                        metavar="RPM", required=required and not ramps,
                        help=f"signed inner-race speed [rpm]{ramp}")
    parser.add_argument("--outer-rpm", type=rpm_or_ramp if ramps else finite_float,
                        metavar="RPM", default=None,
                        help=f"signed outer-race speed [rpm]{ramp}; same sign as the inner "
                             "race = co-rotation, opposite = counter-rotation, 0 = stationary")
    parser.add_argument("--load-n", type=bounded_float(at_least=0.0), metavar="N", default=None,
                        required=load_required,
                        help=argparse.SUPPRESS if not load else "radial load [N]" + (
                            " (required, > 0: the model needs it)" if load_required else ""))


def bearing_from_args(args: argparse.Namespace) -> BearingGeometry | None:
    """Return the bearing named by ``--bearing``, or None when not given."""
    return None if args.bearing is None else get_bearing(args.bearing)


def condition_from_args(args: argparse.Namespace,
                        fallback: OperatingCondition | None = None
                        ) -> OperatingCondition | None:
    """Return the condition given by the speed flags, filling gaps from ``fallback``."""
    if args.inner_rpm is None and args.outer_rpm is None and args.load_n is None:
        return fallback
    if args.inner_rpm is None and fallback is None:
        raise InvalidParameterError("--outer-rpm/--load-n given without --inner-rpm.")
    inner = args.inner_rpm if args.inner_rpm is not None else fallback.inner_race_rpm
    outer = args.outer_rpm if args.outer_rpm is not None else (
        fallback.outer_race_rpm if fallback is not None else 0.0)
    load = args.load_n if args.load_n is not None else (
        fallback.radial_load if fallback is not None else 0.0)
    return OperatingCondition.from_rpm(inner, outer, radial_load=load)


def show_progress(args: argparse.Namespace) -> bool:
    """Whether to draw a progress bar: not with ``-q``, only on a terminal, with tqdm.

    tqdm is an optional extra (``cmtool[progress]``): without it there is no bar.
    """
    if getattr(args, "quiet", 0) or not sys.stderr.isatty():
        return False
    return importlib.util.find_spec("tqdm") is not None
