"""Static equilibrium of the loaded bearing: load distribution and linearised modes."""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any, NoReturn, TypeVar

import numpy as np
from numpy.typing import NDArray

from .._frozen import ReadOnlyArrays
from .._validation import invalid
from ..bearing import BearingGeometry, OperatingCondition
from ..exceptions import InvalidParameterError, SimulationError
from ._equations import BearingSystem, build_system
from ._limits import (
    check_compression,
    check_race_speeds,
    check_radial_load,
    check_support,
    check_types,
)
from ._parameters import ModelParameters

__all__ = ["StaticSolution", "check_contact_damping", "contact_damping_bound",
           "contact_time_constant", "refuse_contact_damping",
           "solve_under_contact_damping", "static_load_distribution"]

_T = TypeVar("_T")


@dataclass(frozen=True, slots=True, kw_only=True, eq=False)
class StaticSolution(ReadOnlyArrays):
    """The bearing at rest under its radial load.

    Attributes
    ----------
    displacement : ndarray, shape (4,)
        ``[x_i, y_i, x_o, y_o]`` [m].
    element_angles : ndarray, shape (Z,)
        theta_j [rad].
    element_loads : ndarray, shape (Z,)
        Q_j [N].
    n_loaded : int
        Elements carrying more than 0.1 % of the radial load (the lubricant film
        gives the others a vanishing share).
    max_load : float
        Largest element load [N].
    natural_frequencies : ndarray, shape (4,)
        Of the system linearised about this state [Hz], ascending.
    """

    displacement: NDArray[np.float64]
    element_angles: NDArray[np.float64]
    element_loads: NDArray[np.float64]
    n_loaded: int
    max_load: float
    natural_frequencies: NDArray[np.float64]

    def __post_init__(self) -> None:
        for name in ("displacement", "element_angles", "element_loads", "natural_frequencies"):
            getattr(self, name).setflags(write=False)

    def to_dict(self) -> dict[str, Any]:
        """Return the solution as JSON-safe values (lists of floats, SI units)."""
        return {"displacement_m": self.displacement.tolist(),
                "element_angles_rad": self.element_angles.tolist(),
                "element_loads_n": self.element_loads.tolist(),
                "n_loaded": int(self.n_loaded), "max_load_n": float(self.max_load),
                "natural_frequencies_hz": self.natural_frequencies.tolist()}


def solve_static(system: BearingSystem, t: float = 0.0) -> StaticSolution:
    """Newton on the relative race displacement ``u`` with step halving.

    Solves ``sum_j F_j(u) e_j = F_inner(t)`` (the load the inner race carries),
    then ``k_s q_o = sum_j F_j e_j + F_outer(t)``; ``F_j`` includes the contact
    damping of the elements' rolling through the load zone (races at rest).
    """
    f_ext = system.external(t)
    target = f_ext[0:2]
    size = math.hypot(*target)
    if size == 0.0:
        raise InvalidParameterError(
            "The model needs a radial load: with none, the inner race floats in the "
            "clearance. Give the operating condition a radial_load > 0."
        )
    # One element carrying the whole load overestimates the approach: start there,
    # on the stiff side, where Newton on this convex problem converges.
    gap = float(np.max(system.gaps(t)))
    squeeze = (size / system.stiffness) ** (1.0 / system.exponent)
    q = np.zeros(6)

    def residual(u: NDArray[np.float64]) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        q[0:2], q[2:4] = u, 0.0
        _, fc, kc, _ = system.contact(q, t)
        return fc - target, kc

    # With a large clearance and the load between two elements that start can leave both
    # out of contact (u cos(beta) < C_r/2) and Newton stalls; only then (so that every
    # state solved before is solved the same way), start where the two elements either
    # side of the load, within 2 pi / Z of it, are compressed.
    for approach in (gap + squeeze, gap / math.cos(min(2.0 * math.pi / system.n_elements,
                                                       1.0)) + squeeze):
        u = approach * target / size
        # a residual beyond float64 (contact_damping = 1e300) leaked numpy's overflow
        # warning from the norms before the failure below, which names the cause
        with np.errstate(over="ignore", invalid="ignore"):
            r, kc = residual(u)
            for _ in range(200):
                if np.max(np.abs(r)) <= 1e-10 * size:
                    break
                try:
                    step = np.linalg.solve(kc, -r)
                except np.linalg.LinAlgError:
                    step = -r / (system.exponent * system.stiffness
                                 * approach ** (system.exponent - 1))
                lam = 1.0
                while lam > 1e-6:
                    r_new, kc_new = residual(u + lam * step)
                    if np.linalg.norm(r_new) < np.linalg.norm(r):
                        break
                    lam *= 0.5
                u = u + lam * step
                r, kc = r_new, kc_new
            else:
                continue
        break
    else:
        with np.errstate(over="ignore", invalid="ignore"):
            last = float(np.linalg.norm(r))
        raise SimulationError(
            f"The static load distribution did not converge under {size:.6g} N (last "
            f"residual {last:.3g} N); check the stiffness and the load."
        )
    q[0:2], q[2:4] = u, 0.0
    loads, fc, kc, _ = system.contact(q, t)
    kc = 0.5 * (kc + kc.T)  # the rotation term of contact damping is not a stiffness
    q_outer = (fc + f_ext[2:4]) / system.support_stiffness
    disp = np.concatenate([u + q_outer, q_outer])
    k = np.zeros((4, 4))
    k[0:2, 0:2] = kc
    k[0:2, 2:4] = k[2:4, 0:2] = -kc
    k[2:4, 2:4] = kc + system.support_stiffness * np.eye(2)
    scale = 1.0 / np.sqrt(system.mass[:4])  # K x = w^2 M x with M diagonal
    with np.errstate(over="ignore", invalid="ignore"):  # refused below, not warned
        scaled = scale[:, None] * k * scale[None, :]
    if not np.all(np.isfinite(scaled)):  # eigvalsh raised numpy's LinAlgError
        raise InvalidParameterError(
            "The linearised stiffness over the masses overflows (inner_race_mass = "
            f"{system.mass[0]:g} kg, outer_race_mass = {system.mass[2]:g} kg, "
            f"outer_support_stiffness = {system.support_stiffness:g} N/m); give masses "
            "in kg and stiffnesses in N/m.")
    eig = np.linalg.eigvalsh(scaled)
    freqs = np.sqrt(np.maximum(eig, 0.0)) / (2.0 * math.pi)
    return StaticSolution(
        displacement=disp,
        element_angles=system.element_angles(t),
        element_loads=loads,
        n_loaded=int(np.count_nonzero(loads > 1e-3 * size)),
        max_load=float(np.max(loads)),
        natural_frequencies=np.sort(freqs),
    )


# Largest alpha |d(delta)/dt| of a loaded element at rest that the contact damping may give:
# Hunt and Crossley's alpha v = 3 (1 - e) / 2 for an impact at v with restitution e, so 1/2
# is e = 2/3, within the small losses their law was made for (steel on steel: e near 0.9).
# Measured on the NU 1004 (default and paper models, 1000-300 000 rpm, 30-3000 N): the
# static load distribution fails from 1.3 to 4.5 times the alpha this allows, never below.
_MAX_DAMPING_FACTOR = 0.5


def _smooth_contacts(system: BearingSystem, static: StaticSolution, t: float
                     ) -> tuple[NDArray[np.float64], BearingSystem, float, float]:
    """Element angles at ``t``, the system without its defect, the races' relative offset."""
    smooth = dataclasses.replace(system, defect_ints=system.defect_ints[:0],
                                 defect_vals=system.defect_vals[:0])
    ux = float(static.displacement[0] - static.displacement[2])
    uy = float(static.displacement[1] - static.displacement[3])
    return system.element_angles(t), smooth, ux, uy


def contact_damping_bound(system: BearingSystem, static: StaticSolution, t: float = 0.0
                          ) -> float:
    """Largest Hunt-Crossley alpha [s/m] for the elements' compression rates at ``static``.

    ``d(delta)/dt`` is each loaded element's compression rate with the races at
    rest: the cage carries the elements through the displaced races and the
    raceway profiles pass under them. A defect's edges, which an element meets
    for an instant, are left out. The bound keeps ``alpha |d(delta)/dt|`` within
    :data:`_MAX_DAMPING_FACTOR`; infinite when no loaded element moves.
    """
    theta, smooth, ux, uy = _smooth_contacts(system, static, t)
    _, gap_rate = smooth.gaps_and_rates(t)
    rate = system.cage_speed(t) * (-ux * np.sin(theta) + uy * np.cos(theta)) - gap_rate
    fastest = float(np.max(np.abs(rate[static.element_loads > 0.0]), initial=0.0))
    return math.inf if fastest == 0.0 else _MAX_DAMPING_FACTOR / fastest


# Largest c/k = alpha Q / (dQ/d delta) of a loaded element [s], its contact's damping over
# its stiffness: 100 times the top of the range Kramer (1993) gives for rolling bearings,
# (0.25-2.5) x 10^-5 s (the default alpha, 1.5 s/m, is 2.3e-6 s on the NU 1004 at 300 N).
# Beyond, the contact is a dashpot, which no lubricated steel contact is. The bound on the
# rolling rate (contact_damping_bound) is infinite when no loaded element moves, as with a
# stationary cage and smooth races: without this one, 1e15 s/m then ran until the Newton
# iteration on the damped contact forces failed, blaming the time step.
_MAX_TIME_CONSTANT = 2.5e-3


def contact_time_constant(system: BearingSystem, static: StaticSolution) -> float:
    """Largest ``Q / (dQ/d delta)`` of the loaded elements at ``static`` [m].

    Times a Hunt-Crossley alpha it is the contact's ``c/k`` [s]; ``delta / n`` for
    the Hertz law. A defect's edges are left out, as in :func:`contact_damping_bound`.
    """
    theta, smooth, ux, uy = _smooth_contacts(system, static, 0.0)
    gap, _ = smooth.gaps_and_rates(0.0)
    load, slope = smooth.law(ux * np.cos(theta) + uy * np.sin(theta) - gap)
    loaded = (load > 0.0) & (slope > 0.0)
    return float(np.max(load[loaded] / slope[loaded], initial=0.0))


def check_contact_damping(alpha: float, system: BearingSystem, static: StaticSolution) -> None:
    """Refuse a contact damping that makes a loaded contact a dashpot (c/k above 2.5e-3 s).

    Unlike :func:`contact_damping_bound` it holds whatever the speeds, a
    stationary cage included.
    """
    tau = contact_time_constant(system, static)
    if alpha == 0.0 or tau == 0.0 or alpha * tau <= _MAX_TIME_CONSTANT:
        return
    raise invalid("contact_damping", f"Hunt-Crossley coefficients of at most "
                  f"{_MAX_TIME_CONSTANT / tau:.3g} s/m for this bearing and load (beyond, the "
                  f"most loaded element's contact has c/k = alpha Q / (dQ/d delta) above "
                  f"{_MAX_TIME_CONSTANT:g} s, 100 times the top of the range measured on "
                  "rolling bearings: a dashpot, not a lubricated steel contact; the default is "
                  "1.5 s/m)", alpha)


def refuse_contact_damping(alpha: float, undamped: BearingSystem,
                           static: StaticSolution) -> NoReturn:
    """Raise for a contact damping ``alpha`` under which no static state exists.

    For when the system with ``alpha`` has no static load distribution and
    ``undamped`` (the same system without contact damping) has ``static``.
    Rolling through the load zone compresses and releases the elements even with
    the races at rest: with a large alpha the force ``Q (1 + alpha d(delta)/dt)``
    of an element being released vanishes while it is still compressed. The
    message gives :func:`contact_damping_bound`.
    """
    bound = contact_damping_bound(undamped, static)
    if alpha > bound:
        raise invalid("contact_damping", f"Hunt-Crossley coefficients of at most {bound:.3g} "
                      "s/m at these speeds and this load (beyond, the damping of the elements "
                      "rolling through the load zone outweighs their elastic force and no "
                      "static load distribution exists; the default is 1.5 s/m)", alpha)
    raise InvalidParameterError(
        f"Invalid value for the 'contact_damping' parameter: with {alpha:g} s/m no static "
        "load distribution exists at these speeds and this load (without contact damping "
        "one does); lower it (the default is 1.5 s/m).")


def solve_under_contact_damping(
        solve: Callable[[], _T], alpha: float,
        solve_undamped: Callable[[], tuple[BearingSystem, StaticSolution]]) -> _T:
    """Return ``solve()``, whose statics carry the contact damping ``alpha``.

    Should it fail with a :class:`SimulationError` under ``alpha > 0``, the
    statics are solved again without contact damping (``solve_undamped``,
    returning that system and its static state): if they exist, the damping is
    refused naming its bound (:func:`refuse_contact_damping`); if they fail too,
    the damping is not to blame and the first error is raised.
    """
    try:
        return solve()
    except SimulationError as first:
        if alpha == 0.0:
            raise
        try:
            undamped = solve_undamped()
        except SimulationError:
            undamped = None
        if undamped is None:
            raise first  # not the damping's doing: the first error stands
        refuse_contact_damping(alpha, *undamped)


def static_load_distribution(bearing: BearingGeometry, condition: OperatingCondition, *,
                             params: ModelParameters | None = None) -> StaticSolution:
    """Return the static load distribution of ``bearing`` under its radial load.

    Parameters
    ----------
    bearing : BearingGeometry
    condition : OperatingCondition
        Its ``radial_load`` (> 0) is applied to the inner race along
        ``params.load_angle``; the speeds set the lubricant film (and with
        contact damping the elements' rolling through the load zone).
    params : ModelParameters or None, optional
        Stiffness, exponent, film, damping, support and element positions
        (``cage_angle``); the raceway waviness is left out (smooth races).

    Returns
    -------
    StaticSolution

    Raises
    ------
    TypeError
        If ``bearing``, ``condition`` or ``params`` is not of its type.
    InvalidParameterError
        For no radial load, a load that would compress one element by more than
        10 % of its diameter or move the outer race on its support by more than
        a metre, race speeds beyond the model's (as :func:`simulate` refuses
        them), or a bearing with a non-zero contact angle.

    Examples
    --------
    >>> from cmtool import example_bearing, OperatingCondition
    >>> s = static_load_distribution(example_bearing(),
    ...                              OperatingCondition(inner_race_hz=0, radial_load=300))
    >>> print(s.n_loaded, f"{s.max_load:.1f} N")
    3 164.1 N
    >>> s = static_load_distribution(example_bearing(),
    ...                              OperatingCondition.from_rpm(1000, -625, radial_load=300))
    >>> print(s.n_loaded, f"{s.max_load:.1f} N")  # the film takes up some clearance
    3 158.4 N
    """
    # as simulate checks them: a string or None failed deep inside with an AttributeError,
    # 1e12 N returned a 50 km displacement, 1e9 rpm blamed the contact damping
    params = check_types(bearing, condition, params)
    check_radial_load(condition)
    check_compression(bearing, condition, params, unbalance=False)
    check_support(condition, params, unbalance=False)
    check_race_speeds(bearing, condition.inner_race_hz, condition.outer_race_hz)
    slip = (1.0, np.zeros(4), np.zeros(4))
    system = build_system(bearing, condition, (), params, slip)

    def undamped() -> tuple[BearingSystem, StaticSolution]:
        smooth = dataclasses.replace(system, contact_damping=0.0)
        return smooth, solve_static(smooth)

    return solve_under_contact_damping(lambda: solve_static(system), system.contact_damping,
                                       undamped)
