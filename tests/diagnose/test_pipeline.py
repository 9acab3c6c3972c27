"""``diagnose()`` end to end: verdicts, one decision path, invariances, refusals."""

from __future__ import annotations

import concurrent.futures
import dataclasses
import json
import re

import numpy as np
import pytest

from cmtool import Channel, OperatingCondition, Recording, SpeedProfile, get_bearing
from cmtool.diagnose import DiagnosisConfig, Verdict, diagnose
from cmtool.exceptions import InvalidParameterError, RecordingError
from cmtool.io import read_recording

from .conftest import recording, scaled

FAULTS = ("healthy", "inner_race", "outer_race", "rolling_element")


@pytest.mark.parametrize("rotation", ["stationary", "co", "counter"])
@pytest.mark.parametrize("fault", FAULTS)
def test_each_fault_in_each_rotation_case(fault, rotation):
    res = diagnose(recording(fault, rotation))
    assert res.fault == fault, res.summary()
    if fault == "healthy":
        assert res.severity.level == "none" and res.severity.defect_width_mm is None
    else:
        assert res.confidence > 0.5
        ev = res.evidence_for(fault)
        assert ev.log10_p >= res.config.detection_log10_p and ev.kurtosis >= 0.5


@pytest.mark.parametrize("slip", [0.0, 0.02])
@pytest.mark.parametrize("preprocess", ["none", "synchronous", "cepstrum", "mmf-wavelet"])
def test_strictly_periodic_and_slipping_faults_are_found(slip, preprocess):
    cfg = DiagnosisConfig(preprocess=preprocess)
    assert diagnose(recording("outer_race", slip=slip), config=cfg).fault == "outer_race"


def _key(res):
    d = res.to_dict()
    for ev in d["evidence"]:
        ev.pop("channel")
    d.pop("channel"), d.pop("channels"), d.pop("notes")
    d["severity"].pop("sr")  # the one figure that follows the amplitude scale
    d.pop("indicators")
    return json.dumps(d, sort_keys=True)


@pytest.mark.parametrize("factor", [1e-6, 1e-3, 0.1, 7.0, 1e3, 1e6])
def test_verdict_and_evidence_do_not_follow_the_amplitude_scale(factor):
    base = recording("inner_race", "counter")
    assert _key(diagnose(scaled(base, factor))) == _key(diagnose(base))


def test_the_unit_does_not_change_the_verdict():
    a = diagnose(recording("outer_race", unit="m/s^2"))
    g = diagnose(recording("outer_race", unit="g"))  # the same signal divided by 9.81
    assert _key(a) == _key(g)
    assert g.severity.sr == pytest.approx(a.severity.sr, rel=1e-9)  # SI either way


@pytest.mark.parametrize("factor", [1e300, 1e-300, 1e-312])
def test_numerically_hostile_but_finite_data(factor):
    base = recording("outer_race")
    res = diagnose(scaled(base, factor))
    assert res.fault == "outer_race"
    assert _key(res) == _key(diagnose(base))


def test_provenance_and_names_do_not_matter():
    base = recording("rolling_element", "counter")
    dressed = Recording(data=base.data, fs=base.fs,
                        channels=[Channel(name="casing_x", unit=base.channels[0].unit)],
                        bearing=base.bearing, condition=base.condition,
                        metadata={"generator": "cmtool.model.simulate"},
                        processing=("cmtool.model.simulate",),
                        truth={"fault": "inner_race", "defect_width_mm": 1.0})
    assert _key(diagnose(dressed)) == _key(diagnose(base))


def test_channels_are_chosen_by_unit_and_decide_together():
    a = recording("inner_race", "co")
    noise = np.random.default_rng(3).standard_normal(a.n_samples)
    rec = Recording(data=np.vstack([noise, a.data[0], noise * 1e-3]), fs=a.fs,
                    channels=[Channel(name="n", unit="m/s^2"), Channel(name="f", unit="m/s^2"),
                              Channel(name="v", unit="mm/s")],
                    bearing=a.bearing, condition=a.condition)
    res = diagnose(rec)
    assert res.fault == "inner_race" and res.channel == "f"
    assert set(res.channels) == {"n", "f"}  # the velocity channel is not analysed


def test_threads_give_the_same_result():
    recs = [recording(f, "co") for f in FAULTS]
    serial = [_key(diagnose(r)) for r in recs]
    with concurrent.futures.ThreadPoolExecutor(4) as pool:
        threaded = list(pool.map(lambda r: _key(diagnose(r)), recs * 2))
    assert threaded == serial * 2


def test_a_result_pickles_for_a_process_pool():
    import copy
    import pickle

    res = diagnose(recording("outer_race", "co"))
    for out in (pickle.loads(pickle.dumps(res)), copy.deepcopy(res)):
        assert out.to_dict() == res.to_dict()


def test_long_files_are_read_in_segments(tmp_path):
    from cmtool.io import write_recording

    base = recording("outer_race", duration=8.0)
    path = tmp_path / "long.h5"
    write_recording(base, path)
    cfg = DiagnosisConfig(max_memory_samples=1 << 16, segment_seconds=4.0)
    res = diagnose(path, config=cfg)
    assert res.fault == "outer_race"
    assert any("read in segments" in n for n in res.notes)



@pytest.mark.parametrize("preprocess", ["none", "synchronous"])
def test_an_open_file_is_diagnosed_as_its_path_is(tmp_path, preprocess):
    # an open recording was always read in segments: no pre-processing, no width
    from cmtool.io import open_recording, write_recording

    path = tmp_path / "r.h5"
    write_recording(recording("inner_race", "counter"), path)
    cfg = DiagnosisConfig(preprocess=preprocess)
    by_path = diagnose(path, config=cfg)
    with open_recording(path) as handle:
        by_handle = diagnose(handle, config=cfg)
    assert by_handle.to_dict() == by_path.to_dict()
    assert not any("segments" in n for n in by_handle.notes)


def test_a_streamed_file_is_refused_as_its_reading_would_be(tmp_path):
    # diagnose streamed a file above max_memory_samples unchecked: 1e308 g overflowed
    from badfiles import write_valid_h5

    data = np.zeros((2, 5000))
    data[0, 4999] = 1e308
    path = write_valid_h5(tmp_path / "o.h5", data=data)
    message = (r"^o\.h5: Channel 'a', sample 4999 \(from 0\): 1e\+308 g is beyond the largest "
               r"float64 in m/s\^2; give the samples in a unit they fit\.$")
    with pytest.raises(RecordingError, match=message):
        diagnose(path, config=DiagnosisConfig(max_memory_samples=4096))


def test_a_path_in_any_format_is_read_as_the_cli_reads_it(tmp_path):
    import scipy.io

    base = recording("outer_race")
    scipy.io.savemat(tmp_path / "x.mat", {"x": base.data[0], "fs": base.fs})
    res = diagnose(tmp_path / "x.mat", bearing=base.bearing, condition=base.condition)
    assert res.fault == diagnose(base.select(0)).fault == "outer_race"
    # a format that needs an option says which, and is not called "not an HDF5 file"
    np.savetxt(tmp_path / "x.csv", base.data.T, delimiter=",")
    with pytest.raises(RecordingError, match=r"^x\.csv: a CSV file does not store its sample "
                                             "rate"):
        diagnose(str(tmp_path / "x.csv"), bearing=base.bearing, condition=base.condition)
    (tmp_path / "y.h5").write_text("not HDF5")
    with pytest.raises(RecordingError, match=r"^y\.h5 is not an HDF5 file\.$"):
        diagnose(tmp_path / "y.h5")

@pytest.mark.parametrize(("change", "reason"), [
    ({"duration": 0.05}, "periods of the lowest fault line"),
    ({"fs": 2000.0}, "leaves no demodulation band"),
])
def test_what_cannot_be_analysed_is_inconclusive_with_the_reason(change, reason):
    res = diagnose(recording("outer_race", **change))
    assert res.fault == "inconclusive"
    assert any(reason in n for n in res.notes), res.notes


def test_a_sample_rate_far_too_low_is_named_as_the_reason():
    # at 1 mHz the note blamed segment_seconds ("a segment of 60 s holds 0 samples")
    base = recording("outer_race")
    rec = Recording(data=base.data[:, :1000], fs=1e-3, channels=base.channels,
                    bearing=base.bearing, condition=base.condition)
    res = diagnose(rec)
    assert res.fault == "inconclusive"
    assert res.notes[-1].startswith("inconclusive: the sample rate (0.001 Hz) leaves no "
                                    "demodulation band")


def test_a_constant_channel_is_skipped_with_the_reason():
    base = recording("outer_race")
    rec = Recording(data=np.zeros((1, base.n_samples)), fs=base.fs, channels=base.channels,
                    bearing=base.bearing, condition=base.condition)
    res = diagnose(rec)
    assert res.fault == "inconclusive" and "constant" in res.channels["acc0"]


def test_both_races_still_and_missing_inputs_are_errors():
    base = recording("healthy")
    with pytest.raises(InvalidParameterError, match=r"^Both race speeds are 0: nothing turns"):
        diagnose(base, condition=OperatingCondition(inner_race_hz=0.0))
    bare = Recording(data=base.data, fs=base.fs, channels=base.channels)
    with pytest.raises(InvalidParameterError, match="--bearing"):
        diagnose(bare)
    with pytest.raises(InvalidParameterError, match="--inner-rpm"):
        diagnose(bare, bearing=get_bearing("skf-6205"))
    with pytest.raises(RecordingError, match="No channel 'x'"):
        diagnose(base, channel="x")
    with pytest.raises(InvalidParameterError, match=r"^Invalid value for the 'channel' "
                                                    r"parameter\. Allowed values are a channel "
                                                    r"name, an index or a non-empty list of them, "
                                                    r"but got \[\] instead\.$"):
        diagnose(base, channel=[])  # not "inconclusive: no channel could be analysed"
    with pytest.raises(TypeError, match="config must be a DiagnosisConfig"):
        diagnose(base, config={"tolerance": 0.02})


def test_results_serialise_summarise_and_plot():
    import matplotlib.pyplot as plt

    res = diagnose(recording("inner_race", "counter"))
    d = json.loads(json.dumps(res.to_dict(include_spectrum=True)))
    assert d["fault"] == "inner_race" and len(d["spectrum"]["freqs"]) > 100
    assert {"log10_p", "sideband_log10_p", "modulation_confirmed", "harmonics"} <= set(
        d["evidence"][0])
    assert "Verdict: inner_race" in res.summary()
    ax = res.plot(prediction=False)
    labels = [t.get_text() for t in ax.texts]
    assert "1xBPFI" in labels and "1X" in labels
    assert "demodulated" in ax.get_title()
    plt.close(ax.figure)


def test_a_long_channel_name_neither_grows_nor_breaks_the_plot():
    from cmtool.plotting import render_png

    res = diagnose(recording("inner_race", "counter"))
    sizes = []
    for channel in (res.channel, "c" * 20000, "acc\n" * 300, r"acc $\frac$"):
        odd = dataclasses.replace(res, channel=channel)
        png = render_png(lambda ax, r=odd: r.plot(ax, prediction=False), figsize=(7.0, 3.6),
                         dpi=40)
        sizes.append((int.from_bytes(png[16:20], "big"), int.from_bytes(png[20:24], "big")))
    (width, height), *odd_sizes = sizes
    assert all(w <= 1.5 * width and h <= 1.2 * height for w, h in odd_sizes), sizes


def test_config_is_frozen_and_validated(tmp_path):
    cfg = dataclasses.replace(DiagnosisConfig(), tolerance=0.03)
    with pytest.raises(dataclasses.FrozenInstanceError):
        cfg.tolerance = 0.1  # type: ignore[misc]
    for key, value in [("tolerance", 0.5), ("preprocess", "fft"), ("strong_log10_p", 1.0),
                       ("width", "model"), ("level_thresholds_mm", (1.0, 0.3)),
                       # bounds that keep the cost finite
                       ("sideband_orders", 11), ("n_harmonics", 21), ("max_level", 8),
                       ("shaft_line_db", 1e300), ("level_thresholds_mm", 5),
                       ("level_thresholds_mm", "0.3,1"), ("floor_hz", "five")]:
        with pytest.raises(InvalidParameterError, match=f"'{key}'"):
            DiagnosisConfig(**{key: value})
    good = tmp_path / "cfg.toml"
    good.write_text("[diagnose]\ntolerance = 0.025\npreprocess = 'synchronous'\n")
    assert DiagnosisConfig.from_toml(good) == DiagnosisConfig(tolerance=0.025,
                                                              preprocess="synchronous")
    bad = tmp_path / "bad.toml"
    bad.write_text("tolerence = 0.02\n")
    with pytest.raises(InvalidParameterError, match="Unknown diagnosis configuration key"):
        DiagnosisConfig.from_toml(bad)


@pytest.mark.parametrize(("key", "value"), [
    ("speed_tolerance", 1e300), ("speed_tolerance", 5), ("speed_tolerance", 0.1),
    ("floor_hz", 1e300), ("floor_hz", 1000.5), ("min_cycles", 1e300), ("min_cycles", 10_001),
    ("segment_seconds", 1e300), ("segment_seconds", 3601), ("detection_log10_p", 1e300),
    ("modulation_log10_p", 101), ("strong_log10_p", 1e308), ("ambiguity_log10_p", 1e300),
    ("min_kurtosis", 1e300), ("min_kurtosis", -1e300), ("min_kurtosis", -1.5),
    ("level_thresholds_mm", [0.3, 1e300]), ("max_memory_samples", 10**20),
])
def test_config_values_beyond_their_physical_bounds_are_refused(tmp_path, key, value):
    path = tmp_path / "cfg.toml"
    path.write_text(f"{key} = {value!r}\n")
    with pytest.raises(InvalidParameterError, match=f"'{key}' parameter. Allowed values"):
        DiagnosisConfig.from_toml(path)


def test_config_values_at_their_bounds_are_kept():
    cfg = DiagnosisConfig(speed_tolerance=0.099, floor_hz=1000, min_cycles=10_000,
                          segment_seconds=3600, detection_log10_p=100, strong_log10_p=100,
                          modulation_log10_p=100, ambiguity_log10_p=100, min_kurtosis=-1,
                          level_thresholds_mm=(0.3, 1000), max_memory_samples=1 << 34)
    assert cfg.min_kurtosis == -1.0 and cfg.speed_tolerance == 0.099
    assert DiagnosisConfig(min_kurtosis=100).min_kurtosis == 100.0


@pytest.mark.parametrize(("channel", "got"), [
    (1.0, "float 1.0"), (True, "bool True"), (np.True_, "bool np.True_"), (b"x", "bytes b'x'"),
    ({"casing_x"}, "set {'casing_x'}"), ([1.0], "a list holding float 1.0"),
    (["casing_x", False], "a list holding bool False"),
    (np.zeros((1, 1), int), "ndarray array([[0]])"),
])
def test_a_channel_of_another_type_is_a_type_error_naming_channel(channel, got):
    base = recording("healthy")
    with pytest.raises(TypeError, match=r"^channel must be a channel name \(str\), an index "
                                        r"\(int\), a sequence of those, or None, got "
                                        + re.escape(got) + "$"):
        diagnose(base, channel=channel)


def test_a_channel_by_numpy_index_or_tuple_is_read():
    base = recording("healthy")
    name = base.channels[-1].name
    by_index = diagnose(base, channel=np.int64(len(base.channels) - 1))
    by_name = diagnose(base, channel=(name,))
    assert by_index.to_dict() == by_name.to_dict()
    last = len(base.channels) - 1
    for seq in (range(last, last + 1), np.array([last])):  # any sequence, a 1-D array
        assert diagnose(base, channel=seq).to_dict() == by_name.to_dict()


def test_verdicts_are_the_documented_classes():
    assert {v.value for v in Verdict} == {*FAULTS, "inconclusive"}


def test_a_segment_too_short_for_any_line_is_refused_by_the_config():
    # it was taken, and every file came out inconclusive ("holds 0 samples")
    with pytest.raises(InvalidParameterError, match=r"'segment_seconds' parameter\. Allowed "
                       r"values are segments from 0\.001 s .* but got 1e-09 instead"):
        DiagnosisConfig(segment_seconds=1e-9)
    assert DiagnosisConfig(segment_seconds=0.001).segment_seconds == 0.001


def test_the_plot_does_not_mark_the_harmonics_of_a_race_barely_turning(sample_dir):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    rec = read_recording(sample_dir / "outer_race_co_rotation.h5")
    # a race barely turning would put billions of its harmonics under the spectrum
    r = diagnose(rec, condition=OperatingCondition.from_rpm(1e-9, 0.0))
    fig, ax = plt.subplots()
    r.plot(ax)
    inner = [ln for ln in ax.get_lines() if str(ln.get_label()).startswith("inner-race")]
    assert len(inner) == 1 and len(inner[0].get_xdata()) == 0
    assert "not marked" in inner[0].get_label() and "over 300" in inner[0].get_label()
    plt.close(fig)


@pytest.mark.parametrize("creep_rpm", [1e-300, 1e-9, 0.01])
def test_a_race_creeping_is_diagnosed_as_one_standing_still(creep_rpm):
    # the creeping race's harmonics, a fraction of a bin apart, were each looked for: at 1e-9
    # rpm an array of 1e14 of them, a MemoryError; at 0.01 rpm minutes of searching
    rec = recording("outer_race")
    still = diagnose(rec, condition=OperatingCondition.from_rpm(1800.0, 0.0, radial_load=300.0))
    creep = diagnose(rec, condition=OperatingCondition.from_rpm(1800.0, creep_rpm,
                                                                radial_load=300.0))
    assert creep.fault == still.fault == "outer_race"
    assert creep.confidence == pytest.approx(still.confidence, abs=1e-6)


def test_a_plot_without_fault_lines_draws_no_empty_legend(sample_dir):
    # races turning together draw no line: matplotlib warned "No artists with labels" (an
    # error here, as under python -W error)
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    rec = read_recording(sample_dir / "outer_race_co_rotation.h5")
    r = diagnose(rec, condition=OperatingCondition.from_rpm(1000.0, 1000.0, radial_load=300.0))
    assert r.fault is Verdict.INCONCLUSIVE
    fig = r.plot().figure
    assert all(ax.get_legend() is None for ax in fig.axes)
    plt.close(fig)


def test_a_configuration_keeps_the_values_its_checks_return(tmp_path):
    # a TOML file may write 5.0 for an integer: the diagnosis computes with the checked
    # values, not with what was written (a number quoted as text is refused, below)
    cfg = DiagnosisConfig(n_harmonics=5.0, sideband_orders=3.0, floor_hz=5, tolerance=0.02)
    assert (cfg.n_harmonics, cfg.sideband_orders) == (5, 3)
    assert isinstance(cfg.n_harmonics, int) and isinstance(cfg.floor_hz, float)
    assert cfg == DiagnosisConfig()
    path = tmp_path / "cfg.toml"
    path.write_text("n_harmonics = 5.0\nfloor_hz = 5\n")
    assert DiagnosisConfig.from_toml(path) == DiagnosisConfig()


@pytest.mark.parametrize("name, text", [("floor_hz", "5"), ("tolerance", "0.02"),
                                        ("speed_tolerance", "0.1")])
def test_a_configuration_number_written_as_text_is_refused(tmp_path, name, text):
    path = tmp_path / "cfg.toml"
    path.write_text(f"{name} = '{text}'\n")
    # the file is named first: a command that reads it must not blame a recording
    with pytest.raises(InvalidParameterError, match=rf"^Configuration file '{path}': Invalid "
                       rf"value for the '{name}' parameter\. Allowed values are numbers, not "
                       rf"text, but got '{text}' instead\.$"):
        DiagnosisConfig.from_toml(path)


def test_a_configuration_saved_with_a_byte_order_mark_is_read(tmp_path):
    path = tmp_path / "cfg.toml"
    path.write_bytes("\ufefftolerance = 0.025\n".encode())
    assert DiagnosisConfig.from_toml(path) == DiagnosisConfig(tolerance=0.025)


def test_close_co_rotation_says_how_far_a_speed_error_moves_the_lines():
    base = recording("outer_race", "co")  # 1500 / 900 rpm: 0.5 % per race moves lines 2.0 %
    close = OperatingCondition.from_rpm(1500.0, 1200.0, radial_load=300.0)

    def caution(**kw):
        return [n for n in diagnose(base, **kw).notes if "co-rotate at close speeds" in n]

    assert caution(condition=close) == [
        "the races co-rotate at close speeds (the slower at 80 % of the faster): an error of "
        "0.5 % in each stated speed moves every fault line by up to 4.5 %, beyond the 2 % "
        "searched around it, and a defect can be missed; measured speeds (speed=, on the "
        "command line --speed-profile FILE.csv) leave less doubt"]
    assert caution() == []  # within the search
    assert caution(config=DiagnosisConfig(tolerance=0.05), condition=close) == []
    measured = SpeedProfile.constant(close.inner_race_hz, close.outer_race_hz)
    assert caution(speed=measured) == []
    assert caution(condition=OperatingCondition.from_rpm(1500.0, -1200.0)) == []


@pytest.mark.parametrize("outer_rpm", [-900.0, 0.0])
def test_a_wide_speed_tolerance_is_not_blamed_on_a_co_rotation_there_is_not(outer_rpm):
    # with speed_tolerance above the tolerance every rotation got the caution, which said
    # "the races co-rotate at close speeds (the slower at 60 % ...)" of a counter-rotation
    cond = OperatingCondition.from_rpm(1500.0, outer_rpm, radial_load=300.0)
    cfg = DiagnosisConfig(speed_tolerance=0.05)
    notes = [n for n in diagnose(recording("outer_race"), condition=cond, config=cfg).notes
             if "in each stated speed" in n]
    assert notes == [
        "an error of 5 % in each stated speed moves every fault line by up to 5.0 %, beyond "
        "the 2 % searched around it, and a defect can be missed; measured speeds (speed=, "
        "on the command line --speed-profile FILE.csv) leave less doubt"]
