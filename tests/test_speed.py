"""SpeedProfile: interpolation, exact phases, summaries, constructors and bad input."""

import functools
import warnings

import numpy as np
import pytest
from scipy.integrate import quad

from cmtool import InvalidParameterError
from cmtool.speed import SpeedProfile, pulse_speed


@pytest.fixture
def profile():
    # a ramp, a plateau and a decelerating counter-rotating outer race, irregular knots
    return SpeedProfile(times=[0.0, 0.7, 2.0, 3.1, 5.0],
                        inner_race_hz=[10.0, 16.0, 16.0, 12.0, 20.0],
                        outer_race_hz=[-5.0, -6.0, -9.5, -9.5, -4.0])


def test_speed_is_linear_between_knots_and_held_beyond(profile):
    t = np.array([-1.0, 0.0, 0.35, 2.55, 5.0, 7.0])
    inner, outer = profile.speed_at(t)
    np.testing.assert_allclose(inner, [10.0, 10.0, 13.0, 14.0, 20.0, 20.0], rtol=1e-15)
    np.testing.assert_allclose(outer, [-5.0, -5.0, -5.5, -9.5, -4.0, -4.0], rtol=1e-15)


def test_phase_is_the_exact_integral_of_the_speed(profile):
    # reference: adaptive quadrature of the interpolant, breakpoints at the knots
    for t in (-0.5, 0.3, 0.7, 1.234567, 3.1, 4.99, 6.5):
        for row in range(2):
            ref, _ = quad(lambda s, r=row: profile.speed_at(s)[r], 0.0, t,
                          points=[k for k in profile.times if min(0, t) < k < max(0, t)],
                          epsabs=1e-13, epsrel=1e-13)
            assert profile.phase_at(t)[row] == pytest.approx(ref, rel=1e-12, abs=1e-12)


def test_phase_is_zero_at_recording_start_even_with_knots_before_it():
    p = SpeedProfile(times=[-2.0, 3.0], inner_race_hz=[5.0, 10.0], outer_race_hz=[0.0, 0.0])
    assert p.phase_at(0.0)[0] == 0.0
    # from -2 to 0 the speed goes 5 -> 7: 12 rev before t = 0
    assert p.phase_at(-2.0)[0] == pytest.approx(-12.0, rel=1e-15)


def test_phase_of_a_long_run_keeps_full_precision():
    # one hour at 51.2 kHz worth of time, 1 Hz knots: float64 phases exact to ~1e-9 rev
    t = np.arange(3601.0)
    f = 100.0 + 10.0 * np.sin(t / 60.0)
    p = SpeedProfile(times=t, inner_race_hz=f, outer_race_hz=np.zeros_like(f))
    trapezoids = np.concatenate([[0.0], np.cumsum(0.5 * (f[1:] + f[:-1]))])
    np.testing.assert_allclose(p.phase_at(t)[0], trapezoids, rtol=0, atol=1e-9)


def test_constant_profile_phase_is_speed_times_time():
    p = SpeedProfile.constant(13.25, -7.5)
    t = np.linspace(-3.0, 50.0, 101)
    np.testing.assert_allclose(p.phase_at(t), [13.25 * t, -7.5 * t], rtol=1e-15, atol=0)
    assert p.is_constant and p.covers(-1e9, 1e9)
    assert p.mean_hz(0.0, 10.0) == pytest.approx((13.25, -7.5), rel=1e-15)


def test_vectorised_shapes(profile):
    t = np.linspace(0, 5, 12).reshape(3, 4)
    assert profile.speed_at(t).shape == (2, 3, 4)
    assert profile.phase_at(t).shape == (2, 3, 4)
    assert profile.phase_at(1.0).shape == (2,)
    np.testing.assert_array_equal(profile.race_phase("relative", t),
                                  profile.phase_at(t)[0] - profile.phase_at(t)[1])


def test_mean_and_range(profile):
    inner, outer = profile.mean_hz(0.0, 5.0)
    turned = profile.phase_at(5.0)
    assert (inner, outer) == pytest.approx(tuple(turned / 5.0), rel=1e-15)
    assert profile.speed_range() == ((10.0, 20.0), (-9.5, -4.0))
    # a sub-interval: extremes at its ends or at knots inside it
    (imin, imax), (omin, omax) = profile.speed_range(0.35, 2.55)
    assert (imin, imax) == pytest.approx((13.0, 16.0))
    assert (omin, omax) == pytest.approx((-9.5, -5.5))


def test_sign_changes_are_detected_and_located():
    p = SpeedProfile(times=[0.0, 1.0, 2.0, 3.0, 4.0, 5.0],
                     inner_race_hz=[4.0, -4.0, -2.0, 0.0, 0.0, 3.0],
                     outer_race_hz=[1.0, 1.0, 0.0, 1.0, 1.0, 1.0])
    np.testing.assert_allclose(p.sign_changes("inner_race"), [0.5, 3.0])
    assert p.sign_changes("outer_race").size == 0  # touches zero, turns back
    # relative speed 3, -5, -2, -1, -1, 2
    np.testing.assert_allclose(p.sign_changes("relative"), [0.375, 4.0 + 1.0 / 3.0])
    assert p.changes_sign
    assert not SpeedProfile.from_rpm([0, 1], [100, 200], [-50, -60]).changes_sign


def test_between_rebases_time_and_phase(profile):
    part = profile.between(1.0, 4.0)
    t = np.linspace(0.0, 3.0, 31)
    np.testing.assert_allclose(part.speed_at(t), profile.speed_at(t + 1.0), rtol=1e-14)
    np.testing.assert_allclose(part.phase_at(t),
                               profile.phase_at(t + 1.0) - profile.phase_at(1.0)[:, None],
                               rtol=0, atol=1e-12)
    assert (part.start, part.stop) == (0.0, 3.0)


def test_covers_and_sample_rate():
    p = SpeedProfile(times=np.arange(101) / 10.0, inner_race_hz=np.full(101, 5.0),
                     outer_race_hz=np.zeros(101))
    assert p.sample_rate == pytest.approx(10.0, rel=1e-12)
    assert p.covers(0.0, 10.0) and not p.covers(0.0, 10.01) and not p.covers(-0.1, 5.0)
    assert SpeedProfile(times=[0.0, 1.0, 3.0], inner_race_hz=[1, 2, 3],
                        outer_race_hz=[0, 0, 0]).sample_rate is None
    assert SpeedProfile.constant(3.0).sample_rate is None


def test_from_rpm_converts_at_the_edge():
    p = SpeedProfile.from_rpm([0.0, 2.0], [600.0, 1200.0])
    np.testing.assert_allclose(p.inner_race_hz, [10.0, 20.0], rtol=1e-15)
    np.testing.assert_array_equal(p.outer_race_hz, [0.0, 0.0])


def test_from_races_reproduces_each_race_exactly():
    ti, fi = np.array([0.0, 0.4, 1.3, 2.0]), np.array([10.0, 12.0, 11.0, 15.0])
    to, fo = np.array([-0.1, 1.0, 2.5]), np.array([-3.0, -4.0, -2.0])
    p = SpeedProfile.from_races((ti, fi), (to, fo))
    assert (p.start, p.stop) == (0.0, 2.0)  # where both races are known
    t = np.linspace(0.0, 2.0, 201)
    np.testing.assert_allclose(p.speed_at(t)[0], np.interp(t, ti, fi), rtol=1e-14)
    np.testing.assert_allclose(p.speed_at(t)[1], np.interp(t, to, fo), rtol=1e-14)
    q = SpeedProfile.from_races((ti, fi), -2.5, span=(0.0, 3.0))
    assert (q.start, q.stop) == (0.0, 3.0)
    np.testing.assert_array_equal(q.outer_race_hz, -2.5)
    assert SpeedProfile.from_races(4.0, 1.0).is_constant


def test_pulse_speed_is_exact_for_a_linear_ramp():
    # phase of f(t) = 10 + 2 t is 10 t + t^2; pulse k (ppr 3) where the phase is k / 3
    k = np.arange(200)
    pulses = (-10.0 + np.sqrt(100.0 + 4.0 * k / 3.0)) / 2.0
    t, f = pulse_speed(pulses, pulses_per_rev=3)
    np.testing.assert_allclose(f, 10.0 + 2.0 * t, rtol=1e-9)
    _, neg = pulse_speed(pulses, pulses_per_rev=3, sign=-1)
    np.testing.assert_array_equal(neg, -f)


def test_from_pulses_builds_both_races_and_checks_coverage():
    inner = np.arange(0.02, 2.0, 0.05)   # 20 rev/s at 1 pulse per rev
    outer = np.arange(0.01, 2.0, 0.125)  # 4 rev/s at 2 pulses per rev
    p = SpeedProfile.from_pulses(inner, outer, pulses_per_rev=(1, 2), signs=(1, -1),
                                 span=(0.0, 1.99))
    assert (p.start, p.stop) == (0.0, 1.99)
    np.testing.assert_allclose(p.speed_at([0.0, 1.0, 1.99]), [[20.0] * 3, [-4.0] * 3],
                               rtol=1e-9)
    still = SpeedProfile.from_pulses(inner, None, span=(0.0, 1.99))
    np.testing.assert_array_equal(still.outer_race_hz, 0.0)


BAD_PROFILES = {
    "nan speed": (dict(times=[0, 1, 2], inner_race_hz=[1, np.nan, 1], outer_race_hz=[0, 0, 0]),
                  r"inner-race speed holds NaN or Inf .*index 1 at t = 1 s"),
    "inf outer": (dict(times=[0, 1], inner_race_hz=[1, 1], outer_race_hz=[0, np.inf]),
                  "outer-race speed holds NaN or Inf"),
    "nan time": (dict(times=[0, np.nan], inner_race_hz=[1, 1], outer_race_hz=[0, 0]),
                 "times holds NaN or Inf"),
    "repeated time": (dict(times=[0, 1, 1], inner_race_hz=[1, 1, 1], outer_race_hz=[0, 0, 0]),
                      "strictly increasing; value 2"),
    "decreasing time": (dict(times=[0, 2, 1], inner_race_hz=[1, 1, 1],
                             outer_race_hz=[0, 0, 0]), "strictly increasing"),
    "length mismatch": (dict(times=[0, 1], inner_race_hz=[1, 1, 1], outer_race_hz=[0, 0]),
                        "'inner_race_hz' parameter.*2 value"),
    "empty": (dict(times=[], inner_race_hz=[], outer_race_hz=[]), "non-empty 1-D"),
    "2-D": (dict(times=[[0, 1]], inner_race_hz=[1, 1], outer_race_hz=[0, 0]), "1-D"),
    "text": (dict(times=["a"], inner_race_hz=[1], outer_race_hz=[0]), "'times' parameter"),
    # its phase overflowed to inf with a RuntimeWarning; now one error, no warning
    "phase overflow": (dict(times=[0, 1e308], inner_race_hz=[16.7, 16.7], outer_race_hz=[0, 0]),
                       "phase overflows"),
}


@pytest.mark.parametrize("kwargs, match", BAD_PROFILES.values(), ids=BAD_PROFILES.keys())
@pytest.mark.filterwarnings("error::RuntimeWarning")
def test_bad_profiles_are_refused_with_one_line(kwargs, match):
    with pytest.raises(InvalidParameterError, match=match) as info:
        SpeedProfile(**kwargs)
    assert "\n" not in str(info.value)


BAD_PULSES = {
    "nan pulse": (([0.0, np.nan, 0.2], None), {}, "pulses holds NaN or Inf"),
    "non-increasing": (([0.0, 0.1, 0.1, 0.3], None), {}, "Inner-race pulses must be strictly"),
    "decreasing outer": (([0.0, 0.1], [0.3, 0.2]), {}, "Outer-race pulses must be strictly"),
    "one pulse": (([0.5], None), {}, "at least 2 pulse times"),
    "bad ppr": (([0.0, 0.1], None), {"pulses_per_rev": 0}, "'pulses_per_rev'"),
    "ppr triple": (([0.0, 0.1], None), {"pulses_per_rev": (1, 2, 3)}, "'pulses_per_rev'"),
    "bad sign": (([0.0, 0.1], None), {"signs": (1, 0.5)}, "'signs'"),
    "late first pulse": ((np.arange(0.5, 2.0, 0.1), None), {"span": (0.0, 1.95)},
                         "first pulse comes 0.5 s after its start"),
    "early last pulse": ((np.arange(0.0, 1.0, 0.1), None), {"span": (0.0, 2.0)},
                         "last pulse comes 1.1 s before its end"),
    "bad span": (([0.0, 0.1], None), {"span": (1.0, 0.0)}, "'span'"),
    "disjoint races": (([0.0, 0.1, 0.2], [5.0, 5.1, 5.2]), {}, "share no time span"),
}


@pytest.mark.parametrize("pulses, kwargs, match", BAD_PULSES.values(), ids=BAD_PULSES.keys())
def test_bad_pulses_are_refused_with_one_line(pulses, kwargs, match):
    with pytest.raises(InvalidParameterError, match=match) as info:
        SpeedProfile.from_pulses(*pulses, **kwargs)
    assert "\n" not in str(info.value)


def test_bad_evaluation_times_and_intervals(profile):
    with pytest.raises(InvalidParameterError, match="'t' parameter"):
        profile.phase_at([0.0, np.nan])
    # numpy would take the real part of a complex time (with a warning) and parse text
    for t in (np.array([1 + 3j]), np.array([1j]), "1.0", [True]):
        with pytest.raises(InvalidParameterError, match="real times in s"):
            profile.speed_at(t)
        with pytest.raises(InvalidParameterError, match="real times in s"):
            profile.phase_at(t)
    with pytest.raises(InvalidParameterError, match="'stop' parameter"):
        profile.mean_hz(3.0, 1.0)
    with pytest.raises(InvalidParameterError, match="'race' parameter"):
        profile.sign_changes("cage")


def test_profile_is_immutable(profile):
    with pytest.raises(ValueError, match="read-only"):
        profile.inner_race_hz[0] = 1.0
    with pytest.raises(AttributeError):
        profile.times = np.zeros(3)


def test_to_dict_is_json_safe(profile):
    import json

    d = json.loads(json.dumps(profile.to_dict()))
    assert d["range_hz"] == [[10.0, 20.0], [-9.5, -4.0]]
    assert set(d["sign_changes_s"]) == {"inner_race", "outer_race"}


def test_a_profile_written_by_excel_with_a_byte_order_mark_is_read(tmp_path):
    path = tmp_path / "runup.csv"
    path.write_bytes("\ufefft_s,inner_rpm,outer_rpm\n0,600,0\n10,1200,0\n".encode())
    p = SpeedProfile.from_csv(path)
    assert p.n_knots == 2 and p.speed_at(5.0)[0] == pytest.approx(15.0)


def test_a_profile_with_an_unknown_column_is_refused(tmp_path):
    path = tmp_path / "runup.csv"
    path.write_text("t_s,inner_rpm,outer_rpm,load_n\n0,600,0,1\n10,1200,0,1\n")
    with pytest.raises(InvalidParameterError, match=r"has the unknown column\(s\) 'load_n'; its "
                                                    r"header is t_s,inner_rpm,outer_rpm"):
        SpeedProfile.from_csv(path)


def test_a_trailing_comma_from_a_spreadsheet_is_read(tmp_path):
    path = tmp_path / "speed.csv"
    path.write_text("t_s,inner_rpm,outer_rpm,\n0,600,0,\n1,1200,0,\n")
    prof = SpeedProfile.from_csv(path)
    np.testing.assert_allclose(prof.inner_race_hz, [10.0, 20.0])


@pytest.mark.parametrize("field, value", [
    ("times", ["0", "1"]), ("inner_race_hz", ["10", "12"]), ("outer_race_hz", np.array(["0", "0"])),
    ("times", [False, True]), ("inner_race_hz", [10.0, None]), ("outer_race_hz", [0.0, 1j]),
    ("inner_race_hz", None),
])
def test_numbers_written_as_text_or_other_non_numbers_are_refused(field, value):
    # numpy reads ["1"] as 1.0, True as 1 and None as NaN: none is a number given
    kwargs = dict(times=[0.0, 1.0], inner_race_hz=[10.0, 12.0], outer_race_hz=[0.0, 0.0])
    kwargs[field] = value
    with pytest.raises(InvalidParameterError, match=f"'{field}' parameter.*numbers"):
        SpeedProfile(**kwargs)


@pytest.mark.parametrize("kwargs, name", [
    (dict(inner_rpm=[600.0, 900.0], outer_rpm=0.0), "outer_rpm"),
    (dict(inner_rpm=[600.0], outer_rpm=[0.0, 0.0]), "inner_rpm"),
])
def test_from_rpm_names_the_rpm_argument_of_the_wrong_length(kwargs, name):
    with pytest.raises(InvalidParameterError, match=f"'{name}' parameter.*2 value"):
        SpeedProfile.from_rpm([0.0, 1.0], **kwargs)


@pytest.mark.parametrize("raw, byte", [
    (b"t_s,inner_rpm,outer_rpm\n0,600,0\n10,1200,\xb2\n", "0xb2"),  # Latin-1 superscript 2
    ("t_s,inner_rpm\n0,600\n".encode("utf-16"), "0xff"),  # Excel's 'Unicode text'
], ids=["latin-1", "utf-16"])
def test_a_profile_that_is_not_utf8_is_refused_naming_the_byte(tmp_path, raw, byte):
    # the message was "Cannot read the speed profile '...': UnicodeDecodeError."
    path = tmp_path / "speeds.csv"
    path.write_bytes(raw)
    with pytest.raises(InvalidParameterError, match=f"as UTF-8 text .*byte {byte} in position "
                                                    ".*; save it as UTF-8"):
        SpeedProfile.from_csv(path)


def test_pulses_too_close_for_a_float_speed_are_named_without_a_warning():
    # numpy warned "overflow encountered in divide" on stderr, then the profile was said to
    # hold NaN or Inf, which neither the pulses nor a file's /tacho held
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        with pytest.raises(InvalidParameterError, match=r"^Inner-race pulses value 1 \(1e-310 s\) "
                                                        r"and value 2 \(2e-310 s\) are too "
                                                        r"close: the speed 1 / \(pulses_per_rev "
                                                        r"x their interval\) is beyond the "
                                                        r"largest float64\.$"):
            SpeedProfile.from_pulses([-0.1, 1e-310, 2e-310, 0.1])
        with pytest.raises(InvalidParameterError, match=r"^Tacho value 0 \(0 s\) and value 1 "
                                                        r"\(4\.94066e-324 s\) are too close"):
            pulse_speed([0.0, 5e-324, 1.0], name="tacho")


def test_times_whose_step_overflows_give_no_warning():
    # numpy's "RuntimeWarning: overflow encountered in subtract" came before the refusal
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        with pytest.raises(InvalidParameterError, match="phase overflows"):
            SpeedProfile(times=[-1e308, 1e308], inner_race_hz=[10.0, 10.0],
                         outer_race_hz=[0.0, 0.0])
        # two pulses an infinite interval apart: a race at rest over any span
        still = SpeedProfile.from_pulses([-1e308, 1e308], span=(0.0, 1.0))
    assert still.speed_range() == ((0.0, 0.0), (0.0, 0.0))


def test_an_empty_profile_path_is_refused_as_empty():
    # Path('') is '.': "Cannot read the speed profile '.': not a regular file."
    with pytest.raises(InvalidParameterError, match=r"^The speed profile path is empty; give a "
                                                    r"file name\.$"):
        SpeedProfile.from_csv("")


@pytest.mark.parametrize("field", ["6_00", "\u0666\u0660\u0660", "\uff16\uff10\uff10"])
def test_a_profile_number_the_csv_reader_refuses_is_refused(tmp_path, field):
    # float() read '6_00' as 600 rpm and Arabic-Indic digits as digits, which read_csv and
    # the command line's number options refuse
    path = tmp_path / "speeds.csv"
    path.write_text(f"t_s,inner_rpm\n0,{field}\n", encoding="utf-8")
    with pytest.raises(InvalidParameterError, match=f"Line 2 of .*: inner_rpm = {field!r} is not "
                                                    "a number"):
        SpeedProfile.from_csv(path)


def test_a_profile_number_with_blanks_around_it_is_still_read(tmp_path):
    path = tmp_path / "speeds.csv"
    path.write_text("t_s,inner_rpm\n 0 , 600 \n")
    assert SpeedProfile.from_csv(path).inner_race_hz[0] == 10.0


def test_pulse_midpoints_near_the_largest_float_are_finite_and_give_no_warning():
    # the midpoints summed two times first: 'overflow encountered in add', midpoints inf,
    # and from_pulses then said the times held NaN or Inf, which the pulses did not
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        t, speeds = pulse_speed([1e308, 1.5e308, 1.7e308])
    assert np.array_equal(t, [1.25e308, 1.6e308])
    assert np.allclose(speeds, [1 / 0.5e308, 1 / 0.2e308], rtol=1e-12)
    rng = np.random.default_rng(3)  # elsewhere the midpoints are those of 0.5 (a + b)
    times = np.cumsum(rng.uniform(1e-3, 1.0, 1000))
    assert np.array_equal(pulse_speed(times)[0], 0.5 * (times[1:] + times[:-1]))


def test_repr_shows_each_speed_from_start_to_end():
    # a min..max range ("outer -900..-300 rpm") showed a run-down like a run-up
    down = SpeedProfile.from_rpm([0.0, 10.0], [300.0, 900.0], [-300.0, -900.0])
    assert repr(down) == ("<SpeedProfile 2 knot(s) 0-10 s, inner 300 -> 900 rpm, "
                          "outer -300 -> -900 rpm>")
    up_down = SpeedProfile.from_rpm([0.0, 5.0, 10.0], [300.0, 900.0, 600.0], [0.0, 0.0, 0.0])
    assert repr(up_down) == ("<SpeedProfile 3 knot(s) 0-10 s, inner 300 -> 600 rpm "
                             "(min 300, max 900), outer 0 rpm>")
    assert repr(SpeedProfile.constant(10.0, -4.0)) == (
        "<SpeedProfile 1 knot(s) 0-0 s, inner 600 rpm, outer -240 rpm>")


@pytest.mark.parametrize("t", [1e308, [0.0, 1.0, 1e308], -1e308])
def test_a_time_whose_phase_overflows_is_refused_without_a_warning(t):
    # phase_at(1e308) returned inf with numpy's "overflow encountered in multiply"
    for p in (SpeedProfile.constant(10.0, -4.0),
              SpeedProfile.from_rpm([0.0, 10.0], [300.0, 900.0], [0.0, -60.0])):
        with warnings.catch_warnings():
            warnings.simplefilter("error")
            for call in (p.phase_at, functools.partial(p.race_phase, "relative")):
                with pytest.raises(InvalidParameterError,
                                   match=r"'t' parameter.*at [-]?1e\+308 s a phase exceeds "
                                         r"float64"):
                    call(t)
    assert SpeedProfile.constant(10.0).phase_at(1e300)[0] == 1e301  # finite: as before


@pytest.mark.parametrize(("start", "stop", "inner"), [(0.0, 1e308, 15.0), (-1e308, 1e308, 10.0),
                                                     (-1e308, 5.0, 5.0)])
def test_the_mean_over_a_span_whose_phase_overflows_is_still_the_mean(start, stop, inner):
    # mean_hz(0, 1e308) returned inf with an overflow warning (the phase turned over the span
    # overflows), then a refusal naming 't', a parameter mean_hz does not have
    ramp = SpeedProfile.from_rpm([0.0, 10.0], [300.0, 900.0], [0.0, -60.0])
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        # held beyond the knots: over so long a span the mean is that of the held speeds
        assert ramp.mean_hz(start, stop) == pytest.approx((inner, -inner / 10 + 0.5), rel=1e-12)
        assert SpeedProfile.constant(10.0, -4.0).mean_hz(start, stop) == (10.0, -4.0)
    assert ramp.mean_hz(0.0, 10.0) == (10.0, -0.5)  # a finite phase: as before


def test_the_sample_rate_of_knots_closer_than_a_float_rate_is_none_without_a_warning():
    # knots 1e-320 s apart: 1 / 1e-320 overflowed with "overflow encountered in scalar divide"
    p = SpeedProfile(times=[0.0, 1e-320], inner_race_hz=[1.0, 1.0], outer_race_hz=[0.0, 0.0])
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert p.sample_rate is None
    assert SpeedProfile.from_rpm([0.0, 0.5, 1.0], [1, 2, 3]).sample_rate == 2.0  # as before


def test_a_profile_compares_and_hashes_as_a_value():
    # a profile was equal only to itself: not to its pickled copy (what a process pool
    # returns), nor to the same profile read again, so a FileJob differed from its copy
    import pickle

    p = SpeedProfile.from_rpm([0.0, 10.0], [300.0, 900.0], [0.0, -60.0])
    same = SpeedProfile.from_rpm([0.0, 10.0], [300.0, 900.0], [0.0, -60.0])
    for q in (pickle.loads(pickle.dumps(p)), same):
        assert p == q and hash(p) == hash(q) and len({p, q}) == 1
    assert p != SpeedProfile.from_rpm([0.0, 10.0], [300.0, 900.0], [0.0, -61.0])
    assert p != "p" and SpeedProfile.constant(1.0) != SpeedProfile.constant(1.0, 0.5)
    zero, minus_zero = SpeedProfile.constant(1.0, 0.0), SpeedProfile.constant(1.0, -0.0)
    assert zero == minus_zero and hash(zero) == hash(minus_zero)  # -0.0 == 0.0


@pytest.mark.parametrize(("call", "name"), [
    (lambda: SpeedProfile(times=[0.0], inner_race_hz=[10**400], outer_race_hz=[0.0]),
     "inner_race_hz"),
    (lambda: SpeedProfile.from_rpm([0.0, 10**400], [1.0, 1.0]), "times"),
    (lambda: SpeedProfile.constant(1.0).speed_at(10**400), "t"),
    (lambda: SpeedProfile.constant(1.0).phase_at([0.0, -10**400]), "t"),
])
def test_an_int_beyond_float64_is_refused_by_name(call, name):
    # a bare OverflowError: "int too large to convert to float"
    with pytest.raises(InvalidParameterError, match=rf"^Invalid value for the '{name}' "
                                                    r"parameter.*beyond float64"):
        call()


@pytest.mark.parametrize("race", [np.array(["inner_race"]),
                                  np.array(["inner_race", "outer_race"])])
def test_a_race_given_as_an_array_is_refused_by_name(race):
    # "unhashable type: 'numpy.ndarray'" and numpy's "truth value ... is ambiguous"
    p = SpeedProfile.constant(1.0)
    for call in (p.sign_changes, functools.partial(p.race_phase, t=1.0)):
        with pytest.raises(InvalidParameterError, match=r"^Invalid value for the 'race' "):
            call(race)


@pytest.mark.parametrize("path", [b"runup.csv", None, 3])
def test_a_profile_path_of_another_type_is_named(path):
    # pathlib's "expected str, bytes or os.PathLike object, not NoneType" named no path
    with pytest.raises(TypeError, match=r"^The speed profile path must be a str or a path-like "
                                        r"object of str, not (bytes|NoneType|int)"):
        SpeedProfile.from_csv(path)
