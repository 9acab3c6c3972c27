"""Accuracy, speed and memory of ``cmtool.diagnose`` (prints its figures, the baseline beside them).

Usage (from the repository root)::

    python bench/bench_diagnose.py --robustness           # both generators (bench/robustness.py)
    python bench/bench_diagnose.py --robustness --generator impulses --per-cell 3
    python bench/bench_diagnose.py --real                 # every record of ../shared/data/real
    python bench/bench_diagnose.py --chains               # the pre-processing chains compared
    python bench/bench_diagnose.py --speed                # 10 s, 2 ch, 51.2 kHz on one core
    python bench/bench_diagnose.py --memory               # a 1-hour recording, peak RSS
    python bench/bench_diagnose.py --batch                # 60 files, 2 workers against 1
    python bench/bench_diagnose.py --provenance --per-cell 1 --max-length 4   # names, metadata
    python bench/bench_diagnose.py --robustness --dev --config speed_tolerance=0.0025

Every accuracy figure is on data the diagnosis was not designed against: the
benchmark seeds of ``bench/robustness.py`` (``--dev`` switches to the
development seeds) and the real recordings. The textbook envelope analysis of
``bench/baseline.py`` runs on the same recordings. Each section prints its
targets; the exit status is 1 when one is missed.
"""

from __future__ import annotations

import os
import sys

if "--speed" in sys.argv:  # one core, set before numpy loads
    for var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS",
                "NUMBA_NUM_THREADS"):
        os.environ.setdefault(var, "1")

import argparse
import ast
import json
import math
import subprocess
import tempfile
import time
from dataclasses import replace
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))

import baseline

from cmtool import Channel, OperatingCondition, Recording, get_bearing
from cmtool.diagnose import DiagnosisConfig, diagnose
from cmtool.synth import MeasurementChain, impulse_signal

import real_data
import robustness
import tables

CHAINS = ("none", "synchronous", "cepstrum", "mmf-wavelet")


class Targets:
    """Targets checked by a section; ``missed`` is set when one fails."""

    missed = False

    @classmethod
    def check(cls, what: str, ok: bool) -> None:
        print(f"  target {what}: {'met' if ok else 'MISSED'}")
        cls.missed |= not ok


# --- robustness ------------------------------------------------------------------------

def _robust_case(args) -> tables.Outcome:
    case, config = args
    rec = robustness.recording(case)
    res, dt = tables.timed(diagnose, rec, config=DiagnosisConfig(**config))
    return tables.Outcome(
        key={"generator": case.generator, "rotation": case.rotation, "length": case.length,
             "snr": tables.snr_bin(robustness.chain(case).snr_db), "seed": case.seed,
             "load_zone": robustness.load_zone_side(case)},
        truth=case.fault, cmtool=str(res.fault), baseline=baseline.textbook_diagnose(rec),
        width_true_mm=case.width_mm or None, width_mm=res.severity.defect_width_mm,
        width_sigma_mm=res.severity.width_uncertainty_mm, seconds=dt)


def robustness_outcomes(generator: str, per_cell: int, *, dev: bool = False,
                        config: dict | None = None, max_length: float = math.inf):
    """Every case's outcome; ``config``: DiagnosisConfig fields other than the defaults."""
    cases = [c for c in robustness.cases(generator, per_cell, dev=dev) if c.length <= max_length]
    return tables.run_parallel(_robust_case, [(c, config or {}) for c in cases])


def bench_robustness(generators, per_cell: int, dev: bool, config: dict) -> None:
    for gen in generators:
        t0 = time.perf_counter()
        outs = robustness_outcomes(gen, per_cell, dev=dev, config=config)
        seeds = "development" if dev else "benchmark"
        changed = "".join(f", {k}={v!r}" for k, v in config.items())
        print(f"\n## Robustness, generator '{gen}' ({len(outs)} recordings, {seeds} seeds "
              f"from {(robustness.DEV_SEEDS if dev else robustness.SEEDS)[gen]:_}{changed}, "
              f"{time.perf_counter() - t0:.0f} s)\n")
        for title, by in (("rotation", lambda o: o.key["rotation"]),
                          ("length [s]", lambda o: o.key["length"]),
                          ("SNR", lambda o: o.key["snr"]),
                          ("class", lambda o: o.truth),
                          ("rotation, length", lambda o: (o.key["rotation"], o.key["length"]))):
            print(tables.grouped(outs, by, title), end="\n\n")
        zoned = [o for o in outs if o.key["load_zone"] is not None]
        if zoned:
            # a defect on a stationary outer race outside the load zone is never struck under
            # load: what each method makes of those, beside the ones inside
            print(tables.grouped(zoned, lambda o: o.key["load_zone"],
                                 "stationary outer race, outer-race defect, static load zone"),
                  end="\n\n")
        print("cmtool:\n" + tables.confusion(outs) + "\n\ntextbook:\n"
              + tables.confusion(outs, "baseline") + "\n")
        print(tables.width_summary(outs))
        secs = sorted(o.seconds for o in outs)
        print(f"diagnosis time per recording: median {secs[len(secs) // 2]:.2f} s, "
              f"max {secs[-1]:.2f} s")
        right = sum(o.cmtool == o.truth for o in outs)
        Targets.check(f">= 97 % right ({100 * right / len(outs):.1f} %)",
                      right >= 0.97 * len(outs))
        worst = min(((sum(o.cmtool == o.truth for o in g) / len(g), k) for k, g in
                     _groups(outs, lambda o: (o.key["rotation"], o.key["length"])).items()
                     if k[1] >= 2.0), default=(1.0, None))
        Targets.check(f">= 90 % in every rotation x length group of 2 s and longer "
                      f"(worst {100 * worst[0]:.0f} % in {worst[1]})", worst[0] >= 0.9)
        alarms = sum(o.truth == "healthy" and o.cmtool not in ("healthy", "inconclusive")
                     for o in outs)
        Targets.check(f"no healthy recording called faulty ({alarms})", alarms == 0)
        errs = [abs(o.width_mm - o.width_true_mm) for o in outs
                if o.width_mm is not None and o.width_true_mm and o.cmtool == o.truth]
        mae = float(np.mean(errs)) if errs else 0.0
        Targets.check(f"width MAE <= 0.15 mm where claimed ({mae:.3f} mm over {len(errs)})",
                      mae <= 0.15)


def _groups(outs, by):
    out: dict = {}
    for o in outs:
        out.setdefault(by(o), []).append(o)
    return out


# --- provenance ------------------------------------------------------------------------

def _dressed(rec: Recording) -> Recording:
    """The same samples dressed as a file cmtool.model wrote: names, metadata, truth."""
    names = ("casing_x", "casing_y", "shaft_x", "shaft_y")
    return Recording(data=rec.data, fs=rec.fs, bearing=rec.bearing, condition=rec.condition,
                     channels=[Channel(name=names[i % 4], unit=c.unit)
                               for i, c in enumerate(rec.channels)],
                     metadata={"generator": "cmtool.model.simulate", "source": "simulation"},
                     processing=("cmtool.model.simulate", "casing transfer path"),
                     truth={"fault": "outer_race", "defect_width_mm": 1.0})


def _verdict_key(res) -> tuple:
    sev = res.severity
    return (str(res.fault), round(res.confidence, 9), sev.level, sev.defect_width_mm,
            sev.width_uncertainty_mm, res.band_hz,
            tuple((e.fault, round(e.log10_p, 9)) for e in res.evidence))


def _provenance_case(case) -> bool:
    rec = robustness.recording(case)
    return _verdict_key(diagnose(rec)) == _verdict_key(diagnose(_dressed(rec)))


def bench_provenance(generators, per_cell: int, max_length: float) -> None:
    print("\n## Provenance (the same samples with channel names, metadata, processing and "
          "truth of a cmtool.model file)\n")
    for gen in generators:
        cases = [c for c in robustness.cases(gen, per_cell) if c.length <= max_length]
        same = tables.run_parallel(_provenance_case, cases)
        print(f"{gen}: {sum(same)}/{len(same)} results identical (verdict, confidence, "
              f"severity, width, band, every family's evidence)")
        Targets.check(f"identical on every recording ({gen})", all(same))


# --- real data -------------------------------------------------------------------------

def _real_case(args) -> tables.Outcome:
    rec, preprocess = args
    key = {"dataset": rec.dataset, "file": rec.file, "grade": rec.grade,
           "documented": rec.documented, "caveat": rec.caveat, "position": rec.position}
    try:
        r = real_data.recording(rec)
    except (OSError, ValueError) as exc:  # RecordingError too: one bad entry spoils no other
        return tables.Outcome(key={**key, "problem": f"not read: {exc}"}, truth=rec.label,
                              cmtool="unread", baseline="unread")
    try:
        res, dt = tables.timed(diagnose, r, config=DiagnosisConfig(preprocess=preprocess))
        textbook = baseline.textbook_diagnose(r)
    except Exception as exc:  # a defect: reported with the record, the others run on
        return tables.Outcome(key={**key, "problem": f"raised {exc!r}"},
                              truth=rec.label, cmtool="error", baseline="error")
    return tables.Outcome(
        key=key, truth=rec.label, cmtool=str(res.fault), baseline=textbook,
        width_true_mm=rec.size_mm, width_mm=res.severity.defect_width_mm,
        width_sigma_mm=res.severity.width_uncertainty_mm, seconds=dt)


def real_outcomes(preprocess: str = "none"):
    return tables.run_parallel(_real_case, [(r, preprocess) for r in real_data.records()])


def bench_real() -> None:
    if not real_data.available():
        if real_data.EXPLICIT:  # a folder the user named must be there
            Targets.check(f"CMTOOL_REAL_DATA={real_data.ROOT} holds MANIFEST.json", False)
        else:
            print(f"real data: {real_data.ROOT} not found (set CMTOOL_REAL_DATA)")
        return
    try:
        outs = real_outcomes()
    except real_data.ManifestError as exc:
        Targets.check(f"the manifest is readable ({exc})", False)
        return
    print(f"\n## Real recordings ({len(outs)} of {real_data.ROOT.name}/MANIFEST.json)\n")
    unread = [o for o in outs if "problem" in o.key]
    for o in unread:
        print(f"- {o.key['file']}: {o.key['problem']}")
    print(tables.grouped(outs, lambda o: (o.key["dataset"], o.truth), "data set, class"),
          end="\n\n")
    print(tables.grouped([o for o in outs if o.key["grade"]],
                         lambda o: (o.key["grade"], o.truth), "Smith & Randall grade, class"),
          end="\n\n")
    outer = [o for o in outs if o.truth == "outer_race"]
    print(tables.grouped(outer, lambda o: (o.key["dataset"], o.key["position"] or "not stated"),
                         "outer race: data set, defect position"), end="\n\n")
    print("| record | class | grade | cmtool | textbook | width (true) [mm] | note |\n"
          "|---|---|---|---|---|---|---|")
    for o in outs:
        w = "-" if o.width_mm is None else f"{o.width_mm:.2f}"
        t = "" if o.width_true_mm is None else f" ({o.width_true_mm:.2f})"
        mark = "" if o.cmtool == o.truth else " **x**"
        print(f"| {o.key['file']} | {o.truth} | {o.key['grade'] or ''} | {o.cmtool}{mark} | "
              f"{o.baseline} | {w}{t} | {o.key.get('problem') or o.key['caveat']} |")
    doc = [o for o in outs if o.key["documented"]]
    races = [o for o in doc if o.truth in ("inner_race", "outer_race")]
    ok = sum(o.cmtool == o.truth for o in races)
    print()
    Targets.check(f"inner/outer race >= 95 % right, documented geometry ({ok}/{len(races)})",
                  ok >= 0.95 * len(races))
    alarms = [o.key["file"] for o in doc if o.truth == "healthy" and
              o.cmtool not in ("healthy", "inconclusive")]
    Targets.check(f"no fault claimed on a healthy record ({alarms or 'none'})", not alarms)
    elem = [o for o in doc if o.truth == "rolling_element"]
    ok_e = sum(o.cmtool == o.truth for o in elem)
    as_race = [o.key["file"] for o in elem if o.cmtool in ("inner_race", "outer_race")]
    Targets.check(f">= 50 % of rolling-element records right ({ok_e}/{len(elem)})",
                  ok_e >= 0.5 * len(elem))
    Targets.check(f"no rolling-element record given a race fault ({as_race or 'none'})",
                  not as_race)
    Targets.check(f"every manifest entry read and diagnosed ({len(unread)} not)", not unread)
    if real_data.grades() is None:
        print("  Smith & Randall grades: smith_randall_grades.json not found, not checked")
        return
    y = [o for o in outs if (o.key["grade"] or "").startswith("Y")]
    y_miss = [o.key["file"] for o in y if o.cmtool != o.truth]
    Targets.check(f"every Y-graded record right ({len(y) - len(y_miss)}/{len(y)}; "
                  f"missed {y_miss or 'none'})", not y_miss)


# --- pre-processing chains -------------------------------------------------------------

def bench_chains(per_cell: int, max_length: float) -> None:
    sets = {f"robustness '{g}' (dev seeds, <= {max_length:g} s)":
            (lambda p, g=g: robustness_outcomes(g, per_cell, dev=True, config={"preprocess": p},
                                                max_length=max_length))
            for g in ("model", "impulses")}
    if real_data.available():
        sets["real, documented geometry"] = lambda p: [o for o in real_outcomes(p)
                                                        if o.key["documented"]]
    print("\n## Pre-processing chains (right / healthy called faulty)\n")
    print("| chain | " + " | ".join(sets) + " |\n|---" * 1 + "|---" * len(sets) + "|")
    base = {}
    for chain in CHAINS:
        cells = []
        for name, run in sets.items():
            outs = run(chain)
            base[name] = sum(o.baseline == o.truth for o in outs), len(outs)
            ok = sum(o.cmtool == o.truth for o in outs)
            fa = sum(o.truth == "healthy" and o.cmtool not in ("healthy", "inconclusive")
                     for o in outs)
            cells.append(f"{ok}/{len(outs)} / {fa}")
        print(f"| {chain} | " + " | ".join(cells) + " |", flush=True)
    print("| textbook | " + " | ".join(f"{a}/{n}" for a, n in base.values()) + " |")


# --- speed -----------------------------------------------------------------------------

def two_channel_recording(seconds: float = 10.0, fs: float = 51_200.0) -> Recording:
    """An outer-race defect seen by two sensors through different chains."""
    bearing = get_bearing("skf-6205")
    cond = OperatingCondition.from_rpm(1800.0, radial_load=300.0)
    src = impulse_signal(bearing, cond, "outer_race", fs=fs, duration=seconds, width=0.5e-3,
                         slip=0.01, rng=1)
    rows = []
    for k in range(2):
        chain = replace(MeasurementChain.random(np.random.default_rng(10 + k), fs), unit="g",
                        snr_db=0.0, speed_error=(0.0, 0.0))
        rows.append(chain.apply(src, fs, cond, rng=20 + k))
    return Recording(data=np.stack(rows), fs=fs, bearing=bearing, condition=cond,
                     channels=[Channel(name="acc0", unit="g"), Channel(name="acc1", unit="g")])


def bench_speed(repeats: int = 7) -> None:
    rec = two_channel_recording()
    res, first = tables.timed(diagnose, rec)
    cpu, wall = [], []
    for _ in range(repeats):
        c0, t0 = time.process_time(), time.perf_counter()
        diagnose(rec)
        cpu.append(time.process_time() - c0)
        wall.append(time.perf_counter() - t0)
    base = []
    for _ in range(repeats):
        c0 = time.process_time()
        for name in rec.channel_names:
            baseline.textbook_diagnose(rec.select(name))
        base.append(time.process_time() - c0)
    med = float(np.median(cpu))
    print(f"\n## Speed (one core; load average {os.getloadavg()[0]:.1f})\n")
    # on a shared machine a neighbour's load inflates CPU time too: the least of the calls is
    # printed beside the median (the target is the median)
    print(f"diagnose(), 10 s x 2 ch x 51.2 kHz: first call {first:.2f} s, then median CPU "
          f"{med:.3f} s (least {min(cpu):.3f} s) over {repeats} (wall median "
          f"{np.median(wall):.3f} s); verdict {res.fault}")
    print(f"textbook baseline on both channels: median CPU {np.median(base):.3f} s")
    Targets.check(f"<= 0.3 s CPU ({med:.3f} s)", med <= 0.3)
    # a monitoring service: every call at other speeds (0.5 % apart; what depends only on the
    # sample rate and length is reused, nothing that depends on the speed), then 4 threads
    # against 1 on the same calls
    inner, outer = rec.condition.inner_race_hz, rec.condition.outer_race_hz
    moved_cpu = []
    for k in range(1, repeats + 1):
        moved = replace(rec.condition, inner_race_hz=(1 + 0.005 * k) * inner,
                        outer_race_hz=(1 + 0.005 * k) * outer)
        c0 = time.process_time()
        diagnose(rec, condition=moved)
        moved_cpu.append(time.process_time() - c0)
    moved_med = float(np.median(moved_cpu))
    print(f"each call at speeds 0.5 % further up: median CPU {moved_med:.3f} s "
          f"(least {min(moved_cpu):.3f} s) over {repeats}")
    Targets.check(f"<= 0.3 s CPU at a new speed ({moved_med:.3f} s)", moved_med <= 0.3)
    from concurrent.futures import ThreadPoolExecutor

    calls = 8
    for threads in (1, 4):
        t0 = time.perf_counter()
        with ThreadPoolExecutor(threads) as pool:
            list(pool.map(lambda _: diagnose(rec), range(calls)))
        print(f"{calls} calls on {threads} thread(s): {calls / (time.perf_counter() - t0):.2f} "
              f"calls/s wall ({os.cpu_count()} CPUs)")


# --- memory ----------------------------------------------------------------------------

def _write_long(path: Path, hours: float, fs: float = 51_200.0) -> None:
    import h5py

    from cmtool.io import write_recording

    block = two_channel_recording(10.0, fs)
    write_recording(replace(block, data=block.data[:, :1]), path)
    n_block, n_total = block.n_samples, int(hours * 3600 * fs)
    data = block.data.astype(np.float32)
    # fresh noise in every block: an exactly periodic file (one block repeated) has nothing
    # between its lines 1/10 s apart, so no floor to read a line against
    sigma = 0.5 * data.std(axis=1, keepdims=True)
    rng = np.random.default_rng(7)
    with h5py.File(path, "r+") as f:
        attrs = dict(f["data"].attrs)
        del f["data"]
        ds = f.create_dataset("data", shape=(2, n_total), dtype="float32",
                              chunks=(1, 1 << 18))
        ds.attrs.update(attrs)
        for a in range(0, n_total, n_block):
            b = min(n_total, a + n_block)
            noise = rng.standard_normal((2, b - a), dtype=np.float32) * sigma
            ds[:, a:b] = data[:, : b - a] + noise


def bench_memory(hours: float) -> None:
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "long.h5"
        t0 = time.perf_counter()
        _write_long(path, hours)
        print(f"\n## Memory\n\nwrote a {hours:g} h, 2 ch, 51.2 kHz float32 file "
              f"({path.stat().st_size / 2**30:.2f} GiB) in {time.perf_counter() - t0:.0f} s")
        code = ("import resource, time, json\nfrom cmtool.diagnose import diagnose\n"
                f"t = time.perf_counter(); r = diagnose({str(path)!r})\n"
                "print(json.dumps({'s': time.perf_counter() - t, 'fault': str(r.fault), "
                "'rss_mb': resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024}))")
        out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                             check=True)
        r = json.loads(out.stdout.strip().splitlines()[-1])
        print(f"diagnose() of the {hours:g} h file: peak RSS {r['rss_mb']:.0f} MB, "
              f"{r['s']:.0f} s, verdict {r['fault']}")
        Targets.check(f"< 1 GB peak RSS ({r['rss_mb']:.0f} MB)", r["rss_mb"] < 1024)


# --- batch -----------------------------------------------------------------------------

def bench_batch(n_files: int = 60) -> None:
    from cmtool.io import write_recording

    cases = [c for c in robustness.cases("impulses", 1, dev=True) if c.length == 4.0]
    with tempfile.TemporaryDirectory() as tmp:
        files = []
        for i in range(n_files):
            p = Path(tmp) / f"rec{i:03d}.h5"
            write_recording(robustness.recording(cases[i % len(cases)]), p)
            files.append(str(p))
        rates = {}
        print("\n## Batch (cmtool diagnose --jobs)\n")
        for jobs in (1, 2):
            t0 = time.perf_counter()
            subprocess.run([sys.executable, "-m", "cmtool", "diagnose", *files, "--json",
                            "--jobs", str(jobs), "-q"], check=True, stdout=subprocess.DEVNULL)
            rates[jobs] = n_files / (time.perf_counter() - t0)
            print(f"{n_files} files with --jobs {jobs}: {rates[jobs]:.2f} files/s")
        print(f"speed-up of 2 workers over 1: {rates[2] / rates[1]:.2f} "
              f"(load average {os.getloadavg()[0]:.1f})")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--robustness", action="store_true")
    ap.add_argument("--generator", choices=("model", "impulses"), action="append")
    ap.add_argument("--per-cell", type=int, default=5, help="cases per rotation x length x "
                    "class cell (default 5: 300 recordings per generator)")
    ap.add_argument("--dev", action="store_true", help="the development seeds")
    ap.add_argument("--real", action="store_true")
    ap.add_argument("--chains", action="store_true")
    ap.add_argument("--max-length", type=float, default=10.0,
                    help="longest robustness recording of --chains [s]")
    ap.add_argument("--speed", action="store_true")
    ap.add_argument("--memory", action="store_true")
    ap.add_argument("--hours", type=float, default=1.0)
    ap.add_argument("--batch", action="store_true")
    ap.add_argument("--provenance", action="store_true")
    ap.add_argument("--config", action="append", default=[], metavar="NAME=VALUE",
                    help="a DiagnosisConfig field for --robustness (repeatable): how a "
                         "constant's neighbours are measured on the development seeds (--dev)")
    a = ap.parse_args(argv)
    config = {}
    for item in a.config:
        name, _, value = item.partition("=")
        try:
            config[name] = ast.literal_eval(value)
        except (ValueError, SyntaxError):
            config[name] = value  # a word, such as a chain's name
    try:
        DiagnosisConfig(**config)
    except (TypeError, ValueError) as exc:
        ap.error(f"--config: {exc}")
    if a.provenance:
        bench_provenance(a.generator or ("model", "impulses"), a.per_cell, a.max_length)
    if a.robustness:
        bench_robustness(a.generator or ("model", "impulses"), a.per_cell, a.dev, config)
    if a.real:
        bench_real()
    if a.chains:
        bench_chains(min(a.per_cell, 2), a.max_length)
    if a.speed:
        bench_speed()
    if a.memory:
        bench_memory(a.hours)
    if a.batch:
        bench_batch()
    return 1 if Targets.missed else 0


if __name__ == "__main__":
    raise SystemExit(main())
