"""Every public result of the model and the kinematics has a JSON-safe ``to_dict``."""

from __future__ import annotations

import json

import numpy as np
import pytest

from cmtool import OperatingCondition, example_bearing
from cmtool.model import LocalizedDefect, simulate, static_load_distribution


@pytest.fixture(scope="module")
def simulation():
    cond = OperatingCondition.from_rpm(1000, 625, radial_load=300)
    return simulate(example_bearing(), cond,
                    LocalizedDefect(location="outer_race", width=0.5e-3),
                    duration=0.05, fs=20000, rng=1)


def test_operating_condition_to_dict_is_json():
    cond = OperatingCondition.from_rpm(1000, -625, radial_load=300)
    d = json.loads(json.dumps(cond.to_dict(), allow_nan=False))
    assert d == {"inner_race_rpm": 1000.0, "outer_race_rpm": -625.0, "radial_load_n": 300.0,
                 "rotation": "counter-rotation"}


def test_static_solution_to_dict_is_json():
    b = example_bearing()
    s = static_load_distribution(b, OperatingCondition.from_rpm(1000, radial_load=300))
    d = json.loads(json.dumps(s.to_dict(), allow_nan=False))
    assert d["n_loaded"] == s.n_loaded and d["max_load_n"] == s.max_load
    assert np.array_equal(d["element_loads_n"], s.element_loads)
    assert len(d["element_angles_rad"]) == b.n_elements
    assert np.array_equal(d["natural_frequencies_hz"], s.natural_frequencies)


def test_simulation_result_to_dict_is_json(simulation):
    d = json.loads(json.dumps(simulation.to_dict(), allow_nan=False))
    assert d["fault"] == "outer_race" and d["n_samples"] == 1000 and d["seed"] == 1
    assert d["fs"] == 20000.0 and d["time_step_s"] == simulation.time_step
    assert d["condition"]["radial_load_n"] == 300.0 and d["speed"] is None
    assert d["defects"] == [{"location": "outer_race", "width": 0.5e-3, "position": 0.0}]
    assert d["bearing"] == simulation.bearing.to_dict()
    assert "casing_acceleration" not in d  # the signals only on request
    full = json.loads(json.dumps(simulation.to_dict(include_signals=True), allow_nan=False))
    assert np.array_equal(full["casing_acceleration"], simulation.casing_acceleration)
    assert np.array_equal(full["t_s"], simulation.t)
