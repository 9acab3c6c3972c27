"""Localized defects: the half-sine time-varying displacement of the seed paper."""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from .._validation import check_finite_number, check_positive, invalid, real_array, shown
from ..bearing import BearingGeometry, FaultType, _check_bearing
from ..exceptions import InvalidParameterError

__all__ = ["LocalizedDefect", "defect_depth_profile"]

# Codes of the defect kinds in the packed arrays handed to the kernels.
KIND_INNER, KIND_OUTER, KIND_ELEMENT = 0, 1, 2
_KIND = {FaultType.INNER_RACE: KIND_INNER, FaultType.OUTER_RACE: KIND_OUTER,
         FaultType.ROLLING_ELEMENT: KIND_ELEMENT}


@dataclass(frozen=True, slots=True, kw_only=True)
class LocalizedDefect:
    """A localized defect (pit, spall, slot) on a race or on a rolling element.

    Parameters
    ----------
    location : FaultType or str
        ``'inner_race'``, ``'outer_race'`` or ``'rolling_element'``.
    width : float
        Circumferential width B of the defect [m]; smaller than the element
        diameter.
    depth : float or None, optional
        Depth H [m]. The element drops by ``min(H_e, H)`` where ``H_e`` is the
        sagitta of the element over the chord B; None (default) means a defect
        deeper than that, so the drop is ``H_e``.
    position : float, optional
        Angle of the defect's leading edge from the x axis at t = 0 [rad], in
        the frame of its race; for a rolling-element defect the angle on the
        element from its contact with the outer race. Default 0. Any finite
        angle; it is kept reduced to [0, 2 pi).
    element : int, optional
        Index of the defective element (rolling-element defects only). Default 0.

    Examples
    --------
    >>> from cmtool import example_bearing
    >>> d = LocalizedDefect(location="outer_race", width=0.5e-3)
    >>> print(d.location, f"{d.displacement(example_bearing()) * 1e6:.2f} um")
    outer_race 11.60 um
    """

    location: FaultType
    width: float
    depth: float | None = None
    position: float = 0.0
    element: int = 0

    def __post_init__(self) -> None:
        try:
            location = FaultType(self.location)
        except ValueError:
            location = None
        if location is None or location is FaultType.NONE:
            raise invalid("location", "'inner_race', 'outer_race' and 'rolling_element'",
                          self.location)
        object.__setattr__(self, "location", location)
        object.__setattr__(self, "width", check_positive("width", self.width))
        if self.depth is not None:
            object.__setattr__(self, "depth", check_positive("depth", self.depth))
        # any finite angle, reduced to [0, 2 pi): the kernels need it of moderate size
        position = math.fmod(check_finite_number("position", self.position), 2.0 * math.pi)
        if position < 0.0:
            position += 2.0 * math.pi
            if position >= 2.0 * math.pi:  # -1e-20 + 2 pi rounds to 2 pi: the angle is 0
                position = 0.0
        object.__setattr__(self, "position", position)
        if isinstance(self.element, bool) or not isinstance(self.element, int | np.integer) \
                or self.element < 0:
            raise invalid("element", "integers >= 0", shown(self.element))  # not 400 digits
        object.__setattr__(self, "element", int(self.element))

    def check(self, bearing: BearingGeometry) -> None:
        """Raise :class:`InvalidParameterError` if the defect does not fit ``bearing``.

        A ``bearing`` that is no :class:`~cmtool.BearingGeometry` is a TypeError, here
        and in the other methods that take one.
        """
        _check_bearing(bearing)
        d = bearing.element_diameter
        if self.width >= d:
            which = ("the bearing" if bearing.designation is None
                     else f"bearing {bearing.designation!r}")
            raise InvalidParameterError(
                f"Invalid value for the 'width' parameter. Allowed values are widths "
                f"smaller than the element diameter ({d * 1e3:.4g} mm) of {which}, "
                f"but got {self.width * 1e3:.4g} mm instead."
            )
        spacing = 2.0 * math.pi / bearing.n_elements
        if self.location is not FaultType.ROLLING_ELEMENT and self.angular_width(bearing) \
                >= spacing:
            raise InvalidParameterError(
                f"Invalid value for the 'width' parameter: a {self.width * 1e3:.4g} mm "
                f"defect spans {math.degrees(self.angular_width(bearing)):.3g} deg of the "
                f"{self.location.value.replace('_', ' ')}, more than the element spacing "
                f"({math.degrees(spacing):.3g} deg); the half-sine model needs a "
                "defect that holds at most one element."
            )
        if self.location is FaultType.ROLLING_ELEMENT and self.element >= bearing.n_elements:
            raise invalid("element", f"integers in [0, {bearing.n_elements - 1}]",
                          shown(self.element))

    def sagitta(self, bearing: BearingGeometry) -> float:
        """``H_e = d/2 - sqrt((d/2)^2 - (B/2)^2)`` [m] (eq. 9 of the paper)."""
        _check_bearing(bearing)
        r = 0.5 * bearing.element_diameter
        half = 0.5 * self.width
        return r - math.sqrt(max(r * r - half * half, 0.0))

    def displacement(self, bearing: BearingGeometry) -> float:
        """Largest drop of the element in the defect, ``min(H_e, H)`` [m]."""
        he = self.sagitta(bearing)
        return he if self.depth is None else min(he, self.depth)

    def angular_width(self, bearing: BearingGeometry) -> float:
        """Angle ``phi_d`` spanned by the defect on its surface [rad].

        Width over the raceway radius: ``(D - d)/2`` for the inner race,
        ``(D + d)/2`` for the outer race, ``d/2`` on a rolling element.
        """
        _check_bearing(bearing)
        d, dm = bearing.element_diameter, bearing.pitch_diameter
        radius = {FaultType.INNER_RACE: 0.5 * (dm - d), FaultType.OUTER_RACE: 0.5 * (dm + d),
                  FaultType.ROLLING_ELEMENT: 0.5 * d}[self.location]
        return self.width / radius

    def to_dict(self) -> dict[str, Any]:
        """Return the defect with JSON-safe values (SI units)."""
        out: dict[str, Any] = {"location": self.location.value, "width": self.width,
                               "position": self.position}
        if self.depth is not None:
            out["depth"] = self.depth
        if self.location is FaultType.ROLLING_ELEMENT:
            out["element"] = self.element
        return out


def as_defects(defect: Any, bearing: BearingGeometry) -> tuple[LocalizedDefect, ...]:
    """Normalise ``None | LocalizedDefect | sequence`` to a checked tuple."""
    if defect is None:
        return ()
    items: Iterable[Any] = (defect,) if isinstance(defect, LocalizedDefect) else defect
    if isinstance(defect, str | bytes) or not isinstance(items, Iterable):
        raise TypeError("defect must be None, a LocalizedDefect or a sequence of them, got "
                        f"{type(defect).__name__}")
    out = tuple(items)
    for d in out:
        if not isinstance(d, LocalizedDefect):
            raise TypeError(f"defect must hold LocalizedDefect objects, got {type(d).__name__}")
        d.check(bearing)
    _check_apart(out, bearing)
    return out


def _check_apart(defects: tuple[LocalizedDefect, ...], bearing: BearingGeometry) -> None:
    """Refuse two defects whose angular spans on one surface overlap.

    The kernels add the drops of the defects under an element, so overlapping
    defects would drop it by more than either defect's depth (below the floor of
    the deeper one) while the truth records one drop. A surface is a race, or
    one rolling element. Spans ``[position, position + phi_d]`` are compared on
    the circle (wrapping at 2 pi); spans that only touch are apart (the half-sine
    is 0 at its edges).
    """
    for j, b in enumerate(defects):
        for i, a in enumerate(defects[:j]):
            if a.location is not b.location or (
                    a.location is FaultType.ROLLING_ELEMENT and a.element != b.element):
                continue
            wa, wb = a.angular_width(bearing), b.angular_width(bearing)
            if (b.position - a.position) % (2.0 * math.pi) < wa or \
                    (a.position - b.position) % (2.0 * math.pi) < wb:
                where = a.location.value.replace("_", " ")
                if a.location is FaultType.ROLLING_ELEMENT:
                    where += f" {a.element}"
                raise InvalidParameterError(
                    f"Defects {i} and {j} overlap on the {where} (from "
                    f"{math.degrees(a.position):.4g} deg over {math.degrees(wa):.3g} deg, and "
                    f"from {math.degrees(b.position):.4g} deg over {math.degrees(wb):.3g} deg); "
                    "the model needs defects on one surface apart (their drops would add): "
                    "move one, or give a single wider defect.")


def pack_defects(defects: Sequence[LocalizedDefect], bearing: BearingGeometry
                 ) -> tuple[NDArray[np.int64], NDArray[np.float64]]:
    """Return ``(kinds_and_elements, values)`` for the kernels.

    ``kinds_and_elements[k] = (kind, element)``; ``values[k] = (angular width,
    drop, position)``.
    """
    ints = np.zeros((len(defects), 2), dtype=np.int64)
    vals = np.zeros((len(defects), 3), dtype=np.float64)
    for k, d in enumerate(defects):
        ints[k] = (_KIND[d.location], d.element)
        vals[k] = (d.angular_width(bearing), d.displacement(bearing), d.position)
    return ints, vals


def defect_depth_profile(s: ArrayLike, angular_width: float, drop: float) -> NDArray[np.float64]:
    """Half-sine drop of an element at angle ``s`` past the defect's leading edge.

    ``H_d = drop sin(pi s' / phi_d)`` for ``s' = mod(s, 2 pi)`` in ``[0, phi_d]``,
    else 0 (eq. 10 of the paper, written with the modulo it means).

    Parameters
    ----------
    s : array_like
        Angle of the element from the leading edge, in the direction of travel [rad].
    angular_width : float
        ``phi_d`` [rad].
    drop : float
        ``min(H_e, H)`` [m].

    Returns
    -------
    ndarray
        The drop [m], same shape as ``s``.

    Raises
    ------
    InvalidParameterError
        For an ``s`` that is not real finite numbers (text, too), an
        ``angular_width`` that is not positive and finite, or a negative ``drop``.

    Examples
    --------
    >>> print(f"{float(defect_depth_profile(0.05, 0.1, 1e-5)):.1e}")
    1.0e-05
    >>> print(float(defect_depth_profile(-0.05, 0.1, 1e-5)))
    0.0
    """
    angular_width = check_positive("angular_width", angular_width)
    drop = check_positive("drop", drop, allow_zero=True)
    s = real_array("s", s, "finite real angles [rad]")
    s = np.mod(s, 2.0 * np.pi)
    inside = s <= angular_width
    return np.where(inside, drop * np.sin(np.pi * np.minimum(s, angular_width) / angular_width),
                    0.0)
