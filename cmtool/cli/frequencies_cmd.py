"""``cmtool frequencies``: fault frequencies for two race speeds."""

from __future__ import annotations

import argparse
import logging

from .. import __version__
from .._json import strict_json
from ..bearing import fault_frequencies, fault_line_coefficients
from ..exceptions import InvalidParameterError
from ._common import add_bearing_arguments, bearing_from_args, condition_from_args

__all__ = ["add_parser", "format_frequencies", "format_orders", "line_orders", "run"]

_LABELS = (
    ("ftf", "cage (FTF)"),
    ("bpfo", "BPFO"),
    ("bpfi", "BPFI"),
    ("bsf", "BSF"),
    ("two_bsf", "2 x BSF (element defect)"),
    ("inner_modulation", "inner-race defect sidebands"),
    ("outer_modulation", "outer-race defect sidebands"),
    ("element_modulation", "element defect sidebands"),
    ("load_zone", "load-zone passing (healthy)"),
)


def add_parser(subparsers: argparse._SubParsersAction, parents: list) -> None:
    """Register the subcommand."""
    p = subparsers.add_parser(
        "frequencies", parents=parents, help="fault frequencies for given race speeds",
        description="Print the cage, BPFO, BPFI and BSF frequencies (Hz) of a bearing whose "
                    "races turn at the given signed speeds.")
    add_bearing_arguments(p, required=True, load=False)
    p.add_argument("--json", action="store_true", help="print one JSON object")
    p.add_argument("--orders", action="store_true",
                   help="also give each line as an order of each spool (per revolution of "
                        "the inner and of the outer race) and as the combination of the race "
                        "phases that is its own phase, on which it sits at order 1")
    p.set_defaults(run=run)


def _hz(v: float) -> str:
    """Format a line in Hz, 10 wide: absurd speeds give a readable line, not 300 digits."""
    return f"{v:10.3f}" if abs(v) < 1e9 else f"{v:10.4e}"


def format_frequencies(ff) -> str:
    """Return the fault frequencies as aligned text lines."""
    return "\n".join(f"  {label:<30s} {_hz(getattr(ff, key))} Hz" for key, label in _LABELS)


def line_orders(bearing, ff) -> dict[str, dict]:
    """Each line as an order of each spool, and its phase as a combination of the race phases.

    ``inner_race``/``outer_race``: the line [Hz] per revolution of that race (None
    when it stands still); ``phase_coefficients`` ``(a, b)``: the line's own phase is
    ``a phi_inner + b phi_outer``, on which it is order 1 whatever the speeds.
    """
    coefficients = fault_line_coefficients(bearing)
    out = {}
    for key, _ in _LABELS:
        hz = getattr(ff, key)
        out[key] = {
            "hz": hz,
            "inner_race": hz / abs(ff.inner_race_hz) if ff.inner_race_hz else None,
            "outer_race": hz / abs(ff.outer_race_hz) if ff.outer_race_hz else None,
            "own_phase": 1.0,
            "phase_coefficients": list(coefficients[key]),
        }
    return out


def format_orders(orders: dict[str, dict]) -> str:
    """Return the orders of :func:`line_orders` as aligned text lines."""
    def order(value):  # a race barely turning makes orders as absurd as the speeds
        if value is None:
            return f"{'-':>10s}"
        return f"{value:10.4f}" if abs(value) < 1e5 else f"{value:10.4e}"

    lines = [f"  {'line':<30s} {'Hz':>10s} {'x inner':>10s} {'x outer':>10s}   own phase "
             "(order 1)"]
    for key, label in _LABELS:
        o = orders[key]
        a, b = o["phase_coefficients"]
        lines.append(f"  {label:<30s} {_hz(o['hz'])} {order(o['inner_race'])} "
                     f"{order(o['outer_race'])}   {a:+.4f} phi_i {b:+.4f} phi_o")
    return "\n".join(lines)


def run(args: argparse.Namespace) -> int:
    """Run ``cmtool frequencies``."""
    if args.load_n is not None:  # it was read and silently ignored; scripts share it
        logging.getLogger(__name__).warning(
            "--load-n %g has no effect here: the fault frequencies are kinematic, set by the "
            "geometry and the race speeds alone", args.load_n)
    bearing = bearing_from_args(args)
    condition = condition_from_args(args)
    if condition.inner_race_hz == 0 and condition.outer_race_hz == 0:  # as diagnose refuses it
        raise InvalidParameterError(
            "Both race speeds are 0: nothing turns, so there is no fault line; give the speed "
            "of a turning race, --inner-rpm or --outer-rpm.")
    if condition.inner_race_hz == condition.outer_race_hz:  # diagnose: inconclusive
        logging.getLogger(__name__).warning(
            "the races turn together at %g rpm, not against each other: no element rolls "
            "over a race, so BPFO, BPFI and BSF are 0 and diagnose finds no fault line; the "
            "cage and the elements turn with the races, past the load zone, which is fixed "
            "in space", condition.inner_race_rpm)
    ff = fault_frequencies(bearing, condition)
    orders = line_orders(bearing, ff) if args.orders else None
    if args.json:
        extra = {"orders": orders} if orders is not None else {}
        print(strict_json({"format": "cmtool-frequencies", "schema": 1,
                          "cmtool_version": __version__,
                          "bearing": bearing.designation, "inner_race_rpm": condition.
                          inner_race_rpm, "outer_race_rpm": condition.outer_race_rpm,
                          "rotation": str(condition.rotation), **ff.to_dict(), **extra}))
    else:
        print(f"{bearing.designation or 'bearing'}: inner {condition.inner_race_rpm:g} rpm, "
              f"outer {condition.outer_race_rpm:g} rpm ({condition.rotation})")
        print(format_frequencies(ff) if orders is None else format_orders(orders))
    return 0
