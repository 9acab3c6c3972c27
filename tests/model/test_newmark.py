"""The generic Newmark integrator against closed-form solutions."""

import warnings

import numpy as np
import pytest
from numpy.testing import assert_allclose

from cmtool.exceptions import InvalidParameterError, SimulationError
from cmtool.model import newmark


def linear(k: float, f=lambda t: 0.0):
    return lambda t, q, v: (-k * q + f(t), np.array([[k]]))


def test_undamped_oscillator_matches_cosine():
    # x'' + w^2 x = 0, x(0) = 1: x = cos(w t). Average-acceleration Newmark has a
    # period error of (w dt)^2 / 12, so with 200 steps per period the phase error
    # after 5 periods is 5 * 2 pi * (2 pi / 200)^2 / 12 = 2.6e-3 rad.
    w = 2 * np.pi * 50.0
    t = np.arange(1001) * (1 / 50.0 / 200)
    res = newmark([1.0], [[0.0]], linear(w * w), t, [1.0], [0.0])
    assert_allclose(res.q[0], np.cos(w * t), rtol=0, atol=3e-3)
    assert_allclose(res.v[0], -w * np.sin(w * t), rtol=0, atol=3e-3 * w)


def test_error_is_second_order_in_the_step():
    w = 2 * np.pi
    errors = []
    for n in (400, 800, 1600):
        t = np.linspace(0.0, 3.0, n + 1)
        res = newmark([2.0], [[0.0]], linear(2.0 * w * w), t, [1.0], [0.0])
        errors.append(np.max(np.abs(res.q[0] - np.cos(w * t))))
    ratios = np.array(errors[:-1]) / np.array(errors[1:])
    assert_allclose(ratios, 4.0, rtol=0.05)  # halving dt divides the error by 4


def test_energy_is_conserved_without_damping():
    # gamma = 1/2, beta = 1/4 conserves the energy of a linear system exactly.
    k, m = 1e4, 0.5
    t = np.linspace(0.0, 1.0, 5001)
    res = newmark([m], [[0.0]], linear(k), t, [1e-3], [0.3])
    energy = 0.5 * m * res.v[0] ** 2 + 0.5 * k * res.q[0] ** 2
    assert_allclose(energy, energy[0], rtol=1e-10)


def test_damped_forced_oscillator_reaches_the_steady_state_amplitude():
    m, c, k, f0, wf = 1.0, 4.0, 400.0, 2.0, 15.0
    t = np.linspace(0.0, 10.0, 20001)
    res = newmark([m], [[c]], linear(k, lambda t: f0 * np.cos(wf * t)), t, [0.0], [0.0])
    amplitude = f0 / np.hypot(k - m * wf**2, c * wf)
    late = res.q[0, t > 6.0]  # the transient decays as exp(-2 t)
    assert_allclose(np.max(np.abs(late)), amplitude, rtol=2e-3)


def test_nonlinear_newton_converges_in_few_iterations():
    # Hardening spring f = -(k q + k3 q^3).
    k, k3 = 100.0, 1e6
    t = np.linspace(0.0, 0.5, 2001)
    res = newmark([1.0], [[0.1]], lambda t, q, v: (-(k * q + k3 * q**3),
                                                   np.array([[k + 3 * k3 * q[0] ** 2]])),
                  t, [0.05], [0.0], tol=1e-10)
    assert res.iterations.max() <= 5
    energy = 0.5 * res.v[0] ** 2 + 0.5 * k * res.q[0] ** 2 + 0.25 * k3 * res.q[0] ** 4
    assert np.all(np.diff(energy) <= 1e-12)  # damping only removes energy


def test_a_correction_bound_saves_iterations_without_changing_the_solution():
    # Hardening spring: the remainder of linearising k3 q^3 over dq is at most
    # 3 k3 (|q| + |dq|) dq^2, and the Newton matrix is at least c0 m + c1 c.
    k, k3, m, c = 100.0, 1e6, 1.0, 0.1

    def force(t, q, v):
        return -(k * q + k3 * q**3), np.array([[k + 3 * k3 * q[0] ** 2]])

    def bound(t, q, dq, c0, c1, v):
        return 3 * k3 * (abs(q[0]) + abs(dq[0])) * dq[0] ** 2 / (c0 * m + c1 * c)

    t = np.linspace(0.0, 0.5, 2001)
    plain = newmark([m], [[c]], force, t, [0.05], [0.0], tol=1e-8)
    bounded = newmark([m], [[c]], force, t, [0.05], [0.0], tol=1e-8, correction_bound=bound)
    assert bounded.iterations.mean() < plain.iterations.mean() - 0.5
    # each accepted step is within tol of the converged one (in acceleration)
    assert_allclose(bounded.a, plain.a, rtol=0, atol=1e-6)


def test_nonconvergence_raises_with_the_time():
    t = np.linspace(0.0, 1.0, 11)
    with pytest.raises(SimulationError, match=r"did not converge at t = 0.1 s"):
        newmark([1.0], [[0.0]], lambda t, q, v: (-q**3 * 1e6, np.array([[1e-9]])),
                t, [1.0], [0.0], max_iter=3)


def test_divergence_raises():
    t = np.linspace(0.0, 1.0, 11)
    with pytest.raises(SimulationError, match="diverged"):
        newmark([1.0], [[0.0]], lambda t, q, v: (np.array([np.nan]), np.eye(1)),
                t, [1.0], [0.0], a0=[0.0])


def test_bad_time_grid_is_rejected():
    with pytest.raises(InvalidParameterError, match="equally spaced"):
        newmark([1.0], [[0.0]], linear(1.0), [0.0, 0.1, 0.3], [1.0], [0.0])


@pytest.mark.parametrize("shift", [0.0, 1.3e-7, 2.6e-7])
def test_linear_newton_converges_where_the_displacement_crosses_zero(shift):
    # q'' = -1e4 q with dt = 1e-7 across a zero of q: there the round-off of the
    # acceleration (c0 dt |v| eps ~ 1e-6) is set by the step's increment dt v, not
    # by |q|, and a correction at that level must count as converged (a linear
    # force needs one Newton solve and one confirming iteration).
    w, dt = 100.0, 1e-7
    t = np.arange(301) * dt
    phi = np.pi / 2 - 150 * dt * w + shift  # q = cos(w t + phi) is 0 after ~150 steps
    res = newmark([1.0], [[0.0]], linear(w * w), t, [np.cos(phi)], [-w * np.sin(phi)])
    assert res.iterations.max() <= 2
    assert_allclose(res.q[0], np.cos(w * t + phi), rtol=0, atol=1e-12)


def test_stalled_newton_advises_a_larger_tol_not_a_shorter_step():
    # A force whose own error (1e-4 N of jitter) is above tol: the corrections stall
    # near 1e-11 of the displacement, and a shorter step would not help.
    rng = np.random.default_rng(0)

    def force(t, q, v):
        return -1e4 * q + 1e-4 * rng.standard_normal(1), np.array([[1e4]])

    t = np.arange(11) * 1e-3
    with pytest.raises(SimulationError, match="stalled near the round-off.*raise tol"):
        newmark([1.0], [[0.0]], force, t, [1.0], [0.0], tol=1e-8)


def test_nonconvergence_far_from_round_off_advises_a_shorter_step():
    t = np.linspace(0.0, 1.0, 11)
    with pytest.raises(SimulationError, match="reduce the time step or raise max_iter"):
        newmark([1.0], [[0.0]], lambda t, q, v: (-q**3 * 1e6, np.array([[1e-9]])),
                t, [1.0], [0.0], max_iter=3)


T10 = np.arange(11) * 1e-3


@pytest.mark.parametrize("mass, match", [
    ([-1.0], "positive masses"),  # ran and diverged to 1e43 without a word
    ([0.0], "positive masses"),  # numpy's LinAlgError
    ([np.nan], "finite"),
    ([[1.0, 1.0], [1.0, 1.0]], "not positive definite"),
    ([[1.0, 0.5], [0.0, 1.0]], "not symmetric"),
    ([1.0, 1.0, 1.0], r"shape \(3,\)"),
])
def test_a_mass_that_is_not_positive_definite_is_refused(mass, match):
    n = 2 if np.ndim(mass) == 2 else 1
    force = lambda t, q, v: (-q, np.eye(n))  # noqa: E731
    with pytest.raises(InvalidParameterError, match=f"'mass' parameter.*{match}"):
        newmark(mass, np.zeros((n, n)), force, T10, np.ones(n), np.zeros(n))


def test_wrong_shapes_and_values_of_the_state_are_refused():
    with pytest.raises(InvalidParameterError, match=r"'a0' parameter.*shape \(1,\)"):
        newmark([1.0], [[0.0]], linear(1.0), T10, [1.0], [0.0], a0=[1.0, 2.0])
    with pytest.raises(InvalidParameterError, match=r"'v0' parameter.*shape \(1,\)"):
        newmark([1.0], [[0.0]], linear(1.0), T10, [1.0], [0.0, 1.0])
    with pytest.raises(InvalidParameterError, match="'q0' parameter.*finite"):
        newmark([1.0], [[0.0]], linear(1.0), T10, [np.inf], [0.0])
    with pytest.raises(InvalidParameterError, match="'q0' parameter.*text"):
        newmark([1.0], [[0.0]], linear(1.0), T10, "1", [0.0])
    with pytest.raises(InvalidParameterError, match="'q0' parameter.*finite real"):
        newmark([1.0], [[0.0]], linear(1.0), T10, ["1"], [0.0])  # numpy reads "1" as 1.0
    with pytest.raises(InvalidParameterError, match="'v0' parameter.*finite real"):
        newmark([1.0], [[0.0]], linear(1.0), T10, [1.0], [1j])
    with pytest.raises(InvalidParameterError, match=r"'damping' parameter.*1 x 1"):
        newmark([1.0], np.zeros((2, 2)), linear(1.0), T10, [1.0], [0.0])


def test_a_force_that_is_no_callable_or_returns_the_wrong_shape_is_named():
    with pytest.raises(TypeError, match="force must be a callable"):
        newmark([1.0], [[0.0]], 5, T10, [1.0], [0.0])
    with pytest.raises(InvalidParameterError,
                       match=r"'force' parameter.*f of shape \(1,\).*shape \(3,\)"):
        newmark([1.0], [[0.0]], lambda t, q, v: (np.zeros(3), np.eye(3)), T10, [1.0], [0.0])
    with pytest.raises(InvalidParameterError, match=r"'force' parameter.*k of shape \(1, 1\)"):
        newmark([1.0], [[0.0]], lambda t, q, v: (-q, np.eye(2)), T10, [1.0], [0.0],
                a0=[0.0])
    with pytest.raises(TypeError, match="must return a tuple"):
        newmark([1.0], [[0.0]], lambda t, q, v: 0.0, T10, [1.0], [0.0])
    with pytest.raises(TypeError, match="progress must be a callable"):
        newmark([1.0], [[0.0]], linear(1.0), T10, [1.0], [0.0], progress=3)


def test_a_symmetric_positive_definite_mass_matrix_is_accepted():
    # Two coupled masses: the full matrix and its eigen-decomposition agree.
    m = np.array([[2.0, 0.5], [0.5, 1.0]])
    k = np.array([[3.0, -1.0], [-1.0, 2.0]])
    res = newmark(m, np.zeros((2, 2)), lambda t, q, v: (-k @ q, k), T10, [1.0, 0.0],
                  [0.0, 0.0])
    energy = 0.5 * np.einsum("it,ij,jt->t", res.v, m, res.v) \
        + 0.5 * np.einsum("it,ij,jt->t", res.q, k, res.q)
    assert_allclose(energy, energy[0], rtol=1e-12)


@pytest.mark.parametrize("t", [["0", "0.1", "0.2"], np.array([0.0, 0.1, 0.2]) + 1e-3j,
                               [0.0, None, 0.2]])
def test_times_that_are_no_real_numbers_are_refused(t):
    # text was read as times, the imaginary part dropped with a warning, None made a NaN step
    with pytest.raises(InvalidParameterError, match="'t' parameter.*real times"):
        newmark([1.0], [[0.0]], linear(1.0), t, [1.0], [0.0])


@pytest.mark.parametrize(("force", "what"), [
    (lambda t, q, v: ("1.0", np.eye(1)), "f"),  # was numpy's "could not convert string"
    (lambda t, q, v: (-q + 1e-3j, np.eye(1)), "f"),  # the imaginary part was dropped
    (lambda t, q, v: (-q, np.eye(1), np.array([["0"]])), "c"),
])
def test_a_force_that_returns_no_real_numbers_is_named(force, what):
    with pytest.raises(InvalidParameterError, match=rf"'force' parameter.*real numbers.*its "
                                                    rf"{what} at t = 0 s"):
        newmark([1.0], [[0.0]], force, T10, [1.0], [0.0])


@pytest.mark.parametrize("t", [[0.0, [0.1, 0.2]], [0.0, np.nan, 0.2]])
def test_ragged_or_nan_times_are_refused_naming_t(t):
    # a ragged list raised numpy's "inhomogeneous shape" ValueError; NaN was blamed on 'dt'
    with pytest.raises(InvalidParameterError, match=r"^Invalid value for the 't' parameter\. "
                                                    r"Allowed values are arrays of finite real "
                                                    r"times \[s\]"):
        newmark([1.0], [[0.0]], linear(1.0), t, [1.0], [0.0])


@pytest.mark.parametrize(("name", "value", "allowed"), [
    ("gamma", 1e308, "numbers above 0 and at most 1"),
    ("gamma", 1.5, "numbers above 0 and at most 1"),
    ("beta", 1e308, "numbers above 0 and at most 0.5"),
    ("beta", 0.0, "numbers above 0 and at most 0.5"),
])
def test_newmark_parameters_beyond_their_family_are_refused_without_a_warning(name, value,
                                                                              allowed):
    # gamma = 1e308 overflowed to inf with a RuntimeWarning, then "the integration diverged"
    t = np.linspace(0.0, 1.0, 11)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        with pytest.raises(InvalidParameterError, match=rf"'{name}' parameter\. Allowed values "
                                                        rf"are {allowed}, but got"):
            newmark([1.0], [[0.0]], linear(1.0), t, [1.0], [0.0], **{name: value})
    edge = {"gamma": 1.0, "beta": 0.5}[name]  # the bounds are taken
    assert np.all(np.isfinite(newmark([1.0], [[0.0]], linear(1.0), t, [1.0], [0.0],
                                      **{name: edge}).q))
