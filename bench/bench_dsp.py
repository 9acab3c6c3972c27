"""Benchmarks of cmtool.dsp on one core; prints figures and ratios against baselines.

Run from the repository root::

    python bench/bench_dsp.py            # all four benchmarks (the HDF5 one writes ~370 MB)
    python bench/bench_dsp.py --quick    # skip the 1-hour HDF5 recording (uses 5 minutes)

Figures (best of ``--repeat`` runs, BLAS and FFT pinned to one thread):

1. fast kurtogram, nlevel=7, 2**19 samples (target <= 0.15 s); baseline: a direct
   implementation of Antoni's FIR tree (16-tap quasi-analytic filters, lfilter and
   decimation per node), written here for comparison; both best bands are printed.
2. multiscale morphological filter, 8 flat scales (3, 7, ..., 31), 2**20 samples,
   operator 'average' (target <= 0.2 s) and 'gradient'; baseline: the same operator
   composed from scipy.ndimage grey_opening / grey_closing.
3. squared envelope spectrum of 2**20 samples (target <= 0.1 s); baseline:
   scipy.signal.hilbert + numpy.fft.rfft + scipy.signal.get_window each call.
4. Welch squared envelope spectrum of a 1-hour 25.6 kHz recording streamed from a
   chunked HDF5 file (target: peak memory < 500 MB), run in a fresh process. Peak
   memory is measured three ways: tracemalloc (numpy registers its buffers with it)
   around the Welch call, the process peak RSS from resource.getrusage(RUSAGE_SELF)
   .ru_maxrss (whole process: interpreter, imports, file writing and the call), and
   VmHWM from /proc/self/status on Linux.
"""

from __future__ import annotations

import argparse
import os
import resource
import subprocess
import sys
import tempfile
import time
import tracemalloc
from pathlib import Path

os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
os.environ.setdefault("MKL_NUM_THREADS", "1")
os.environ.setdefault("NUMBA_NUM_THREADS", "1")

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import h5py
import numpy as np
from scipy import fft as sfft
from scipy import ndimage, signal
from threadpoolctl import threadpool_limits

from cmtool.dsp import (
    envelope_spectrum,
    envelope_spectrum_welch,
    fast_kurtogram,
    multiscale_morphological_filter,
)

FS = 25_600.0


def best_of(func, repeat):
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        out = func()
        times.append(time.perf_counter() - t0)
    return min(times), out


def impulse_train(n, fc, rng, *, rate=97.3, damping=1500.0, noise=0.3):
    t = np.arange(int(0.02 * FS)) / FS
    burst = np.exp(-damping * t) * np.sin(2 * np.pi * fc * t)
    x = np.zeros(n + burst.size)
    for start in np.arange(0.0, n / FS, 1 / rate):
        i = int(round(start * FS))
        x[i:i + burst.size] += burst
    return x[:n] + noise * rng.standard_normal(n)


# ----------------------------------------------------------------- 1. kurtogram baseline
def _tree_filters(n_taps=16, fc=0.4):
    h = signal.firwin(n_taps + 1, fc, window="hann")
    k = np.arange(n_taps + 1)
    h0 = h * np.exp(2j * np.pi * k * 0.125)   # quasi-analytic low half  [0, r/4]
    h1 = h * np.exp(2j * np.pi * k * 0.375)   # quasi-analytic high half [r/4, r/2]
    g = signal.firwin(n_taps + 1, fc * 2 / 3, window="hann")
    g3 = [g * np.exp(2j * np.pi * k * c) for c in (1 / 12, 3 / 12, 5 / 12)]
    return h0, h1, g3


def _sk(c):
    p = np.abs(c) ** 2
    return float(np.mean(p * p) / np.mean(p) ** 2 - 2)


def kurtogram_fir_tree(x, fs, nlevel):
    """Antoni's tree, directly: filter + decimate each node with lfilter (baseline)."""
    h0, h1, g3 = _tree_filters()
    rows = [[_sk(signal.hilbert(x - x.mean()))]]
    nodes = [x - x.mean()]
    for level in range(1, nlevel + 1):
        third = []
        for c in nodes if level >= 2 else []:  # 1/3 split of the previous binary level
            for i, g in enumerate(g3):
                y = signal.lfilter(g, 1.0, c)[::3]
                if i == 1:
                    y = y * (-1.0) ** np.arange(y.size)
                third.append(y)
        children = []
        for c in nodes:
            lo = signal.lfilter(h0, 1.0, c)[::2]
            hi = signal.lfilter(h1, 1.0, c)[::2]
            children += [lo, hi * (-1.0) ** np.arange(hi.size)]
        if level >= 2:
            rows.append([_sk(c) for c in third])
        rows.append([_sk(c) for c in children])
        nodes = children
    # rows: 0, 1, 1.6, 2, ...; find the best band
    best = max((v, r, i) for r, row in enumerate(rows) for i, v in enumerate(row))
    value, r, i = best
    n_bands = len(rows[r])
    bw = fs / 2 / n_bands
    return (i + 0.5) * bw, bw, value


def bench_kurtogram(repeat):
    rng = np.random.default_rng(7)
    x = impulse_train(2 ** 19, 7000.0, rng)
    fast_kurtogram(x[:4096], FS, nlevel=4)  # warm-up
    t_fast, kg = best_of(lambda: fast_kurtogram(x, FS, nlevel=7), repeat)
    t_base, base = best_of(lambda: kurtogram_fir_tree(x, FS, 7), max(1, repeat // 2))
    b = kg.best_band
    print(f"[kurtogram] fast_kurtogram nlevel=7, 2^19 samples: {t_fast * 1e3:7.1f} ms "
          f"(target <= 150 ms); FIR-tree baseline {t_base * 1e3:7.1f} ms; "
          f"speed-up x{t_base / t_fast:.1f}")
    print(f"[kurtogram]   best band (resonance at 7000 Hz): fast {b.center:.0f} Hz "
          f"+- {b.bandwidth / 2:.0f} Hz (level {b.level:.2f}, SK {b.kurtosis:.2f}); "
          f"FIR tree {base[0]:.0f} Hz +- {base[1] / 2:.0f} Hz (SK {base[2]:.2f})")


# ----------------------------------------------------------------- 2. morphology
def mmf_ndimage(x, scales, operator):
    outs = []
    for s in scales:
        if operator == "gradient":
            outs.append(ndimage.grey_dilation(x, size=s) - ndimage.grey_erosion(x, size=s))
        else:
            o = ndimage.grey_opening(x, size=s)
            c = ndimage.grey_closing(x, size=s)
            outs.append(0.5 * (ndimage.grey_opening(c, size=s) + ndimage.grey_closing(o, size=s)))
    return np.mean(outs, axis=0)


def bench_morphology(repeat):
    x = np.random.default_rng(1).standard_normal(2 ** 20)
    scales = list(range(3, 35, 4))
    multiscale_morphological_filter(x[:1000], scales=[3, 31])  # warm-up (numba cache)
    for op in ("average", "gradient"):
        t_ours, y = best_of(lambda op=op: multiscale_morphological_filter(
            x, scales=scales, operator=op), repeat)
        t_base, y_base = best_of(lambda op=op: mmf_ndimage(x, scales, op), max(1, repeat // 2))
        interior = slice(64, -64)  # ndimage pads by reflection, cmtool ignores the outside
        diff = float(np.max(np.abs(y[interior] - y_base[interior])))
        target = " (target <= 200 ms)" if op == "average" else ""
        print(f"[morphology] MMF {op:8s} 8 scales {scales[0]}..{scales[-1]}, 2^20 samples: "
              f"{t_ours * 1e3:7.1f} ms{target}; scipy.ndimage baseline {t_base * 1e3:7.1f} ms; "
              f"speed-up x{t_base / t_ours:.1f}; max interior difference {diff:.1e}")


# ----------------------------------------------------------------- 3. envelope spectrum
def envelope_spectrum_naive(x, fs):
    env = np.abs(signal.hilbert(x)) ** 2
    env -= env.mean()
    w = signal.get_window("hann", x.size)
    return np.abs(np.fft.rfft(env * w)) * 2 / w.sum()


def bench_envelope(repeat):
    rng = np.random.default_rng(2)
    t = np.arange(2 ** 20) / FS
    x = (1 + 0.3 * np.cos(2 * np.pi * 87.3 * t)) * np.cos(2 * np.pi * 5000 * t)
    x += 0.5 * rng.standard_normal(x.size)
    envelope_spectrum(x, FS)  # warm-up (window cache)
    t_ours, s = best_of(lambda: envelope_spectrum(x, FS), repeat)
    t_band, _ = best_of(lambda: envelope_spectrum(x, FS, band=(4000.0, 6000.0)), repeat)
    t_base, ref = best_of(lambda: envelope_spectrum_naive(x, FS), max(1, repeat // 2))
    diff = float(np.max(np.abs(s.amplitude[1:] - ref[1:])) / ref.max())
    p = s.peak_near(87.3, 1.0)
    print(f"[envelope] squared envelope spectrum, 2^20 samples: {t_ours * 1e3:7.1f} ms "
          f"(target <= 100 ms); with band (4-6 kHz) {t_band * 1e3:7.1f} ms; naive baseline "
          f"{t_base * 1e3:7.1f} ms; speed-up x{t_base / t_ours:.1f}; "
          f"max relative difference {diff:.1e}")
    print(f"[envelope]   line at 87.3 Hz: {p.freq:.3f} Hz, amplitude {p.amplitude:.4f} "
          f"(expected 2 m = 0.6)")


# ----------------------------------------------------------------- 4. Welch from HDF5
class RowView:
    """1-D lazy view of one row of a 2-D h5py dataset."""

    def __init__(self, dataset, row):
        self._ds = dataset
        self._row = row
        self.shape = (dataset.shape[1],)

    def __len__(self):
        return self.shape[0]

    def __getitem__(self, item):
        return self._ds[self._row, item]


def write_recording(path, seconds, *, block=2 ** 20):
    n = int(seconds * FS)
    rng = np.random.default_rng(3)
    with h5py.File(path, "w") as f:
        f.attrs["fs"] = FS
        ds = f.create_dataset("data", shape=(1, n), dtype="f4", chunks=(1, 65536))
        for a in range(0, n, block):
            b = min(n, a + block)
            t = np.arange(a, b) / FS
            x = (1 + 0.3 * np.cos(2 * np.pi * 87.3 * t)) * np.cos(2 * np.pi * 5000 * t)
            ds[0, a:b] = x + 0.5 * rng.standard_normal(b - a)
    return n


def vm_hwm_mb():
    """Peak RSS of this process image from /proc (Linux; reset by exec), else NaN."""
    try:
        for line in Path("/proc/self/status").read_text().splitlines():
            if line.startswith("VmHWM:"):
                return int(line.split()[1]) / 1024
    except OSError:
        pass
    return float("nan")


def bench_welch(seconds):
    rss0 = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "long.h5"
        t0 = time.perf_counter()
        n = write_recording(path, seconds)
        t_write = time.perf_counter() - t0
        size_mb = path.stat().st_size / 1e6
        rss1 = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
        with h5py.File(path, "r") as f:
            view = RowView(f["data"], 0)
            tracemalloc.start()
            t0 = time.perf_counter()
            s = envelope_spectrum_welch(view, FS, nperseg=2 ** 16, band=(4000.0, 6000.0))
            t_welch = time.perf_counter() - t0
            _, peak_traced = tracemalloc.get_traced_memory()
            tracemalloc.stop()
        rss2 = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024  # peak so far
    p = s.peak_near(87.3, 1.0)
    print(f"[welch] {seconds / 3600:.3g} h at 25.6 kHz = {n} samples ({size_mb:.0f} MB float32 "
          f"file, written in {t_write:.1f} s), nperseg 2^16, 50 % overlap, band 4-6 kHz: "
          f"{s.n_averages} segments in {t_welch:.1f} s")
    print(f"[welch]   peak memory: tracemalloc {peak_traced / 1e6:.1f} MB during the call; "
          f"process peak RSS {rss2:.0f} MB (before writing {rss0:.0f} MB, after writing "
          f"{rss1:.0f} MB); /proc VmHWM {vm_hwm_mb():.0f} MB (target < 500 MB); "
          f"line at 87.3 Hz: {p.freq:.3f} Hz, "
          f"amplitude {p.amplitude:.4f} (expected 0.6)")


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=5)
    parser.add_argument("--quick", action="store_true",
                        help="stream 5 minutes instead of 1 hour in the HDF5 benchmark")
    parser.add_argument("--only", choices=["kurtogram", "morphology", "envelope", "welch"])
    args = parser.parse_args(argv)
    print(f"numpy {np.__version__}, scipy fft workers {sfft.get_workers()}, "
          f"CPU count {os.cpu_count()}; one thread for BLAS/OpenMP")
    if args.only is None:
        # A fresh process, started first: Linux carries ru_maxrss over fork and exec, so
        # a child started after the runs below would report their peak, not its own.
        cmd = [sys.executable, __file__, "--only", "welch"] + (["--quick"] if args.quick else [])
        sys.stdout.flush()
        subprocess.run(cmd, check=True)
    with threadpool_limits(limits=1):
        if args.only in (None, "kurtogram"):
            bench_kurtogram(args.repeat)
        if args.only in (None, "morphology"):
            bench_morphology(args.repeat)
        if args.only in (None, "envelope"):
            bench_envelope(args.repeat)
        if args.only == "welch":
            bench_welch(300.0 if args.quick else 3600.0)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
