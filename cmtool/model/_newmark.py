"""A generic Newmark-beta integrator with Newton-Raphson: the readable reference.

It knows nothing about bearings (after ROSS's ``newmark`` in ross/utils.py). The
production path is the compiled kernel in ``_kernel.py``, tested against this.
"""

from __future__ import annotations

import logging
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .._validation import (
    check_callback,
    check_in_range,
    check_int,
    check_positive,
    invalid,
    real_array,
)
from ..exceptions import InvalidParameterError, SimulationError

__all__ = ["NewmarkResult", "newmark"]

logger = logging.getLogger(__name__)

_ROUNDOFF = 8.0 * np.finfo(np.float64).eps  # a correction this small is round-off
_STALLED = 1e-9  # a correction this small (relative) that fails the tests has stalled

ForceFunction = Callable[[float, NDArray[np.float64], NDArray[np.float64]],
                         tuple[NDArray[np.float64], ...]]
CorrectionBound = Callable[[float, NDArray[np.float64], NDArray[np.float64], float, float,
                            NDArray[np.float64]], float]


@dataclass(frozen=True, slots=True, kw_only=True, eq=False)
class NewmarkResult:
    """Time history from :func:`newmark`.

    Attributes
    ----------
    t : ndarray, shape (n_steps + 1,)
        The times [s] given to :func:`newmark`.
    q, v, a : ndarray, shape (n_dof, n_steps + 1)
        Displacement, velocity and acceleration of each degree of freedom at each
        time, in the units of ``q0`` (and per second, per second squared).
    iterations : ndarray of int, shape (n_steps,)
        Newton iterations of each step.
    """

    t: NDArray[np.float64]
    q: NDArray[np.float64]
    v: NDArray[np.float64]
    a: NDArray[np.float64]
    iterations: NDArray[np.int64]


class _Shape(str):
    """A shape shown in a message as the words it holds (``repr`` without quotes)."""

    def __repr__(self) -> str:
        return str(self)


def _shape_of(x: NDArray[np.float64]) -> _Shape:
    return _Shape(f"an array of shape {x.shape}")


def _finite_array(name: str, value: ArrayLike) -> NDArray[np.float64]:
    return real_array(name, value, "arrays of finite real numbers")


def _state_vector(name: str, value: ArrayLike, n: int) -> NDArray[np.float64]:
    x = _finite_array(name, value)
    if x.shape != (n,):
        raise invalid(name, f"arrays of shape ({n},), the shape of q0", _shape_of(x))
    return x


def _mass_matrix(mass: ArrayLike, n: int) -> NDArray[np.float64]:
    """Return the n x n mass matrix: symmetric positive definite, else raise."""
    m = _finite_array("mass", mass)
    allowed = (f"vectors of {n} positive masses and symmetric positive definite {n} x {n} "
               f"matrices (q0 has {n} degrees of freedom)")
    if m.ndim == 1:
        if m.shape != (n,):
            raise invalid("mass", allowed, _shape_of(m))
        if not np.all(m > 0.0):
            raise invalid("mass", allowed, m.tolist())
        return np.diag(m)
    if m.shape != (n, n):
        raise invalid("mass", allowed, _shape_of(m))
    if np.max(np.abs(m - m.T)) > 1e-12 * np.max(np.abs(m)):
        raise invalid("mass", allowed, _Shape("a matrix that is not symmetric"))
    try:
        np.linalg.cholesky(m)
    except np.linalg.LinAlgError:
        raise invalid("mass", allowed,
                      _Shape("a matrix that is not positive definite")) from None
    return m


def _returned(what: str, value: Any, t: float) -> NDArray[np.float64]:
    """Return ``value``, a return of ``force``, as float64; refuse text and complex numbers.

    A cast would read ``"1"`` as 1.0 and drop an imaginary part (with a warning only).
    """
    raw = np.asarray(value)
    if raw.dtype.kind not in "iuf":
        raise InvalidParameterError(
            f"Invalid value for the 'force' parameter: force(t, q, v) must return real "
            f"numbers, but its {what} at t = {t:.6g} s holds values of type {raw.dtype}.")
    return raw.astype(np.float64, copy=False)


def _evaluate(force: ForceFunction, t: float, q: NDArray[np.float64],
              v: NDArray[np.float64], n: int
              ) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64] | None]:
    """Return ``(f, k, c or None)`` from ``force(t, q, v)``, checked against ``n`` DOF."""
    out = force(t, q, v)
    if not isinstance(out, tuple | list) or len(out) not in (2, 3):
        raise TypeError(f"force(t, q, v) must return a tuple (f, k) or (f, k, c), got "
                        f"{type(out).__name__}" + (f" of length {len(out)}"
                                                    if isinstance(out, tuple | list) else ""))
    f = _returned("f", out[0], t)
    k = _returned("k", out[1], t)
    c = None if len(out) == 2 else _returned("c", out[2], t)
    for what, x, shape in (("f", f, (n,)), ("k", k, (n, n)), ("c", c, (n, n))):
        if x is not None and x.shape != shape:
            raise InvalidParameterError(
                f"Invalid value for the 'force' parameter: force(t, q, v) must return "
                f"{what} of shape {shape} (q0 has {n} degrees of freedom), but it "
                f"returned one of shape {x.shape} at t = {t:.6g} s.")
    return f, k, c


def _roundoff_scale(qn: NDArray[np.float64], vn: NDArray[np.float64],
                    an: NDArray[np.float64], dt: float) -> float:
    """Return the displacement [units of q] whose round-off bounds a step's corrections.

    The acceleration ``c0 (q - qn) - vn / (beta dt) - (1/(2 beta) - 1) an`` is a sum
    of terms of size ``c0 |q|``, ``c0 |qn|``, ``c0 dt |vn|`` and ``c0 dt^2 |an|``
    that cancel to the (much smaller) acceleration; their rounding, divided by
    ``c0``, is a few machine epsilons of the largest of ``|q|``, ``|qn|``,
    ``dt |vn|`` and ``dt^2 |an|``. Near a zero of ``q`` the step's increment
    ``dt vn`` still sets that floor: no Newton correction can go below it.
    """
    return float(max(np.max(np.abs(qn)), dt * np.max(np.abs(vn)),
                     dt * dt * np.max(np.abs(an))))


def _no_convergence(tn: float, max_iter: int, step_size: float, scale: float, c0: float,
                    tol: float) -> SimulationError:
    """Return the error of a step whose Newton iteration did not converge, with advice."""
    head = (f"Newton did not converge at t = {tn:.6g} s after {max_iter} iterations "
            f"(last correction {step_size:.3g}, which changes the acceleration by "
            f"{c0 * step_size:.3g} against tol = {tol:.3g})")
    if step_size <= _STALLED * scale:
        # within 1e-9 of the state: Newton has converged as far as the force's own
        # rounding allows; a shorter step would raise c0 and make this worse
        return SimulationError(
            f"{head}; the corrections have stalled near the round-off of the "
            f"displacements (scale {scale:.3g}): raise tol. A shorter time step would not "
            "help: it raises the acceleration change of such a correction.")
    return SimulationError(f"{head}; reduce the time step or raise max_iter.")


def newmark(mass: ArrayLike, damping: ArrayLike, force: ForceFunction, t: ArrayLike,
            q0: ArrayLike, v0: ArrayLike, *, gamma: float = 0.5, beta: float = 0.25,
            tol: float = 1e-8, max_iter: int = 50, a0: ArrayLike | None = None,
            correction_bound: CorrectionBound | None = None,
            progress: Callable[[int, int], None] | None = None) -> NewmarkResult:
    """Integrate ``M a + C v = f(t, q, v)`` with Newmark-beta and Newton-Raphson.

    Parameters
    ----------
    mass : array_like, shape (n,) or (n, n)
        Mass matrix M: finite, symmetric and positive definite (a vector is its
        diagonal, every entry positive). A singular M (a massless degree of
        freedom) is refused: the initial acceleration solves ``M a0 = ...``.
    damping : array_like, shape (n, n)
        Damping matrix C, finite (need not be symmetric).
    force : callable
        ``force(t, q, v) -> (f, k)`` or ``(f, k, c)``: every force but ``-C v``
        (shape (n,)), the tangent stiffness ``k = -df/dq`` and, optionally, the
        tangent damping ``c = -df/dv`` (shape (n, n)) of a velocity-dependent ``f``;
        without it that dependence is not linearised. Each return is checked
        against these shapes.
    t : array_like, shape (n_steps + 1,)
        Equally spaced times [s].
    q0, v0 : array_like, shape (n,)
        Initial displacement and velocity, finite; ``q0`` sets the number ``n``
        of degrees of freedom.
    gamma, beta : float, optional
        Newmark parameters; 1/2 and 1/4 (average acceleration: unconditionally
        stable, second order, no numerical damping). ``0 < gamma <= 1`` and
        ``0 < beta <= 1/2``: the weights of the step's two accelerations in the
        velocity and displacement updates.
    tol : float, optional
        Newton stops when the correction changes every acceleration by less
        than ``tol`` (in the units of ``a``), or is at the round-off level of
        the step (8 machine epsilons of the largest of ``|q|``, ``|q_n|``,
        ``dt |v_n|`` and ``dt^2 |a_n|``: the terms whose rounding the
        acceleration carries, so also where ``q`` passes through zero).
    max_iter : int, optional
        Newton iterations per step before a :class:`SimulationError`.
    a0 : array_like, shape (n,), or None, optional
        Initial acceleration, finite; None solves ``M a0 = f(t0, q0, v0) - C v0``.
    correction_bound : callable or None, optional
        ``correction_bound(t, q, dq, c0, c1, v) -> float``: an upper bound on the
        largest component of the correction that would follow the update
        ``q -> q + dq`` (``v``: the velocity at ``q``, which changes by ``c1 dq``),
        whose Newton matrix is ``c0 M + c1 (C + c) + k``. Newton also
        stops when ``c0`` times the bound is below ``tol``, which saves the
        confirming iteration when the force is nearly linear over ``dq``. None
        (default): only the correction itself is tested.
    progress : callable or None, optional
        Called as ``progress(done_steps, total_steps)`` now and then.

    Returns
    -------
    NewmarkResult

    Raises
    ------
    InvalidParameterError
        For a time grid that is not real numbers, equally spaced and increasing, a
        mass that is not symmetric positive definite, arrays of the wrong shape or
        not finite, a ``force`` that returns arrays of the wrong shape or of no
        real numbers (text, complex), ``beta`` or ``gamma`` out of their ranges, or
        non-positive ``tol`` or ``max_iter``.
    TypeError
        If ``force`` is not callable or does not return a tuple of two or three,
        or ``correction_bound`` or ``progress`` is neither None nor callable.
    SimulationError
        If Newton does not converge or the solution stops being finite.

    Notes
    -----
    At step ``n -> n+1`` (Newmark 1959), with ``Delta = q_{n+1} - q_n``::

        a_{n+1} = Delta / (beta dt^2) - v_n / (beta dt) - (1/(2 beta) - 1) a_n
        v_{n+1} = v_n + dt ((1 - gamma) a_n + gamma a_{n+1})

    and Newton solves ``R(q_{n+1}) = f - M a_{n+1} - C v_{n+1} = 0`` with the
    Jacobian ``M/(beta dt^2) + C gamma/(beta dt) + k``.

    References
    ----------
    N. M. Newmark, "A method of computation for structural dynamics", J. Eng.
    Mech. Div. ASCE 85 (1959) 67-94.

    Examples
    --------
    An undamped oscillator, x'' + x = 0, against cos(t):

    >>> import numpy as np
    >>> t = np.linspace(0.0, 10.0, 2001)
    >>> res = newmark([1.0], [[0.0]], lambda t, q, v: (-q, np.eye(1)), t, [1.0], [0.0])
    >>> print(f"{abs(res.q[0, -1] - np.cos(10.0)):.1e}")
    1.1e-05
    """
    # "0.1" is no time, a cast would drop an imaginary part; a ragged list raised numpy's
    # "inhomogeneous shape" ValueError
    t = real_array("t", t, "arrays of finite real times [s]")
    if t.ndim != 1 or t.size < 2:
        raise InvalidParameterError("'t' must be a 1-D array of at least two times.")
    dt = float(t[1] - t[0])
    check_positive("dt", dt)
    if not np.allclose(np.diff(t), dt, rtol=1e-9, atol=0.0):
        raise InvalidParameterError("'t' must be equally spaced.")
    # the updates weigh the step's two accelerations, (1 - gamma, gamma) and
    # (1/2 - beta, beta): beyond 1 and 1/2 they extrapolate (gamma = 1e308 overflowed to
    # inf with a warning, then "diverged")
    check_in_range("beta", beta, "numbers above 0 and at most 0.5", lambda b: 0.0 < b <= 0.5)
    check_in_range("gamma", gamma, "numbers above 0 and at most 1", lambda g: 0.0 < g <= 1.0)
    check_positive("tol", tol)
    max_iter = check_int("max_iter", max_iter, minimum=1)
    if not callable(force):
        raise TypeError("force must be a callable force(t, q, v) -> (f, k) or (f, k, c), "
                        f"got {type(force).__name__}")
    check_callback("correction_bound", correction_bound,
                   "correction_bound(t, q, dq, c0, c1, v) -> float")
    check_callback("progress", progress, "progress(done, total)")
    q = _finite_array("q0", q0)
    if q.ndim != 1 or q.size == 0:
        raise invalid("q0", "1-D arrays of at least one displacement", _shape_of(q))
    n = q.size
    m = _mass_matrix(mass, n)
    c = _finite_array("damping", damping)
    if c.shape != (n, n):
        raise invalid("damping", f"{n} x {n} matrices (q0 has {n} degrees of freedom)",
                      _shape_of(c))
    v = _state_vector("v0", v0, n)
    if a0 is None:
        f = _evaluate(force, t[0], q, v, n)[0]
        a = np.linalg.solve(m, f - c @ v)
    else:
        a = _state_vector("a0", a0, n)
    c0 = 1.0 / (beta * dt * dt)
    c1 = gamma / (beta * dt)
    n_steps = t.size - 1
    out_q, out_v, out_a = (np.empty((n, t.size)) for _ in range(3))
    out_q[:, 0], out_v[:, 0], out_a[:, 0] = q, v, a
    iterations = np.zeros(n_steps, dtype=np.int64)
    report = max(1, n_steps // 100)
    for step in range(n_steps):
        tn = t[step + 1]
        qn, vn, an = q, v, a
        q = qn + dt * vn + 0.5 * dt * dt * an  # predictor: constant acceleration
        # the displacement scale of the step's round-off (see _roundoff_scale)
        step_scale = _roundoff_scale(qn, vn, an, dt)
        for it in range(1, max_iter + 1):
            iterations[step] = it
            a = c0 * (q - qn) - vn / (beta * dt) - (0.5 / beta - 1.0) * an
            v = vn + dt * ((1.0 - gamma) * an + gamma * a)
            f, k, tangent_damping = _evaluate(force, tn, q, v, n)
            residual = f - m @ a - c @ v
            c_newton = c if tangent_damping is None else c + tangent_damping
            dq = np.linalg.solve(c0 * m + c1 * c_newton + k, residual)
            q_before, q = q, q + dq
            if not np.all(np.isfinite(q)):
                raise SimulationError(f"The integration diverged at t = {tn:.6g} s "
                                      "(non-finite displacement).")
            step_size = np.max(np.abs(dq))
            scale = max(step_scale, np.max(np.abs(q)))
            if c0 * step_size <= tol or step_size <= _ROUNDOFF * scale:
                break
            if correction_bound is not None and \
                    c0 * correction_bound(tn, q_before, dq, c0, c1, v) <= tol:
                break
        else:
            raise _no_convergence(tn, max_iter, step_size, scale, c0, tol)
        a = c0 * (q - qn) - vn / (beta * dt) - (0.5 / beta - 1.0) * an
        v = vn + dt * ((1.0 - gamma) * an + gamma * a)
        out_q[:, step + 1], out_v[:, step + 1], out_a[:, step + 1] = q, v, a
        if progress is not None and (step + 1) % report == 0:
            progress(step + 1, n_steps)
    logger.debug("newmark: %d steps, %.2f Newton iterations per step", n_steps,
                 iterations.mean())
    return NewmarkResult(t=t, q=out_q, v=out_v, a=out_a, iterations=iterations)
