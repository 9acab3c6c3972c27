"""Time-varying speeds of the two races: :class:`SpeedProfile`.

A profile holds the two signed race speeds [rev/s] at a few *knots* (times in
seconds from the recording's first sample). Between knots each speed is
**linear in time**, the natural reading of tacho- or encoder-derived speeds
sampled at a modest rate; beyond the first and last knot it is held constant.
The race phases (revolutions turned since ``t = 0``) integrate that
piecewise-linear speed exactly, in closed form, so a phase is as good as the
speed it comes from, however long the recording.

rpm appears only in :meth:`SpeedProfile.from_rpm` and the ``*_rpm`` helpers.
The profile knows nothing about bearings: the fault phases, which combine the
two race phases, are in :func:`cmtool.bearing.fault_phases`.
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Literal, Self

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ._frozen import FrozenValue, ReadOnlyArrays
from ._validation import (
    check_finite_number,
    check_int,
    check_option,
    invalid,
    is_plain_number,
)
from .exceptions import InvalidParameterError

__all__ = ["RACES", "SpeedProfile", "pulse_speed"]

RACES = ("inner_race", "outer_race")
"""Row names of :meth:`SpeedProfile.speed_at` and :meth:`SpeedProfile.phase_at`."""

Race = Literal["inner_race", "outer_race", "relative"]

_Knots = tuple[NDArray[np.float64], NDArray[np.float64]]


def _not_a_number(value: Any) -> bool:
    """Whether ``value`` is text, a truth value, a complex number or None (which numpy casts)."""
    return value is None or isinstance(value, str | bytes | bool | np.bool_ | complex
                                       | np.complexfloating)


def _float_array(name: str, values: Any) -> NDArray[np.float64]:
    """Return ``values`` as a 1-D float64 array, else raise naming ``name``.

    Text (numpy would read ``["1"]`` as 1.0), booleans, complex numbers and None
    (read as NaN) are refused, as everywhere else a number is asked for.
    """
    try:
        raw = np.asarray(values)
    except (TypeError, ValueError):  # a ragged nesting
        raise invalid(name, "1-D arrays of numbers", type(values).__name__) from None
    # an object array is read element by element: [1.0, "2"] or [0.0, None]
    bad = [v for v in raw.ravel().tolist() if _not_a_number(v)] if raw.dtype.kind == "O" else []
    if bad or raw.dtype.kind in "USbcVMm":
        raise invalid(name, "1-D arrays of numbers (not text, booleans or complex numbers)",
                      f"{bad[0]!r} among the values" if bad else f"values of dtype {raw.dtype}")
    try:
        arr = np.array(raw, dtype=np.float64, ndmin=1)
    except (TypeError, ValueError):
        raise invalid(name, "1-D arrays of numbers", type(values).__name__) from None
    except OverflowError:  # an int beyond float64 was a bare OverflowError
        raise invalid(name, "1-D arrays of numbers", "an integer beyond float64") from None
    if arr.ndim != 1 or arr.size == 0:
        raise invalid(name, "non-empty 1-D arrays", f"an array of shape {arr.shape}")
    return arr


def _check_finite(name: str, values: NDArray[np.float64], times: NDArray[np.float64] | None
                  ) -> None:
    bad = np.flatnonzero(~np.isfinite(values))
    if bad.size:
        k = int(bad[0])
        where = f" at t = {times[k]:.6g} s" if times is not None and np.isfinite(times[k]) else ""
        raise InvalidParameterError(
            f"{name} holds NaN or Inf ({bad.size} value(s); first at index {k}{where}).")


def _check_increasing(name: str, times: NDArray[np.float64]) -> None:
    with np.errstate(over="ignore"):  # -1e308 to 1e308 is an infinite step, and a rise
        steps = np.diff(times)
    bad = np.flatnonzero(~(steps > 0))
    if bad.size:
        k = int(bad[0])
        raise InvalidParameterError(
            f"{name} must be strictly increasing; value {k + 1} ({times[k + 1]:.9g} s) does "
            f"not follow value {k} ({times[k]:.9g} s).")


def _cumulative(times: NDArray[np.float64], speeds: NDArray[np.float64]) -> NDArray[np.float64]:
    """Phase at each knot, zero at the first knot: trapezoids are exact for linear speed."""
    out = np.zeros_like(speeds)
    if times.size > 1:
        np.cumsum(0.5 * (speeds[..., 1:] + speeds[..., :-1]) * np.diff(times), axis=-1,
                  out=out[..., 1:])
    return out


def _fields(line: str) -> list[str]:
    """Return the fields of a CSV line, without the empty ones a trailing comma adds."""
    # spreadsheets export 't_s,inner_rpm,outer_rpm,' and '0,600,0,'
    fields = [f.strip() for f in line.split(",")]
    while len(fields) > 1 and not fields[-1]:
        fields.pop()
    return fields


@dataclass(frozen=True, slots=True, eq=False)
class SpeedProfile(ReadOnlyArrays, FrozenValue):
    """Signed speeds of both races against time, linear between knots.

    Parameters
    ----------
    times : array_like, shape (m,)
        Knot times [s] from the recording's first sample, finite and strictly
        increasing. One knot makes a constant profile.
    inner_race_hz, outer_race_hz : array_like, shape (m,)
        Signed race speeds [rev/s] at the knots (same sign convention as
        :class:`cmtool.OperatingCondition`).

    Notes
    -----
    Between knots ``t_k <= t <= t_{k+1}`` the speed is
    ``f(t) = f_k + s_k (t - t_k)`` with ``s_k = (f_{k+1} - f_k) / (t_{k+1} - t_k)``,
    and outside ``[t_0, t_{m-1}]`` it is held at the end value. The phase
    ``phi(t) = integral_0^t f`` [rev] is evaluated in closed form,
    ``phi(t) = Phi_k + f_k (t - t_k) + s_k (t - t_k)**2 / 2`` with ``Phi_k`` the
    cumulative trapezoids at the knots, so it is exact to rounding for any length.

    A profile is frozen (its arrays read-only) and compares as a value: equal to a
    profile of the same knots, such as its pickled copy, and hashable.

    Examples
    --------
    A run-up of the inner race from 600 to 1200 rpm in 10 s, outer race still:

    >>> p = SpeedProfile.from_rpm([0.0, 10.0], [600.0, 1200.0], [0.0, 0.0])
    >>> print(f"{p.speed_at(5.0)[0] * 60:.1f} rpm, {p.phase_at(10.0)[0]:.2f} rev")
    900.0 rpm, 150.00 rev
    >>> print([f"{v:.1f}" for v in p.mean_hz()])
    ['15.0', '0.0']
    """

    times: NDArray[np.float64]
    inner_race_hz: NDArray[np.float64]
    outer_race_hz: NDArray[np.float64]
    _speeds: NDArray[np.float64] = field(init=False, repr=False)
    _knot_phase: NDArray[np.float64] = field(init=False, repr=False)

    def __post_init__(self) -> None:
        times = _float_array("times", self.times)
        _check_finite("Speed-profile times", times, None)
        speeds = np.empty((2, times.size))
        for row, name in enumerate(("inner_race_hz", "outer_race_hz")):
            values = _float_array(name, getattr(self, name))
            if values.size != times.size:
                raise invalid(name, f"arrays of {times.size} value(s), one per time",
                              f"{values.size} value(s)")
            _check_finite(f"The {RACES[row].replace('_', '-')} speed", values, times)
            speeds[row] = values
        _check_increasing("Speed-profile times", times)
        speeds.setflags(write=False)
        times.setflags(write=False)
        with np.errstate(over="ignore", invalid="ignore"):  # refused below, not warned
            knot_phase = _cumulative(times, speeds)
            # shift so that the phase is zero at t = 0 (the recording's first sample)
            knot_phase -= self._phase_from_knots(times, speeds, knot_phase, np.zeros(1))[:, :1]
        if not np.all(np.isfinite(knot_phase)):
            raise InvalidParameterError(
                f"The speed profile's phase overflows: its knots span {_span_text(times)} at "
                f"speeds up to {np.max(np.abs(speeds)):.3g} Hz, more turns than a float holds.")
        knot_phase.setflags(write=False)
        object.__setattr__(self, "times", times)
        object.__setattr__(self, "inner_race_hz", speeds[0])
        object.__setattr__(self, "outer_race_hz", speeds[1])
        object.__setattr__(self, "_speeds", speeds)
        object.__setattr__(self, "_knot_phase", knot_phase)

    def __hash__(self) -> int:
        # FrozenValue cannot hash arrays; these are read-only, so their bytes are the value
        # (+ 0.0: -0.0 equals 0.0, so it must hash alike)
        return hash((self.times + 0.0).tobytes() + (self._speeds + 0.0).tobytes())

    # constructors ---------------------------------------------------------------

    @classmethod
    def constant(cls, inner_race_hz: float, outer_race_hz: float = 0.0) -> Self:
        """Return a profile of constant speeds [rev/s] (one knot at ``t = 0``).

        Examples
        --------
        >>> p = SpeedProfile.constant(10.0, -4.0)
        >>> print(p.phase_at([0.0, 2.0]).tolist())
        [[0.0, 20.0], [0.0, -8.0]]
        """
        return cls(times=[0.0], inner_race_hz=[check_finite_number("inner_race_hz",
                                                                   inner_race_hz)],
                   outer_race_hz=[check_finite_number("outer_race_hz", outer_race_hz)])

    @classmethod
    def from_rpm(cls, times: ArrayLike, inner_rpm: ArrayLike,
                 outer_rpm: ArrayLike | None = None) -> Self:
        """Build a profile from knot times [s] and signed speeds in rpm.

        ``outer_rpm=None`` is a stationary outer race.
        """
        inner = _float_array("inner_rpm", inner_rpm) / 60.0
        outer = np.zeros_like(inner) if outer_rpm is None else \
            _float_array("outer_rpm", outer_rpm) / 60.0
        n = _float_array("times", times).size
        for name, values in (("inner_rpm", inner), ("outer_rpm", outer)):
            if values.size != n:  # named as given, not as the constructor's rev/s
                raise invalid(name, f"arrays of {n} value(s), one per time",
                              f"{values.size} value(s)")
        return cls(times=times, inner_race_hz=inner, outer_race_hz=outer)

    @classmethod
    def from_races(cls, inner: float | tuple[ArrayLike, ArrayLike],
                   outer: float | tuple[ArrayLike, ArrayLike] = 0.0, *,
                   span: tuple[float, float] | None = None) -> Self:
        """Combine two races known at different times into one profile.

        Parameters
        ----------
        inner, outer : float or (times, speeds)
            A constant speed [rev/s], or knot times [s] and speeds [rev/s] of that
            race alone (linear between them, held beyond them).
        span : (float, float), optional
            Time span [s] of the profile; knots outside it are dropped and both
            ends become knots. Default: where both races have knots.

        Returns
        -------
        SpeedProfile
            Knots at the union of both races' knots, so each race's own
            piecewise-linear speed is reproduced exactly inside the span.

        Examples
        --------
        >>> p = SpeedProfile.from_races(([0.0, 1.0, 2.0], [10.0, 12.0, 14.0]),
        ...                             ([0.0, 2.0], [-5.0, -7.0]))
        >>> print(p.times.tolist(), p.outer_race_hz.tolist())
        [0.0, 1.0, 2.0] [-5.0, -6.0, -7.0]
        """
        races = [_race_knots(name, value) for name, value in (("inner", inner), ("outer", outer))]
        spans = [(t[0], t[-1]) for t, _ in races if t.size > 1]
        if span is None:
            if not spans:
                return cls.constant(float(races[0][1][0]), float(races[1][1][0]))
            lo, hi = max(s[0] for s in spans), min(s[1] for s in spans)
            if not lo < hi:
                raise InvalidParameterError(
                    "The two races' speeds share no time span (inner "
                    f"{_span_text(races[0][0])}, outer {_span_text(races[1][0])}).")
        else:
            lo, hi = _check_span(span)
        knots = np.union1d(races[0][0], races[1][0])
        knots = np.concatenate([[lo], knots[(knots > lo) & (knots < hi)], [hi]])
        return cls(times=knots, inner_race_hz=np.interp(knots, *races[0]),
                   outer_race_hz=np.interp(knots, *races[1]))

    @classmethod
    def from_pulses(cls, inner_pulses: ArrayLike | None, outer_pulses: ArrayLike | None = None,
                    *, pulses_per_rev: int | tuple[int, int] = 1,
                    signs: tuple[float, float] = (1.0, 1.0),
                    span: tuple[float, float] | None = None) -> Self:
        """Build a profile from tachometer (key-phasor) pulse times.

        Parameters
        ----------
        inner_pulses, outer_pulses : array_like or None
            Pulse times [s] of each race, strictly increasing, at least two; None
            is a race standing still.
        pulses_per_rev : int or (int, int), optional
            Pulses per revolution, for both races or per race (default 1).
        signs : (float, float), optional
            Sense of each race, +1 or -1: a tachometer gives the magnitude only.
        span : (float, float), optional
            The recording's time span [s] (first and last sample). Each race's
            first pulse must come no later than one pulse interval after its
            start, and its last pulse no earlier than one interval before its
            end; the speed is held from the outermost estimate to the ends.
            Default: where both tachometers have speed estimates.

        Returns
        -------
        SpeedProfile

        Raises
        ------
        InvalidParameterError
            NaN, non-increasing or too few pulse times, a bad ``pulses_per_rev``
            or sign, or pulses that do not cover ``span``.

        See Also
        --------
        pulse_speed : The speed estimate of one tachometer.

        Examples
        --------
        >>> pulses = np.cumsum(np.full(20, 0.1)) - 0.05   # 10 rev/s, one pulse per rev
        >>> p = SpeedProfile.from_pulses(pulses, span=(0.0, 1.9))
        >>> print(f"{p.speed_at(1.0)[0]:.3f}")
        10.000
        """
        if isinstance(pulses_per_rev, tuple | list):
            if len(pulses_per_rev) != 2:
                raise invalid("pulses_per_rev", "an integer >= 1 or a pair of them",
                              pulses_per_rev)
            per_rev = tuple(pulses_per_rev)
        else:
            per_rev = (pulses_per_rev, pulses_per_rev)
        try:
            sign_pair = tuple(signs)
        except TypeError:
            raise invalid("signs", "pairs of +1 and -1", signs) from None
        if len(sign_pair) != 2 or any(isinstance(v, bool) or v not in (1, -1)
                                      for v in sign_pair):
            raise invalid("signs", "pairs of +1 and -1", signs)
        lohi = None if span is None else _check_span(span)
        races: list[float | _Knots] = []
        for race, pulses, ppr, sign in zip(RACES, (inner_pulses, outer_pulses), per_rev,
                                           sign_pair, strict=True):
            if pulses is None:
                races.append(0.0)
                continue
            label = race.replace("_", "-")
            knots = pulse_speed(pulses, pulses_per_rev=ppr, sign=sign, name=f"{label} pulses")
            if lohi is not None:
                _check_pulses_cover(label, np.asarray(pulses, dtype=np.float64), lohi)
            races.append(knots)
        return cls.from_races(races[0], races[1], span=lohi)

    @classmethod
    def from_csv(cls, path: str | os.PathLike[str]) -> Self:
        r"""Read a profile from a CSV file with columns ``t_s,inner_rpm,outer_rpm``.

        One header line naming the three columns (in any order; ``outer_rpm``
        may be left out for a stationary outer race; no other column is
        allowed), then one knot per line: time [s] from the recording's first
        sample and the signed race speeds [rpm]. Blank lines and lines starting
        with ``#`` are skipped.

        Raises
        ------
        InvalidParameterError
            A missing, unreadable or special file, a missing or unknown column, a value
            that is not a number (the line is named), fewer than one knot, or
            the checks of the constructor (finite values, increasing times).
        TypeError
            A path that is not a str or a path-like object of str.

        Examples
        --------
        >>> import tempfile, pathlib
        >>> f = pathlib.Path(tempfile.mkdtemp()) / "runup.csv"
        >>> _ = f.write_text("t_s,inner_rpm,outer_rpm\n0,4000,-2500\n10,10000,-6250\n")
        >>> p = SpeedProfile.from_csv(f)
        >>> print(p.n_knots, f"{p.speed_at(5.0)[0] * 60:.0f}", f"{p.speed_at(5.0)[1] * 60:.0f}")
        2 7000 -4375
        """
        if not isinstance(path, str | os.PathLike) or not isinstance(os.fspath(path), str):
            # pathlib's "expected str, bytes or os.PathLike object, not NoneType" named no path
            raise TypeError("The speed profile path must be a str or a path-like object of "
                            f"str, not {type(path).__name__}")
        if os.fspath(path) == "":
            # Path('') is '.': the error named a folder no one gave
            raise InvalidParameterError("The speed profile path is empty; give a file name.")
        path = Path(path)
        where = f"speed profile {str(path)!r}"
        try:
            if path.exists() and not path.is_file():
                raise InvalidParameterError(f"Cannot read the {where}: not a regular file.")
            text = path.read_text(encoding="utf-8-sig")  # Excel writes a BOM
        except FileNotFoundError:
            raise InvalidParameterError(f"No such file: the {where}.") from None
        except UnicodeDecodeError as exc:  # its type alone named neither the byte nor the fix
            raise InvalidParameterError(f"Cannot read the {where} as UTF-8 text ({exc}); save "
                                        "it as UTF-8.") from None
        except OSError as exc:
            raise InvalidParameterError(f"Cannot read the {where}: {exc.strerror or exc}.") \
                from None
        rows = [(i, line) for i, line in enumerate(text.splitlines(), start=1)
                if line.strip() and not line.lstrip().startswith("#")]
        if not rows:
            raise InvalidParameterError(f"The {where} is empty; it needs a header "
                                        "t_s,inner_rpm,outer_rpm and one line per knot.")
        header = _fields(rows[0][1].lower())
        missing = [c for c in ("t_s", "inner_rpm") if c not in header]
        if missing or len(set(header)) != len(header):
            raise InvalidParameterError(
                f"The {where} must start with the header t_s,inner_rpm,outer_rpm (outer_rpm "
                f"optional), got {rows[0][1].strip()!r}.")
        unknown = [h for h in header if h not in ("t_s", "inner_rpm", "outer_rpm")]
        if unknown:  # ignored, a misspelt outer_rpm would silently make the outer race still
            raise InvalidParameterError(
                f"The {where} has the unknown column(s) {', '.join(map(repr, unknown))}; its "
                "header is t_s,inner_rpm,outer_rpm (outer_rpm optional), nothing else.")
        if len(rows) < 2:
            raise InvalidParameterError(f"The {where} holds a header but no knot.")
        cols = {name: header.index(name) for name in ("t_s", "inner_rpm", "outer_rpm")
                if name in header}
        values = np.empty((len(rows) - 1, 3))
        for k, (i, line) in enumerate(rows[1:]):
            fields = _fields(line)
            if len(fields) != len(header):
                raise InvalidParameterError(f"Line {i} of the {where} has {len(fields)} "
                                            f"field(s), the header {len(header)}.")
            for j, name in enumerate(("t_s", "inner_rpm", "outer_rpm")):
                if name not in cols:
                    values[k, j] = 0.0
                    continue
                text = fields[cols[name]]
                if is_plain_number(text):  # as the CSV reader: float() takes '6_00' too
                    values[k, j] = float(text)
                else:
                    raise InvalidParameterError(
                        f"Line {i} of the {where}: {name} = {text!r} is not a "
                        "number.")
        try:
            return cls.from_rpm(values[:, 0], values[:, 1], values[:, 2])
        except InvalidParameterError as exc:
            raise InvalidParameterError(f"In the {where}: {exc}") from None

    # evaluation ------------------------------------------------------------------

    @staticmethod
    def _phase_from_knots(times: NDArray[np.float64], speeds: NDArray[np.float64],
                          knot_phase: NDArray[np.float64], t: NDArray[np.float64]
                          ) -> NDArray[np.float64]:
        """Closed-form phase (2, n) at ``t`` (1-D) for the knots given."""
        if times.size == 1:
            return speeds[:, :1] * (t - times[0]) + knot_phase[:, :1]
        k = np.clip(np.searchsorted(times, t, side="right") - 1, 0, times.size - 2)
        dt = np.clip(t, times[0], times[-1]) - times[k]
        before = np.minimum(t - times[0], 0.0)  # the speed is held beyond the ends:
        after = np.maximum(t - times[-1], 0.0)  # the phase grows linearly there
        half_dt2 = 0.5 * dt * dt
        out = np.empty((2, t.size))
        for row in range(2):  # per race, on 1-D tables: fewer and smaller temporaries
            v = speeds[row]
            slope = np.diff(v) / np.diff(times)
            out[row] = knot_phase[row, k] + v[k] * dt + slope[k] * half_dt2
            out[row] += v[0] * before + v[-1] * after
        return out

    def speed_at(self, t: ArrayLike) -> NDArray[np.float64]:
        """Speeds [rev/s] at times ``t`` [s]: shape ``(2, *t.shape)``, rows inner, outer race.

        Linear between knots, held beyond the first and last knot.
        """
        tt = self._times_arg(t)
        out = np.empty((2, tt.size))
        for row in range(2):
            out[row] = np.interp(tt.ravel(), self.times, self._speeds[row])
        return out.reshape((2, *tt.shape))

    def phase_at(self, t: ArrayLike) -> NDArray[np.float64]:
        """Race phases [rev] turned since ``t = 0``: shape ``(2, *t.shape)``.

        The exact integral of :meth:`speed_at`; signed like the speeds. A time at which a
        phase exceeds float64 (1e308 s) is refused.
        """
        tt = self._times_arg(t)
        with np.errstate(over="ignore", invalid="ignore"):  # refused below, not warned
            out = self._phase_from_knots(self.times, self._speeds, self._knot_phase, tt.ravel())
        bad = ~np.isfinite(out)
        if np.any(bad):  # it was inf with numpy's "overflow encountered in multiply"
            at = float(tt.ravel()[np.any(bad, axis=0)][0])
            raise invalid("t", "times [s] at which the race phases are finite (at "
                          f"{at:.3g} s a phase exceeds float64's 1.8e308 revolutions)", at)
        return out.reshape((2, *tt.shape))

    def race_phase(self, race: Race, t: ArrayLike) -> NDArray[np.float64]:
        """Phase [rev] of one race, or of the inner race relative to the outer (``'relative'``)."""
        inner, outer = self.phase_at(t)
        return {"inner_race": inner, "outer_race": outer,
                "relative": inner - outer}[_check_race(race)]

    @staticmethod
    def _times_arg(t: ArrayLike) -> NDArray[np.float64]:
        given = np.asarray(t)
        # numpy casts complex times to their real part (with a warning) and parses text:
        # neither is a time
        if given.dtype.kind not in "iufO":
            raise invalid("t", "real times in s", f"an array of dtype {given.dtype}")
        try:
            tt = np.asarray(given, dtype=np.float64)
        except (TypeError, ValueError):
            raise invalid("t", "arrays of times in s", type(t).__name__) from None
        except OverflowError:  # an int beyond float64 was a bare OverflowError
            raise invalid("t", "finite times in s", "an integer beyond float64") from None
        if not np.all(np.isfinite(tt)):
            raise invalid("t", "finite times in s", "an array holding NaN or Inf")
        return tt

    # summaries -------------------------------------------------------------------

    @property
    def n_knots(self) -> int:
        """Number of knots."""
        return int(self.times.size)

    @property
    def start(self) -> float:
        """Time of the first knot [s]."""
        return float(self.times[0])

    @property
    def stop(self) -> float:
        """Time of the last knot [s]."""
        return float(self.times[-1])

    @property
    def is_constant(self) -> bool:
        """True when neither speed changes."""
        return bool(np.all(self._speeds == self._speeds[:, :1]))

    @property
    def sample_rate(self) -> float | None:
        """Knot rate [Hz] when the knots are ``k / rate`` from ``t = 0``, else None."""
        if self.times.size < 2 or self.times[0] != 0.0:
            return None
        with np.errstate(over="ignore"):  # knots closer than 1 / 1.8e308 s: no float rate
            rate = (self.times.size - 1) / self.times[-1]
        if not np.isfinite(rate):
            return None
        grid = np.arange(self.times.size) / rate
        if np.max(np.abs(self.times - grid)) > 1e-9 / rate:
            return None
        return float(rate)

    def covers(self, start: float, stop: float) -> bool:
        """Whether the knots span ``[start, stop]`` (a one-knot profile spans all time).

        Allows a rounding slack of 1e-9 of the span, so that knots written at
        ``k / fs`` cover samples at ``j / fs_data``.
        """
        if self.times.size == 1:
            return True
        slack = 1e-9 * max(abs(stop - start), 1e-3)
        return bool(self.times[0] <= start + slack and self.times[-1] >= stop - slack)

    def mean_hz(self, start: float | None = None, stop: float | None = None
                ) -> tuple[float, float]:
        """Mean speed of each race [rev/s] over ``[start, stop]`` (default: the knots' span).

        The phase turned divided by the time, so exact for the interpolant; over a span
        whose phase exceeds float64 (1e308 s), the pieces' mean speeds weighted by their
        share of the span.
        """
        lo, hi = self._interval(start, stop)
        if hi == lo:
            inner, outer = self.speed_at(lo)
            return float(inner), float(outer)
        with np.errstate(over="ignore", invalid="ignore"):  # overflow: the pieces below
            phase = self._phase_from_knots(self.times, self._speeds, self._knot_phase,
                                           np.array([lo, hi]))
            turned = np.diff(phase, axis=-1)[:, 0] / (hi - lo)
        if not np.all(np.isfinite(turned)):  # it was inf with an overflow warning
            # halves: 1e308 - (-1e308) overflows; each piece's share is at most 1
            knots = np.concatenate([[lo], self.times[(self.times > lo) & (self.times < hi)],
                                    [hi]])
            share = (0.5 * knots[1:] - 0.5 * knots[:-1]) / (0.5 * hi - 0.5 * lo)
            v = self.speed_at(knots)
            turned = np.sum((0.5 * v[:, 1:] + 0.5 * v[:, :-1]) * share, axis=-1)
        return float(turned[0]), float(turned[1])

    def speed_range(self, start: float | None = None, stop: float | None = None
                    ) -> tuple[tuple[float, float], tuple[float, float]]:
        """``((min, max) inner, (min, max) outer)`` speed [rev/s] over ``[start, stop]``.

        The extremes of a piecewise-linear speed lie at knots or at the ends.
        """
        lo, hi = self._interval(start, stop)
        inside = self.times[(self.times > lo) & (self.times < hi)]
        values = self.speed_at(np.concatenate([[lo, hi], inside]))
        return ((float(values[0].min()), float(values[0].max())),
                (float(values[1].min()), float(values[1].max())))

    def sign_changes(self, race: Race = "inner_race", start: float | None = None,
                     stop: float | None = None) -> NDArray[np.float64]:
        """Return the times [s] at which a race's speed (or the relative speed) changes sign.

        A speed that touches zero and turns back does not change sign; one that
        passes through zero does, at the first time it reaches zero. With
        ``start`` and ``stop``, only the changes strictly between them.

        Examples
        --------
        >>> p = SpeedProfile(times=[0.0, 1.0, 2.0], inner_race_hz=[5.0, -5.0, -5.0],
        ...                  outer_race_hz=[1.0, 1.0, 1.0])
        >>> print(p.sign_changes("inner_race").tolist(), p.changes_sign)
        [0.5] True
        >>> print(p.sign_changes("inner_race", 0.5, 2.0).tolist())
        []
        """
        race = _check_race(race)
        v = {"inner_race": self._speeds[0], "outer_race": self._speeds[1],
             "relative": self._speeds[0] - self._speeds[1]}[race]
        nonzero = np.flatnonzero(v != 0)
        flips = nonzero[1:][np.sign(v[nonzero[1:]]) != np.sign(v[nonzero[:-1]])]
        out = []
        for b in flips:
            a = nonzero[np.searchsorted(nonzero, b) - 1]
            if b - a > 1:  # zero knots in between: it reaches zero at the first of them
                out.append(self.times[a + 1])
            else:
                out.append(self.times[a] - v[a] * (self.times[b] - self.times[a]) / (v[b] - v[a]))
        times = np.asarray(out, dtype=np.float64)
        if start is None and stop is None:
            return times
        lo, hi = self._interval(start, stop)
        return times[(times > lo) & (times < hi)]

    @property
    def changes_sign(self) -> bool:
        """True when either race's speed changes sign (allowed, but worth stating)."""
        return any(self.sign_changes(r).size for r in RACES)

    def between(self, start: float, stop: float) -> SpeedProfile:
        """Return the profile on ``[start, stop]``, re-based so that ``start`` is ``t = 0``.

        Both ends become knots; the phases of the result are zero at ``start``.
        """
        lo, hi = _check_span((start, stop))
        if self.times.size == 1:
            return self
        inside = self.times[(self.times > lo) & (self.times < hi)]
        knots = np.concatenate([[lo], inside, [hi]])
        inner, outer = self.speed_at(knots)
        return SpeedProfile(times=knots - lo, inner_race_hz=inner, outer_race_hz=outer)

    def _interval(self, start: float | None, stop: float | None) -> tuple[float, float]:
        lo = self.start if start is None else check_finite_number("start", start)
        hi = self.stop if stop is None else check_finite_number("stop", stop)
        if hi < lo:
            raise invalid("stop", f"times >= start = {lo:g} s", hi)
        return lo, hi

    def to_dict(self) -> dict[str, Any]:
        """Return a JSON-safe dict: knots, means and ranges [rev/s], sign changes [s]."""
        return {
            "times_s": self.times.tolist(),
            "inner_race_hz": self.inner_race_hz.tolist(),
            "outer_race_hz": self.outer_race_hz.tolist(),
            "mean_hz": list(self.mean_hz()),
            "range_hz": [list(r) for r in self.speed_range()],
            "sign_changes_s": {r: self.sign_changes(r).tolist() for r in RACES},
        }

    def __repr__(self) -> str:
        # start -> end, not min..max: a range showed a run-down like a run-up
        return (f"<SpeedProfile {self.n_knots} knot(s) {self.start:g}-{self.stop:g} s, inner "
                f"{course_rpm(self._speeds[0])}, outer {course_rpm(self._speeds[1])}>")


def course_rpm(knots: NDArray[np.float64]) -> str:
    """Return a race's speed [rpm] from its first knot to its last, extremes if it turns back.

    Examples
    --------
    >>> course_rpm(np.array([5.0, 15.0, 10.0]))
    '300 -> 600 rpm (min 300, max 900)'
    """
    with np.errstate(over="ignore"):  # beyond 3e306 rev/s: inf rpm, as a float says it
        rpm = knots * 60
    if np.all(rpm == rpm[0]):
        return f"{rpm[0]:g} rpm"
    text = f"{rpm[0]:g} -> {rpm[-1]:g} rpm"
    steps = np.diff(rpm)
    if np.all(steps >= 0) or np.all(steps <= 0):
        return text
    return f"{text} (min {rpm.min():g}, max {rpm.max():g})"


def _check_race(race: Any) -> str:
    # check_option: an array was compared element by element ("truth value is ambiguous")
    return check_option("race", race, ("inner_race", "outer_race", "relative"))


def _check_span(span: Any) -> tuple[float, float]:
    try:
        lo, hi = span
    except (TypeError, ValueError):
        raise invalid("span", "pairs (start, stop) of times in s", span) from None
    lo = check_finite_number("span", lo)
    hi = check_finite_number("span", hi)
    if not hi > lo:
        raise invalid("span", "pairs (start, stop) with stop > start", span)
    return lo, hi


def _span_text(times: NDArray[np.float64]) -> str:
    return f"{times[0]:.6g}-{times[-1]:.6g} s" if times.size > 1 else "constant"


def _race_knots(name: str, value: Any) -> _Knots:
    """Return (times, speeds) of one race; a constant becomes one knot at t = 0."""
    if isinstance(value, tuple | list) and len(value) == 2:
        times = _float_array(f"{name} times", value[0])
        speeds = _float_array(f"{name} speeds", value[1])
        if times.size != speeds.size:
            raise invalid(f"{name} speeds", f"arrays of {times.size} value(s), one per time",
                          f"{speeds.size} value(s)")
        _check_finite(f"The {name}-race times", times, None)
        _check_finite(f"The {name}-race speed", speeds, times)
        _check_increasing(f"The {name}-race times", times)
        return times, speeds
    speed = check_finite_number(name, value)
    return np.zeros(1), np.array([speed])


def pulse_speed(pulses: ArrayLike, *, pulses_per_rev: int = 1, sign: float = 1.0,
                name: str = "pulses") -> _Knots:
    """Speed of a race from its tachometer pulse times.

    Parameters
    ----------
    pulses : array_like, shape (n,)
        Pulse times [s], finite and strictly increasing, ``n >= 2``.
    pulses_per_rev : int, optional
        Pulses per revolution (default 1).
    sign : {1, -1}, optional
        Sense of rotation; the pulses give only the magnitude.
    name : str, optional
        Name of the pulses in error messages.

    Returns
    -------
    times, speeds : ndarray, shape (n - 1,)
        Knots at the midpoints of consecutive pulses, with the speed
        ``sign / (pulses_per_rev * interval)`` [rev/s]. The mean speed over an
        interval is the speed at its midpoint exactly when the speed is linear in
        time, so a constant-acceleration run-up is reproduced without error.

    Examples
    --------
    >>> t, f = pulse_speed([0.0, 0.1, 0.2, 0.3], pulses_per_rev=2, sign=-1)
    >>> print(t.round(3).tolist(), f.round(3).tolist())
    [0.05, 0.15, 0.25] [-5.0, -5.0, -5.0]
    """
    times = _float_array(name, pulses)
    _check_finite(name.capitalize(), times, None)
    if times.size < 2:
        raise invalid(name, "at least 2 pulse times", f"{times.size} pulse time(s)")
    _check_increasing(name.capitalize(), times)
    ppr = check_int("pulses_per_rev", pulses_per_rev, minimum=1)
    if isinstance(sign, bool) or sign not in (1, -1):
        raise invalid("sign", "+1 and -1", sign)
    with np.errstate(over="ignore", divide="ignore"):  # said below, by the pulses' name
        intervals = np.diff(times)  # an infinite one is a speed of 0
        speeds = float(sign) / (ppr * intervals)
    beyond = np.flatnonzero(~np.isfinite(speeds))
    if beyond.size:  # it was a RuntimeWarning, then "speed holds NaN or Inf"
        k = int(beyond[0])
        raise InvalidParameterError(
            f"{name.capitalize()} value {k} ({times[k]:g} s) and value {k + 1} "
            f"({times[k + 1]:g} s) are too close: the speed 1 / (pulses_per_rev x their "
            "interval) is beyond the largest float64.")
    # halves first: the sum of two times near 1e308 overflows (halving is exact, so the
    # midpoints are those of 0.5 * (a + b) wherever that is finite)
    return 0.5 * times[1:] + 0.5 * times[:-1], speeds


def _check_pulses_cover(label: str, pulses: NDArray[np.float64], span: Sequence[float]) -> None:
    """Each end of ``span`` lies within one pulse interval of the nearest pulse."""
    lo, hi = span
    with np.errstate(over="ignore"):  # an infinite interval covers any span
        first, last = pulses[1] - pulses[0], pulses[-1] - pulses[-2]
    if pulses[0] - lo > first:
        raise InvalidParameterError(
            f"The {label} pulses do not cover the recording: the first pulse comes "
            f"{pulses[0] - lo:.6g} s after its start, more than one pulse interval "
            f"({first:.6g} s).")
    if hi - pulses[-1] > last:
        raise InvalidParameterError(
            f"The {label} pulses do not cover the recording: the last pulse comes "
            f"{hi - pulses[-1]:.6g} s before its end, more than one pulse interval "
            f"({last:.6g} s).")
