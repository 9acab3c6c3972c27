"""Cage slip: a random jitter of the cage speed, drawn block by block.

``eps(t)`` is an Ornstein-Uhlenbeck process (standard deviation ``params.slip``,
correlation time ``params.slip_correlation_time``) on a grid of spacing
``h = min(tau / 8, 1 ms)``, linear in between, so that its integral ``S(t)`` is
exact at the grid points (trapezoids) and between them. The grid is drawn in
order, a block at a time, so a long simulation holds only the part of it that
its current chunk needs; the values do not depend on the blocks.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from ._parameters import ModelParameters

__all__ = ["SlipProcess", "slip_process"]


class SlipProcess:
    """The grid of ``eps`` and of its integral, generated on demand.

    Parameters
    ----------
    params : ModelParameters
    rng : numpy.random.Generator
        The slip's own stream (one standard normal per grid point, in order).
    """

    def __init__(self, params: ModelParameters, rng: np.random.Generator) -> None:
        tau = params.slip_correlation_time
        self.h = min(tau / 8.0, 1e-3)
        self._sigma = params.slip
        self._rho = math.exp(-self.h / tau)
        self._scale = params.slip * math.sqrt(1.0 - self._rho * self._rho)
        self._rng = rng
        self._first = 0  # grid index of _eps[0]
        self._eps = np.zeros(0)
        self._int = np.zeros(0)

    def _extend(self, end: int) -> None:
        """Draw the grid up to index ``end`` (exclusive)."""
        n_old = self._first + self._eps.size
        n_new = end - n_old
        if n_new <= 0:
            return
        eps = np.empty(n_new)
        ints = np.empty(n_new)
        if self._sigma == 0.0:
            eps[:] = 0.0
            ints[:] = 0.0
        else:
            shocks = self._rng.standard_normal(n_new)
            if n_old == 0:
                prev, prev_int = self._sigma * shocks[0], 0.0
                eps[0], ints[0] = prev, prev_int
                start = 1
            else:
                prev, prev_int = self._eps[-1], self._int[-1]
                start = 0
            half_h = 0.5 * self.h
            for k in range(start, n_new):  # a few thousand points per simulated second
                e = self._rho * prev + self._scale * shocks[k]
                prev_int = prev_int + half_h * (e + prev)
                eps[k], ints[k] = e, prev_int
                prev = e
        self._eps = np.concatenate([self._eps, eps])
        self._int = np.concatenate([self._int, ints])

    def window(self, first: int, end: int) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Return ``(eps, S)`` at the grid indices ``first .. end - 1``.

        ``first`` may not go back before an earlier call's ``first``: older points
        are dropped.
        """
        if first < self._first:
            raise ValueError(f"the slip grid before index {self._first} was dropped "
                             f"(asked from {first})")
        self._extend(end)
        drop = first - self._first
        if drop > 0:
            self._eps = self._eps[drop:]
            self._int = self._int[drop:]
            self._first = first
        n = end - first
        return self._eps[:n].copy(), self._int[:n].copy()

    def points_for(self, duration: float) -> int:
        """Grid points that cover ``[0, duration]`` with the kernels' look-ahead."""
        return int(math.ceil(duration / self.h)) + 3


def slip_process(duration: float, params: ModelParameters, rng: np.random.Generator
                 ) -> tuple[float, NDArray[np.float64], NDArray[np.float64]]:
    """Return ``(h, eps, S)``: the whole grid over ``[0, duration]`` at once.

    ``eps`` is the speed jitter on a grid of spacing ``h``, ``S[k]`` its integral
    from 0 to ``k h``; with ``slip = 0`` both are zero.
    """
    process = SlipProcess(params, rng)
    eps, s = process.window(0, process.points_for(duration))
    return process.h, eps, s
