"""Many threads calling the library at once: the same results as alone, quiet, no global state."""

from __future__ import annotations

import contextlib
import io
import json
import logging
import os
import sys
import warnings
from concurrent.futures import ThreadPoolExecutor

import numpy as np
import pytest

from cmtool import Channel, OperatingCondition, Recording, example_bearing
from cmtool.diagnose import DiagnosisConfig, diagnose
from cmtool.model import LocalizedDefect, simulate
from cmtool.synth import impulse_signal

FS = 20000.0


@pytest.fixture(scope="module")
def jobs():
    b = example_bearing()
    out = []
    for i, (fault, inner, outer, chain) in enumerate([("outer_race", 1800, 0, "none"),
                                                      ("inner_race", 1500, -600, "cepstrum"),
                                                      ("outer_race", 1200, 400, "synchronous")]):
        c = OperatingCondition.from_rpm(inner, outer)
        x = impulse_signal(b, c, fault, fs=FS, duration=0.5, rng=i)
        rec = Recording(data=x[None], fs=FS, channels=[Channel(name="acc", unit="m/s^2")],
                        bearing=b, condition=c)
        out.append((rec, DiagnosisConfig(preprocess=chain)))
    return out


def _diagnosis(job) -> str:
    rec, cfg = job
    return json.dumps(diagnose(rec, config=cfg).to_dict(include_spectrum=True), sort_keys=True)


def _state():
    loggers = {name: (lg.level, tuple(lg.handlers), lg.propagate, lg.disabled)
               for name, lg in logging.root.manager.loggerDict.items()
               if isinstance(lg, logging.Logger)}
    return (np.geterr(), tuple(warnings.filters), dict(os.environ), tuple(sys.path),
            logging.root.level, tuple(logging.root.handlers), logging.root.manager.disable,
            loggers, np.get_printoptions())


def test_diagnoses_in_threads_are_those_made_alone(jobs):
    alone = [_diagnosis(job) for job in jobs]
    with ThreadPoolExecutor(4) as pool:
        together = list(pool.map(lambda k: _diagnosis(jobs[k % len(jobs)]), range(12)))
    assert together == [alone[k % len(jobs)] for k in range(12)]


def test_simulations_in_threads_are_those_made_alone():
    b = example_bearing()
    cond = OperatingCondition.from_rpm(1000, 625, radial_load=300)
    defect = LocalizedDefect(location="outer_race", width=0.5e-3)

    def run(seed):
        return simulate(b, cond, defect, duration=0.05, fs=FS, rng=seed).casing_acceleration

    alone = [run(s) for s in (1, 2)]
    with ThreadPoolExecutor(4) as pool:
        together = list(pool.map(run, [1, 2, 1, 2]))
    assert all(np.array_equal(x, alone[k % 2]) for k, x in enumerate(together))


def test_library_calls_are_quiet_and_leave_global_state(jobs):
    before = _state()
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err), \
            warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        for job in jobs:
            _diagnosis(job)
        simulate(example_bearing(), OperatingCondition.from_rpm(1000, 625, radial_load=300),
                 LocalizedDefect(location="outer_race", width=0.5e-3), duration=0.05, fs=FS,
                 rng=1)
    assert (out.getvalue(), err.getvalue()) == ("", "")
    assert [str(w.message) for w in caught] == []
    assert _state() == before
