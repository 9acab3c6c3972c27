"""``cmtool simulate``: write a simulated recording of the dynamic bearing model."""

from __future__ import annotations

import argparse
import contextlib
import math
import re
import sys
import time
from collections.abc import Callable, Iterator
from typing import Any

from .._atomic import check_not_inputs
from ..bearing import OperatingCondition
from ..exceptions import InvalidParameterError
from ..recording import one_line
from ._common import (
    add_bearing_arguments,
    bearing_from_args,
    bounded_float,
    bounded_int,
    finite_float,
    recording_output,
    seed_int,
    show_progress,
)
from ._identity import add_identity_arguments, apply_identity

_FAULTS = {"none": None, "inner": "inner_race", "outer": "outer_race",
           "rolling-element": "rolling_element"}
# argparse takes a value for an option unless it looks like a negative number; a ramp
# such as -200:-625 must count as one too (no option of this command starts "-<digit>")
_NEGATIVE_VALUE = re.compile(r"^-\.?\d")
# A run of this many integrator steps or more is announced on stderr (its step count, then
# its run time as measured on its first steps, then its progress): 3 s on the benchmark's
# quiet core (docs/model.md, Performance: 70 ms per simulated second at dt = 4 us, 3.5e6
# steps/s), a minute on a loaded machine (2.6e5 steps/s measured); the default run (1 s at
# 50 kHz) is 2e5 steps.
LONG_RUN_STEPS = 10_000_000
# The bounds of the options that ModelParameters and LocalizedDefect check too: checked
# here, at parsing, so that a refusal names the option and the value as typed (the model
# knows its parameters in SI units: 'transfer_frequency', 'width' in m).
_POSITIVE = bounded_float(above=0.0)
_WARMUP_S = 2.0  # measured over this long after the first block, whose first call is slower
_REPORT_EVERY_S = 60.0  # a progress line this often when no progress bar is drawn


def add_parser(subparsers: Any, parents: list[argparse.ArgumentParser]) -> None:
    """Register ``simulate``."""
    p = subparsers.add_parser(
        "simulate", parents=parents, help="simulate a bearing with the dynamic model",
        description="Simulate the casing vibration of a bearing with both races turning "
                    "(cmtool.model.simulate) and write it as a cmtool HDF5 recording with "
                    "the ground truth in /truth. The race speeds may vary in time: "
                    "--inner-rpm 300:1000 --outer-rpm -200:-625 ramps each linearly from the "
                    "first value to the second over the duration, and --speed-profile takes "
                    "them from a CSV file; the recording then holds them in /speed and the "
                    "true race, cage and fault phases at the profile's knots in /truth.",
    )
    add_bearing_arguments(p, required=True, ramps=True, load_required=True)
    p._negative_number_matcher = _NEGATIVE_VALUE  # argparse's own test for this (private)
    p.add_argument("--speed-profile", metavar="CSV", default=None,
                   help="race speeds against time instead of --inner-rpm/--outer-rpm: columns "
                        "t_s,inner_rpm,outer_rpm (outer_rpm optional: stationary outer race), "
                        "linear between rows; the rows must cover 0 to --duration-s, but "
                        "a single row is a constant speed, for any duration")
    p.add_argument("--fault", choices=tuple(_FAULTS), default=None,
                   help="defect location (default: none)")
    p.add_argument("--defect-width-mm", type=_POSITIVE, default=None, metavar="MM",
                   help="circumferential defect width [mm] (default 0.5; with --fault)")
    p.add_argument("--defect-depth-mm", type=_POSITIVE, default=None, metavar="MM",
                   help="defect depth [mm] (default: deeper than the element can drop; with "
                        "--fault)")
    p.add_argument("--defect-position-deg", type=finite_float, default=None, metavar="DEG",
                   help="defect angle at t = 0 [deg] (default 0; with --fault)")
    p.add_argument("--duration-s", type=_POSITIVE, default=1.0, metavar="S",
                   help="simulated length [s] (default 1)")
    p.add_argument("--fs", type=_POSITIVE, default=50000.0, metavar="HZ",
                   help="output sample rate [Hz] (default 50000)")
    p.add_argument("--seed", type=seed_int, default=None, metavar="N",
                   help="random seed, 0 to 2**63 - 1 (slip, raceway waviness, noise)")
    p.add_argument("--slip", type=bounded_float(at_least=0.0, at_most=0.5), default=None,
                   metavar="FRACTION",
                   help="cage speed jitter, standard deviation as a fraction (default 0.01; "
                        "0 = none)")
    p.add_argument("--snr-db", type=bounded_float(at_least=-300.0, at_most=300.0),
                   default=None, metavar="DB",
                   help="add white sensor noise at this SNR [dB], -300 to 300 (default: none)")
    p.add_argument("--no-transfer-path", action="store_true",
                   help="record the outer race itself, without the casing resonance")
    p.add_argument("--transfer-hz", type=_POSITIVE, default=None, metavar="HZ",
                   help="natural frequency of the casing transfer path [Hz] (default 4000; "
                        "not with --no-transfer-path or --paper, which have no such path)")
    p.add_argument("--paper", action="store_true",
                   help="the seed paper's model: dry undamped Hertz contacts, smooth races, no "
                        "slip, no transfer path, no noise "
                        "(other flags still apply)")
    p.add_argument("--time-step-us", type=_POSITIVE, default=None, metavar="US",
                   help="integrator step [us] (default: chosen by the step rule)")
    p.add_argument("--unbalance-n", type=bounded_float(at_least=0.0), nargs=2, default=None,
                   metavar=("INNER", "OUTER"),
                   help="unbalance force of the inner and outer rotor [N]")
    p.add_argument("--max-harmonic", type=bounded_int(1), default=None, metavar="N",
                   help="fault-line harmonics that --fs must resolve (default 10): fs must "
                        "exceed 2 N times the fault frequency")
    p.add_argument("-o", "--output", required=True, metavar="FILE.h5",
                   help="recording to write")
    p.add_argument("--overwrite", action="store_true", help="replace an existing file")
    p.add_argument("--gzip", action="store_true",
                   help="compress the samples (about 13 %% smaller, about 20 ms more CPU per "
                        "simulated second at 50 kHz)")
    add_identity_arguments(p)
    p.set_defaults(run=run)


def _params(args: argparse.Namespace) -> Any:
    from ..model._parameters import ModelParameters  # numpy only

    values: dict[str, Any] = {}
    if args.slip is not None:
        values["slip"] = args.slip
    if args.snr_db is not None:
        values["snr_db"] = args.snr_db
    if args.no_transfer_path:
        values["transfer_path"] = False
    if args.transfer_hz is not None:
        values["transfer_frequency"] = args.transfer_hz
    if args.time_step_us is not None:
        values["time_step"] = args.time_step_us * 1e-6
    if args.max_harmonic is not None:
        values["max_harmonic"] = args.max_harmonic
    if args.unbalance_n is not None:
        values["unbalance_inner"], values["unbalance_outer"] = args.unbalance_n
    return ModelParameters.paper(**values) if args.paper else ModelParameters(**values)


_TIME_STEP_ERROR = re.compile(r"Invalid value for the 'time_step' parameter\. Allowed values "
                              r"are (.*), but got .* instead\.", re.DOTALL)
_SECONDS = re.compile(r"(?<![\w.])(\d+(?:\.\d*)?(?:e[-+]?\d+)?) s\b")


@contextlib.contextmanager
def _naming_time_step(time_step_us: float | None) -> Iterator[None]:
    """Say a refused integrator step in the terms of ``--time-step-us``: its name, microseconds.

    The model checks ``time_step`` in seconds (ModelParameters, the step rule); its
    message would name a parameter the command line does not have and show 1e-15 for
    the 1e-9 typed. The other options are checked at parsing, or against the bearing
    before the model is called (``_check_width``, ``_check_squeeze``); only the step rule's
    bound needs the model's static solution, so its refusal is said again here; so are
    the step rule's refusals of fs and transfer_frequency (:func:`_in_option_terms`).
    """
    try:
        yield
    except InvalidParameterError as exc:
        match = _TIME_STEP_ERROR.fullmatch(str(exc))
        said = _in_option_terms(str(exc))
        if said is not None:
            raise InvalidParameterError(said) from None
        if time_step_us is None or match is None:
            raise
        allowed = _SECONDS.sub(lambda m: f"{float(m.group(1)) * 1e6:.3g} us", match.group(1))
        raise InvalidParameterError(f"Invalid value for --time-step-us [us]. Allowed values "
                                    f"are {allowed}, but got {time_step_us:g} instead.") from None


# The model's words for fs and transfer_frequency, which it checks against the step rule
# (the refinement bound, the anti-alias buffer, a speed profile's fault lines), and the
# options' (the command line has no 'fs' parameter: --fs, --transfer-hz).
_OPTION_TERMS = (("Invalid value for the 'fs' parameter", "Invalid value for --fs"),
                 ("Invalid value for the 'transfer_frequency' parameter",
                  "Invalid value for --transfer-hz"),
                 ("raise fs ", "raise --fs "), ("use fs of", "use --fs of"),
                 ("at fs = ", "at --fs "),
                 ("lower transfer_frequency", "lower --transfer-hz"),
                 ("lower ModelParameters.max_harmonic", "lower --max-harmonic"))


def _in_option_terms(message: str) -> str | None:
    """Return a refusal of fs or transfer_frequency said in the options' names, else None."""
    if not message.startswith(("Invalid value for the 'fs' parameter",
                               "Invalid value for the 'transfer_frequency' parameter")):
        return None
    for model, option in _OPTION_TERMS:
        message = message.replace(model, option)
    return message


def _check_width(defect: Any, bearing: Any, width_mm: float) -> None:
    """Refuse a defect wider than the model takes (LocalizedDefect.check), as --defect-width-mm."""
    from ..bearing import FaultType

    d = bearing.element_diameter
    if defect.width >= d:
        raise InvalidParameterError(f"--defect-width-mm {width_mm:g}: the defect must be narrower "
                                    f"than the element diameter of the bearing "
                                    f"({d * 1e3:.4g} mm).")
    spacing = 2.0 * math.pi / bearing.n_elements
    if defect.location is not FaultType.ROLLING_ELEMENT and \
            defect.angular_width(bearing) >= spacing:
        raise InvalidParameterError(
            f"--defect-width-mm {width_mm:g}: the defect spans "
            f"{math.degrees(defect.angular_width(bearing)):.3g} deg of the "
            f"{defect.location.value.replace('_', ' ')}, more than the "
            f"element spacing ({math.degrees(spacing):.3g} deg); the model takes a defect that "
            "holds at most one element.")


def _check_squeeze(args: argparse.Namespace, condition: OperatingCondition, params: Any,
                   bearing: Any) -> None:
    """Refuse --load-n and --unbalance-n that crush an element, as check_inputs does.

    One element carrying the whole load must not be compressed by more than 10 % of its
    diameter (cmtool.model._limits.check_inputs); said here with the options' names.
    """
    k, n = params.stiffness_for(bearing), params.exponent_for(bearing)
    unbalance = params.unbalance_inner + params.unbalance_outer
    for options, force in (("--load-n", condition.radial_load),
                           ("--load-n and --unbalance-n", condition.radial_load + unbalance)):
        squeeze = (force / k) ** (1.0 / n)
        if not squeeze <= 0.1 * bearing.element_diameter:
            raise InvalidParameterError(
                f"{options}: {force:g} N would compress one element by {squeeze * 1e3:.3g} mm, "
                f"more than 10 % of its diameter ({bearing.element_diameter * 1e3:.3g} mm); "
                "the model does not hold there.")


def _check_rate(args: argparse.Namespace, bearing: Any, condition: OperatingCondition,
                defect: Any, params: Any, speed: Any) -> None:
    """Refuse --fs and --duration-s as check_inputs would, in the options' names.

    The sample count first, then (at constant speeds, after the library's own checks of
    the speeds, which come first there too) the rate the fault lines need; a speed
    profile's lines are left to check_inputs, which checks the profile before them.
    """
    from ..model._limits import (
        MAX_SAMPLES,
        check_race_speeds,
        check_rolling,
        minimum_sample_rate,
    )

    duration, fs = args.duration_s, args.fs
    if duration * fs < 2.0:
        raise InvalidParameterError(f"--duration-s {duration:g} at --fs {fs:g} holds fewer than "
                                    f"two samples: give at least {2.0 / fs:.3g} s.")
    if round(duration * fs) > MAX_SAMPLES:
        raise InvalidParameterError(
            f"--duration-s {duration:g} at --fs {fs:g} is {duration * fs:.3g} samples per "
            f"channel, more than one simulation holds ({MAX_SAMPLES:.3g}); shorten "
            "--duration-s or lower --fs.")
    if speed is not None:
        return
    check_race_speeds(bearing, condition.inner_race_hz, condition.outer_race_hz)
    check_rolling(condition, bearing, duration, defective=defect is not None)
    need = minimum_sample_rate(bearing, condition, defect, params=params)
    if fs <= need:
        raise InvalidParameterError(
            f"--fs {fs:g}: the highest fault line is {need / (2.0 * params.max_harmonic):.4g} "
            f"Hz, and {params.max_harmonic} harmonics of it (--max-harmonic) need --fs above "
            f"{need:.6g} Hz; raise --fs or lower --max-harmonic.")


def _speeds(args: argparse.Namespace) -> tuple[OperatingCondition, Any]:
    """Return the condition (its load; its speeds when constant) and the speed profile.

    The profile is None for constant speeds; ramps ``FROM:TO`` become a profile
    with knots at 0 and ``--duration-s`` (when that is positive: else the duration
    check reports it).
    """
    from ..speed import SpeedProfile  # numpy only

    load = 0.0 if args.load_n is None else args.load_n
    if args.speed_profile is not None:
        if args.inner_rpm is not None or args.outer_rpm is not None:
            raise InvalidParameterError("--speed-profile and --inner-rpm/--outer-rpm both give "
                                        "the race speeds; give one of them.")
        profile = SpeedProfile.from_csv(args.speed_profile)
        from ..model._limits import check_profile_span  # numpy only

        check_profile_span(profile)  # before its mean: knots at 1e300 s overflow it
        inner, outer = profile.mean_hz()
        return OperatingCondition(inner_race_hz=inner, outer_race_hz=outer,
                                  radial_load=load), profile
    if args.inner_rpm is None:
        raise InvalidParameterError("Give the race speeds: --inner-rpm (and --outer-rpm), or "
                                    "--speed-profile.")
    inner, outer = args.inner_rpm, 0.0 if args.outer_rpm is None else args.outer_rpm
    if not isinstance(inner, tuple) and not isinstance(outer, tuple):
        return OperatingCondition.from_rpm(inner, outer, radial_load=load), None
    ramps = [v if isinstance(v, tuple) else (v, v) for v in (inner, outer)]
    condition = OperatingCondition.from_rpm(ramps[0][0], ramps[1][0], radial_load=load)
    if not args.duration_s > 0.0:
        return condition, None
    return condition, SpeedProfile.from_rpm([0.0, args.duration_s], ramps[0], ramps[1])


def run(args: argparse.Namespace) -> int:
    """Simulate and write the recording block by block; print a one-line summary.

    Every argument is checked, and the output path too, before numba and scipy
    are imported; the recording is streamed to the file, so memory does not grow
    with ``--duration-s`` (``cmtool.model.simulate_stream``,
    ``cmtool.io.write_stream``). A run of :data:`LONG_RUN_STEPS` integrator steps or
    more tells its step count, its measured run time and its progress on stderr
    (:class:`RunTimeReport`; not with ``-q``).
    """
    from ..model._defects import LocalizedDefect  # numpy only: no numba or scipy yet
    from ..model._limits import check_inputs

    bearing = bearing_from_args(args)
    condition, speed = _speeds(args)
    if condition.radial_load <= 0.0:
        raise InvalidParameterError("The model needs a radial load: give --load-n > 0.")
    out = recording_output(args.output, overwrite=args.overwrite)
    # --overwrite replaced the speed profile it had read when -o named that file
    check_not_inputs([out], [f for f in (args.speed_profile, args.bearing) if f is not None])
    location = _FAULTS[args.fault or "none"]
    defect = None
    shape = {"--defect-width-mm": args.defect_width_mm, "--defect-depth-mm": args.defect_depth_mm,
             "--defect-position-deg": args.defect_position_deg}
    given = [name for name, value in shape.items() if value is not None]
    # else a healthy bearing would be simulated without a word (a loop over every --fault,
    # none included, may keep its shape options)
    if args.fault is None and given:
        raise InvalidParameterError(f"{given[0]} describes a defect: give --fault too.")
    # the model would record without the path, and the frequency would be silently ignored
    if args.transfer_hz is not None and (args.no_transfer_path or args.paper):
        without = "--no-transfer-path" if args.no_transfer_path else "--paper (no transfer path)"
        raise InvalidParameterError(f"--transfer-hz sets the casing transfer path, which "
                                    f"{without} leaves out: give one of them.")
    if location is not None:
        width = 0.5 if args.defect_width_mm is None else args.defect_width_mm
        position = 0.0 if args.defect_position_deg is None else args.defect_position_deg
        defect = LocalizedDefect(
            location=location, width=width * 1e-3,
            depth=None if args.defect_depth_mm is None else args.defect_depth_mm * 1e-3,
            position=math.radians(math.fmod(position, 360.0)),
        )
        _check_width(defect, bearing, width)
    from ..io import write_stream
    from ..model import simulate_stream

    bar = None
    reporter: RunTimeReport | None = None

    def progress(done: int, total: int) -> None:
        if bar is not None:
            bar.update(done - bar.n)
        if reporter is not None:
            reporter.progress(done, total)

    with _naming_time_step(args.time_step_us):
        params = _params(args)
        _check_squeeze(args, condition, params, bearing)
        _check_rate(args, bearing, condition, defect, params, speed)
        check_inputs(bearing, condition, defect, duration=args.duration_s, fs=args.fs,
                     params=params, speed=speed)
        stream = simulate_stream(bearing, condition, defect, duration=args.duration_s,
                                 fs=args.fs, params=params, rng=args.seed, progress=progress,
                                 speed=speed)
    if show_progress(args):  # after the checks of simulate_stream: none is left open
        from tqdm import tqdm

        bar = tqdm(total=stream.passes * stream.n_samples, unit="sample", unit_scale=True,
                   desc="simulate", leave=False)
    if not args.quiet and stream.integrator_steps >= LONG_RUN_STEPS:
        # tqdm.write prints to stdout unless told: the lines belong with the bar, on stderr
        write = (None if bar is None else
                 lambda line: bar.write(line, file=sys.stderr))  # type: ignore[union-attr]
        reporter = RunTimeReport(stream.integrator_steps, stream.passes, stream.time_step,
                                 args.duration_s, write=write, lines=bar is None)
    template = apply_identity(args, stream.template)
    try:
        path = write_stream(_Identified(stream, template), out, overwrite=args.overwrite,
                            compression="gzip" if args.gzip else None)
    finally:
        if bar is not None:
            bar.close()
    if not args.quiet:  # -q: warnings and errors only
        print(one_line(f"{path}: {template.truth['fault']}, {stream.n_samples} samples at "
                       f"{template.fs:g} Hz (dt {stream.time_step * 1e6:.3g} us)"))
    return 0


class _Identified:
    """A simulation stream whose recording carries the asset/measurement-point flags."""

    def __init__(self, stream: Any, template: Any) -> None:
        self._stream, self.template, self.n_samples = stream, template, stream.n_samples

    def blocks(self) -> Any:
        return self._stream.blocks()


def _duration(seconds: float) -> str:
    """``'2 h 05 min'``, ``'45 min'``, ``'4 min 10 s'`` or ``'40 s'``: no false precision."""
    seconds = max(round(seconds), 0)
    if seconds >= 600:  # to the minute, rounded before the hours are split off
        hours, minutes = divmod(round(seconds / 60), 60)
        return f"{hours} h {minutes:02d} min" if hours else f"{minutes} min"
    minutes, secs = divmod(seconds, 60)
    return f"{minutes} min {secs:02d} s" if minutes else f"{secs} s"


class RunTimeReport:
    """Tell on stderr how long a long simulation will take, and how far it has come.

    Announces the step count at once; after :data:`_WARMUP_S` of blocks (the
    first block excluded: its first kernel call is slower) the run time as
    measured on this machine; then, with ``lines`` (no progress bar), a line
    every :data:`_REPORT_EVERY_S`. The rate is measured, not assumed: it varies
    several-fold with the model options, ``fs`` and the machine's load.

    Parameters
    ----------
    steps, passes : int
        Integrator steps of the whole run, and its passes (2 with sensor noise).
    time_step, duration : float
        Integrator step and simulated length [s].
    write : callable, optional
        Writes one line (a progress bar's ``write``); default: to ``sys.stderr``.
    lines : bool
        Print progress lines (when no progress bar shows it).
    clock : callable
        Monotonic seconds (a fake one in tests).
    """

    def __init__(self, steps: int, passes: int, time_step: float, duration: float, *,
                 write: Callable[[str], Any] | None = None, lines: bool = True,
                 clock: Callable[[], float] = time.monotonic) -> None:
        self._write = write if write is not None else self._print
        self._lines, self._clock = lines, clock
        self._start = clock()
        self._first: tuple[float, int] | None = None  # (time, done) at the first block
        self._estimated = False
        self._next_line = math.inf
        noise = " (twice: sensor noise needs the signal's level first)" if passes > 1 else ""
        count = f"{steps:.3g}".replace("e+0", "e").replace("e+", "e")
        self._write(f"cmtool simulate: {duration:g} s simulated is {count} integrator steps "
                    f"of {time_step * 1e6:.3g} us, with the run-in before t = 0{noise}; "
                    "estimating the run time from the "
                    "first few seconds (Ctrl-C stops the run)")

    @staticmethod
    def _print(line: str) -> None:
        print(line, file=sys.stderr, flush=True)

    def progress(self, done: int, total: int) -> None:
        """Take a ``progress(done, total)`` call of the simulation, in output samples."""
        now = self._clock()
        if self._first is None:
            self._first = (now, done)
            return
        t0, done0 = self._first
        elapsed = now - t0
        if done >= total or elapsed <= 0.0 or done <= done0:
            return
        rate = (done - done0) / elapsed  # output samples per second
        left = (total - done) / rate
        if not self._estimated:
            if elapsed < _WARMUP_S:
                return
            self._estimated = True
            self._next_line = now + _REPORT_EVERY_S
            self._write(f"cmtool simulate: about {_duration(now - self._start + left)} in all, "
                        f"{_duration(left)} from now (measured on the first "
                        f"{_duration(elapsed)})")
        elif self._lines and now >= self._next_line:
            self._next_line = now + _REPORT_EVERY_S
            self._write(f"cmtool simulate: {100.0 * done / total:.0f} % done, about "
                        f"{_duration(left)} left")
