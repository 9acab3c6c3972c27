"""``--asset``, ``--measurement-point`` and ``--start-time``: a recording's identity."""

from __future__ import annotations

import argparse
import dataclasses
from datetime import datetime

from .._validation import UnsupportedTimeError, iso_time
from ..recording import Recording, control_character

__all__ = ["add_identity_arguments", "apply_identity"]


def _name(text: str) -> str:
    if not text.strip():
        raise argparse.ArgumentTypeError("must not be empty")
    bad = control_character(text)
    if bad is not None:  # it would break the CSV rows and one-line outputs of trend
        raise argparse.ArgumentTypeError(f"must not hold control characters (tab, newline, "
                                         f"...): {text!r} holds {bad}")
    return text


def _iso_time(text: str) -> datetime:
    try:
        return iso_time(text)
    except UnsupportedTimeError as exc:  # a leap second, a year beyond 1..9999 in UTC
        raise argparse.ArgumentTypeError(str(exc)) from None
    except ValueError:
        raise argparse.ArgumentTypeError(
            f"not an ISO 8601 time (e.g. 2026-03-01T06:00:00+00:00): {text!r}") from None


def add_identity_arguments(parser: argparse.ArgumentParser) -> None:
    """Add the identity flags (stored in ``/metadata`` and the root ``start_time``)."""
    parser.add_argument("--asset", type=_name, metavar="NAME",
                        help="the monitored asset, e.g. 'engine-7 #3' (recordings of one asset "
                             "and measurement point make a history)")
    parser.add_argument("--measurement-point", type=_name, metavar="NAME",
                        help="where on the asset the sensor sits, e.g. 'gearbox DE radial'")
    parser.add_argument("--start-time", type=_iso_time, metavar="ISO8601",
                        help="time of the first sample, e.g. 2026-03-01T06:00:00+00:00")


def apply_identity(args: argparse.Namespace, recording: Recording) -> Recording:
    """Return ``recording`` with the identity given on the command line (others kept)."""
    changes = {key: getattr(args, key) for key in ("asset", "measurement_point", "start_time")
               if getattr(args, key, None) is not None}
    return dataclasses.replace(recording, **changes) if changes else recording
