"""The bound that lets Newton stop one iteration early is an upper bound."""

from __future__ import annotations

import math

import numpy as np
import pytest

from cmtool import OperatingCondition, example_bearing
from cmtool.bearing import get_bearing
from cmtool.model import LocalizedDefect, ModelParameters
from cmtool.model._equations import build_system, slip_process
from cmtool.model._static import solve_static

DT = 4e-6
C0, C1 = 4.0 / DT**2, 2.0 / DT  # Newmark gamma 1/2, beta 1/4


def newton_corrections(system, t, qn, vn, an, q):
    """Two Newton corrections from ``q`` for the step ending at ``t``."""
    mass = np.diag(system.mass)

    def correction(q):
        a = C0 * (q - qn) - 4.0 / DT * vn - an
        v = vn + 0.5 * DT * (an + a)
        f, k = system.force(t, q, v)
        return np.linalg.solve(C0 * mass + C1 * system.damping + k,
                               f - mass @ a - system.damping @ v)

    dq1 = correction(q)
    return dq1, correction(q + dq1)


@pytest.mark.parametrize("bearing", [example_bearing(), get_bearing("skf-6205")],
                         ids=["roller", "ball"])
def test_the_bound_exceeds_the_next_correction(bearing):
    params = ModelParameters()
    cond = OperatingCondition.from_rpm(1000, -625, radial_load=300)
    defect = LocalizedDefect(location="outer_race", width=0.5e-3)
    rng = np.random.default_rng(7)
    system = build_system(bearing, cond, (defect,), params,
                          slip_process(0.1, params, np.random.default_rng(1)))
    finite = 0
    for trial in range(300):
        t = rng.uniform(0.0, 0.05)
        qn = np.zeros(6)
        qn[:4] = solve_static(system, t).displacement
        qn[4:] = qn[2:4]
        # predictor errors from round-off size up to a sizeable fraction of the deflection
        scale = 10.0 ** rng.uniform(-13, -7)
        q = qn + scale * rng.standard_normal(6)
        vn, an = 1e-3 * rng.standard_normal(6), rng.standard_normal(6)
        dq1, dq2 = newton_corrections(system, t, qn, vn, an, q)
        bound = system.next_correction_bound(t, q, dq1, C0, C1)
        if math.isfinite(bound):
            finite += 1
            # the true correction, up to the round-off of the second solve
            assert np.max(np.abs(dq2)) <= bound + 1e-13 * np.max(np.abs(q)), (trial, scale)
    assert finite >= 100  # the bound is usable, not always infinite
