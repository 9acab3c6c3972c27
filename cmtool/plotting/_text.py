"""Names read from files, bounded for drawing: a figure never grows to fit a name."""

from __future__ import annotations

import hashlib

from ..recording import one_line

__all__ = ["NAME_CHARS", "drawn_name"]

NAME_CHARS = 40
"""Longest name drawn in a figure [characters]; a longer one is shortened."""

_DIGEST = 6


def drawn_name(name: object, limit: int = NAME_CHARS) -> str:
    """Return a file-supplied name as drawn in a figure: one line, at most ``limit`` characters.

    Control characters and line breaks are escaped (:func:`cmtool.recording.one_line`).
    A longer name keeps its start and end around an ellipsis, followed by a
    short digest of the whole name, so that two long names differing only in
    the middle stay apart. Draw it with ``parse_math=False``: a ``$`` in a
    name is text, not mathtext.

    Parameters
    ----------
    name : object
        The name (its ``str()`` is drawn).
    limit : int, optional
        Most characters drawn.

    Returns
    -------
    str

    Examples
    --------
    >>> print(drawn_name("pump-3 / DE"))
    pump-3 / DE
    >>> short = drawn_name("x" * 1000 + "DE", limit=24)
    >>> print(short, len(short))
    xxxxxxxx…xxxxxDE #ee5929 24
    """
    text = one_line(str(name))
    if len(text) <= limit:
        return text
    digest = hashlib.sha256(text.encode("utf-8", "surrogatepass")).hexdigest()[:_DIGEST]
    keep = max(limit - _DIGEST - 3, 2)  # the ellipsis, a space and '#'
    head = (keep + 1) // 2
    return f"{text[:head]}…{text[len(text) - (keep - head):]} #{digest}"
