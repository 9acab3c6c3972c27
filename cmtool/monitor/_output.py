"""Files the monitor writes (index, CSV, PNG, HTML): checked first, written atomically.

Both go through the project's one atomic-write helper, :mod:`cmtool._atomic`.
"""

from __future__ import annotations

import os
from pathlib import Path

from .._atomic import write_bytes_atomic as _write_atomic

__all__ = ["write_bytes_atomic"]


def write_bytes_atomic(path: str | os.PathLike[str], data: bytes) -> Path:
    """Write (or replace) ``path`` atomically: it holds the old or the new bytes, never a part.

    Raises
    ------
    InvalidParameterError
        The file cannot be written (a folder in the way, no permission, disk full).
    """
    return _write_atomic(path, data, overwrite=True)
