"""Speeds at the edges: cmtool works in Hz and shows rpm."""

from __future__ import annotations

__all__ = ["rpm"]


def rpm(hz: float) -> float:
    """Return a speed in Hz as rpm, as the rpm it was given in.

    A speed given in rpm is kept as ``rpm / 60`` Hz, and ``hz * 60`` misses the
    rpm given by one unit in the last place for some (202 of the integers 1 to
    6000; 1000 rpm comes back as 1000.0000000000001). Rounded to 15 significant
    digits, every rpm of up to 15 digits comes back as given.

    Examples
    --------
    >>> (1000 / 60) * 60, rpm(1000 / 60)
    (1000.0000000000001, 1000.0)
    """
    return float(f"{hz * 60.0:.15g}")
