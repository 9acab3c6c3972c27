"""Jobs for the process-pool tests: importable by a spawned worker (module level)."""

from __future__ import annotations

import logging


def warn(text: str) -> str:
    """Log ``text`` as a warning of the ``cmtool`` logger tree and return it."""
    logging.getLogger("cmtool.test").warning("%s", text)
    return text
