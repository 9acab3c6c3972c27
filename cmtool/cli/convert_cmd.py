"""``cmtool convert``: any ``.mat`` (CWRU, MFPT, or one data variable) or CSV to cmtool HDF5."""

from __future__ import annotations

import argparse

from .._atomic import check_not_inputs
from ..bearing import get_bearing
from ..exceptions import InvalidParameterError
from ..recording import UNITS, check_sample_rate, one_line
from ._common import bounded_float, condition_from_args, finite_float, recording_output
from ._identity import add_identity_arguments, apply_identity

__all__ = ["add_parser", "run"]

_FORMATS = ("cwru", "mfpt", "mat", "csv")
_DETECTED = {"cwru-mat": "cwru", "mfpt-mat": "mfpt", "mat": "mat", "csv": "csv"}


def add_parser(subparsers: argparse._SubParsersAction, parents: list) -> None:
    """Register the subcommand."""
    p = subparsers.add_parser(
        "convert", parents=parents, help="convert CWRU/MFPT .mat or CSV files to cmtool HDF5",
        description="Convert a real recording to the cmtool HDF5 format v1. CWRU files need "
                    "--fs, 12000 or 48000 (the data set's two rates; another is refused; "
                    "normal baselines 97-100 are 48 kHz); their speed comes from the file. "
                    "MFPT files carry everything. CSV needs --fs.")
    p.add_argument("input", help=".mat or .csv file")
    p.add_argument("-o", "--output", required=True, metavar="FILE.h5",
                   help="output recording, named .h5 or .hdf5 (the names trend and report "
                        "find in a folder)")
    p.add_argument("--format", choices=_FORMATS, help="input format (default: detected)")
    p.add_argument("--fs", type=bounded_float(above=0.0),
                   help="sample rate [Hz] (CWRU, CSV, .mat files that do not store it)")
    p.add_argument("--variable", metavar="NAME[,NAME...]",
                   help=".mat variable(s) holding the samples (default: the only array; "
                        "reads any .mat file, CWRU's included, as a plain one)")
    p.add_argument("--delimiter", metavar="CHAR",
                   help="CSV column separator, one character ('\\t' for a tab; default: ';' "
                        "if the first two lines have one, else ',' if the first line has one, "
                        "else white space)")
    p.add_argument("--bearing", metavar="NAME|FILE",
                   help="bearing (default: skf-6205 for CWRU, mfpt for MFPT)")
    p.add_argument("--inner-rpm", type=finite_float, metavar="RPM",
                   help="inner-race speed [rpm] (default: from the file)")
    p.add_argument("--outer-rpm", type=finite_float, metavar="RPM", help="outer-race speed")
    p.add_argument("--load-n", type=bounded_float(at_least=0.0), metavar="N",
                   help="radial load [N]")
    p.add_argument("--channels", help="comma-separated channels to keep (CWRU: DE,FE,BA)")
    p.add_argument("--unit", help="unit of every channel of a CSV or plain .mat file, or of "
                                  "each channel of a CSV file, comma-separated (default g; "
                                  "CWRU and MFPT files are in g)")
    p.add_argument("--overwrite", action="store_true", help="replace an existing output")
    add_identity_arguments(p)
    p.set_defaults(run=run)


def _is_csv(path: str) -> bool:
    """Whether ``path`` is detected as CSV; a file no format fits is left to the .mat reader."""
    from ..exceptions import RecordingError
    from ..io import detect_format

    try:
        return detect_format(path) == "csv"
    except RecordingError:
        return False


def _detected(path: str) -> str | None:
    """Return the format of ``path`` as ``--format`` names it (None: a cmtool recording).

    A file no format fits is said to be one that ``--format`` can name: a CSV file
    is known by its suffix only (``.csv``, ``.txt``), and ``data.dat`` is one.
    """
    from ..exceptions import RecordingError
    from ..io import detect_format
    from ..io._files import input_file

    input_file(path)  # missing, a folder, unreadable: said as it is
    try:
        return _DETECTED.get(detect_format(path))
    except RecordingError as exc:
        raise RecordingError(f"{str(exc).rstrip('.')}; if it is one of the formats convert "
                             f"reads, name it: --format {', '.join(_FORMATS[:-1])} or "
                             f"{_FORMATS[-1]}.") from None


def _not_convertible(path: str) -> str:
    """Why ``path``, detected as a cmtool HDF5 file, has no format to convert from."""
    import h5py

    from ..exceptions import RecordingError
    from ..io import open_recording

    try:
        with h5py.File(path, "r") as f:
            if "cmtool_schema" in f.attrs:
                return f"{path}: already a cmtool recording; nothing to convert."
    except OSError:  # locked, truncated, corrupt: as the reader of recordings says it
        try:
            with open_recording(path):
                pass
        except RecordingError as exc:
            return str(exc)
    # an HDF5 file that h5py or Octave wrote, or a v7.3 .mat file stripped of its header
    return (f"{path}: an HDF5 file, but neither a cmtool recording (no 'cmtool_schema' root "
            "attribute) nor a MATLAB v7.3 file (its first bytes are not MATLAB's header "
            "'MATLAB 7.3 MAT-file'); save it with MATLAB (save -v7.3) or as a CSV file.")


def _check_not_time_axis(path: str, channels: list[str], names: tuple[str, ...],
                         delimiter: str | None) -> None:
    """Refuse ``--channels`` naming the CSV column that was read as the time axis."""
    from ..io._csv import csv_header

    header = csv_header(path, delimiter=delimiter)
    time_axis = header[0] if header and header[0] not in names else None
    if time_axis is not None and time_axis in channels:  # "No channel 'time'" named no why
        raise InvalidParameterError(
            f"--channels: {time_axis!r} is the time axis of {path} (left out: it runs at "
            f"--fs), not a channel; the channels are {', '.join(map(repr, names))}.")


def _check_text(path: str) -> None:
    """Refuse ``--format csv`` for a file whose content is a MATLAB or HDF5 file."""
    from ..exceptions import RecordingError
    from ..io import detect_format

    try:
        kind = detect_format(path)
    except RecordingError:
        return  # not one of the binary formats: read as text, as asked
    if kind != "csv":
        what = "an HDF5 file" if kind == "cmtool-h5" else "a MATLAB .mat file"
        raise InvalidParameterError(f"--format csv: {path} is {what}, not text; leave out "
                                    "--format to read it as what it is.")


def _names(option: str, text: str | None, what: str) -> list[str] | None:
    """Return the comma-separated names of ``option`` (None when not given), each once.

    ``""`` was taken for no option and ``"a,,b"`` named ''; a name given twice came to
    "Channel names must be unique", naming no option.
    """
    if text is None:
        return None
    names = [n.strip() for n in text.split(",")]
    if not all(names):
        raise InvalidParameterError(f"{option}: give {what} names separated by commas, got "
                                    f"{text!r}.")
    twice = next((n for i, n in enumerate(names) if n in names[:i]), None)
    if twice is not None:
        raise InvalidParameterError(f"{option}: {twice!r} is named twice; name each {what} "
                                    "once.")
    return names


def _delimiter(text: str) -> str:
    r"""Return the character ``--delimiter`` names (``'\t'`` is a tab), else refuse it by name."""
    from ..io._csv import DELIMITER_RULE, is_delimiter

    delimiter = "\t" if text == "\\t" else text
    if not is_delimiter(delimiter):  # the reader said "the 'delimiter' parameter ... None"
        raise InvalidParameterError(f"--delimiter: give {DELIMITER_RULE} ('\\t' for a tab), "
                                    f"got {text!r}.")
    return delimiter


def _check_units(text: str, fmt: str) -> None:
    """Refuse a ``--unit`` that names no unit; a list, one per channel, is for CSV files only.

    The readers said "unknown unit ''" of ``--unit 'g,'``, naming no option.
    """
    units = [u.strip() for u in text.split(",")]
    if len(units) > 1 and fmt != "csv":
        raise InvalidParameterError(f"--unit: one unit per channel ({text!r}) is for CSV files; "
                                    "every channel of a .mat file takes the one unit given.")
    for unit in units:
        if unit not in UNITS:
            what = "an empty unit" if not unit else f"unknown unit {unit!r}"
            raise InvalidParameterError(
                f"--unit: {what}" + (f" in {text!r}" if len(units) > 1 else "")
                + f"; known units are {', '.join(map(repr, UNITS))}"
                + (", one per channel separated by commas." if fmt == "csv" else "."))


def run(args: argparse.Namespace) -> int:
    """Run ``cmtool convert``."""
    # the readers bring h5py and scipy.io: imported when the command runs, not for --help
    from ..io import (
        read_csv,
        read_cwru_mat,
        read_mat,
        read_mfpt_mat,
        write_recording,
    )

    out = recording_output(args.output, overwrite=args.overwrite)  # before reading anything
    check_not_inputs([out], [args.input])
    variables = _names("--variable", args.variable, "variable")  # before the file is read
    fmt = args.format or ("mat" if variables else _detected(args.input))
    if variables and args.format is None and _is_csv(args.input):
        raise InvalidParameterError(f"--variable is for .mat files; {args.input} is a CSV "
                                    "file, whose columns are the channels (--channels keeps "
                                    "some).")
    if fmt is None:
        raise InvalidParameterError(_not_convertible(args.input))
    if args.format == "csv":  # read as text, a .mat file was "cannot read as text ('utf-8' ...)"
        _check_text(args.input)
    if variables and fmt != "mat":
        raise InvalidParameterError(f"--variable is for .mat files read as plain ones, not "
                                    f"--format {fmt}.")
    if args.delimiter is not None and fmt != "csv":
        raise InvalidParameterError(f"--delimiter is for CSV files, not --format {fmt}.")
    channels = _names("--channels", args.channels, "channel")
    # what these formats carry themselves: an option that would be silently ignored is refused
    if fmt in ("cwru", "mfpt") and args.unit is not None:
        raise InvalidParameterError(f"--unit is for CSV and plain .mat files; {fmt.upper()} "
                                    "files are in g.")
    if args.unit is not None:  # before the file is read, naming the option
        _check_units(args.unit, fmt)
    if fmt == "mfpt" and args.fs is not None:
        raise InvalidParameterError("--fs is not used for MFPT files: they store their "
                                    "sample rate.")
    if fmt in ("cwru", "csv") and args.fs is None:
        raise InvalidParameterError(f"--fs is required for {fmt.upper()} files.")
    if args.fs is not None:  # before the file is read
        check_sample_rate(args.fs, error=InvalidParameterError)
    if fmt == "cwru":
        rec = read_cwru_mat(args.input, fs=args.fs, bearing=args.bearing or "skf-6205",
                            rpm=args.inner_rpm, radial_load=args.load_n or 0.0,
                            channels=channels)
    elif fmt == "mfpt":
        rec = read_mfpt_mat(args.input, bearing=args.bearing or "mfpt")
        if channels:  # its one channel, gs: a name it lacks is refused, as for the others
            rec = rec.select(*channels)
    else:
        reader = read_csv if fmt == "csv" else read_mat
        extra = {"variable": variables} if fmt == "mat" and variables else {}
        if fmt == "csv" and args.delimiter is not None:
            extra = {"delimiter": _delimiter(args.delimiter)}
        unit = "g" if args.unit is None else args.unit  # --unit "" is no unit, not g
        if fmt == "csv" and "," in unit:  # one per channel, 'g, m/s^2' as 'g,m/s^2'
            unit = [u.strip() for u in unit.split(",")]
        rec = reader(args.input, fs=args.fs, unit=unit,
                     bearing=get_bearing(args.bearing) if args.bearing else None,
                     condition=condition_from_args(args), **extra)
        if channels:
            if fmt == "csv":
                _check_not_time_axis(args.input, channels, rec.channel_names,
                                     extra.get("delimiter"))
            rec = rec.select(*channels)
    # the file's speed and load, with those given here in their place (--inner-rpm alone
    # was dropped for MFPT, whose reader takes no speed)
    if fmt in ("cwru", "mfpt") and (args.inner_rpm is not None or args.outer_rpm is not None
                                    or args.load_n is not None):
        import dataclasses

        rec = dataclasses.replace(rec, condition=condition_from_args(args, rec.condition))
    if rec.n_samples < 2:  # written, it was refused by diagnose and trend
        raise InvalidParameterError(f"{args.input}: it holds {rec.n_samples} sample per "
                                    "channel: no signal; diagnose and trend need at least 2.")
    rec = apply_identity(args, rec)
    write_recording(rec, out, overwrite=args.overwrite)
    if not args.quiet:  # -q: warnings and errors only
        print(one_line(f"wrote {out} ({rec.n_channels} channel(s), {rec.duration:.2f} s at "
                       f"{rec.fs:g} Hz)"))  # a path may hold a newline
    return 0
