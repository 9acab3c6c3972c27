"""The compiled kernels' Newton stop: a correction at round-off converges, also at q = 0."""

from __future__ import annotations

import numpy as np
import pytest

from cmtool import OperatingCondition, example_bearing
from cmtool.model import ModelParameters, _kernel
from cmtool.model._simulate import _NO_KIN, _kernel_inputs, prepare_system
from cmtool.model._slip import slip_process

DT = 1e-6


@pytest.mark.parametrize("params", [ModelParameters.paper(),
                                    ModelParameters(lubricant_viscosity=None, waviness=0.0)],
                         ids=["paper", "realistic"])
def test_races_moving_together_through_zero_converge(params):
    # Both races alike (same mass, no damping, no support spring, no load) move
    # together at 1 m/s through q = 0 with zero clearance: every element sits
    # exactly at the edge of contact, so the bound on the next correction is
    # infinite and only the round-off test can stop Newton. The acceleration's
    # round-off (eps 4 |v| / dt ~ 1e-9 m/s^2) is above tol = 1e-12 while |q| ~ 0:
    # the step's increment dt |v|, not |q|, sets the round-off scale.
    gen = np.random.default_rng(1)
    cond = OperatingCondition.from_rpm(1000, -625, radial_load=300)
    system, _ = prepare_system(example_bearing(), cond, (), params,
                               slip_process(0.01, params, gen), gen)
    run_chunk, p, oc, osn, *tables = _kernel_inputs(system, DT, 1.0, params)
    for key in ("P_G0", "P_WX", "P_WY", "P_UI", "P_UO", "P_KS", "P_CI", "P_CO",
                "P_TRANSFER"):
        p[getattr(_kernel, key)] = 0.0
    p[_kernel.P_MO] = p[_kernel.P_MI]
    p[_kernel.P_TOL] = 1e-12
    eps, s_int = np.zeros(64), np.zeros(64)
    n_steps = 300
    decim = 1
    for shift in np.arange(40) * 1.3e-7:
        state = np.zeros(18)
        v = np.array([0.6, 0.8])
        state[0:2] = state[2:4] = -(150 * DT - shift) * v  # q = 0 about step 150
        state[6:8] = state[8:10] = v
        out = np.zeros((_kernel.N_OUT, decim, n_steps + 4))
        info = np.zeros(4)
        code = run_chunk(p, oc, osn, system.defect_ints, system.defect_vals, eps, s_int,
                         _NO_KIN, *tables, state, 0, n_steps, out, 0, info)
        assert code == _kernel.OK, (shift, info)
        assert info[1] <= 2  # the worst step: one solve and one confirming iteration
