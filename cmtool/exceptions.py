"""Exceptions and warnings raised deliberately by cmtool.

Every error that cmtool raises on purpose derives from :class:`CmtoolError`, and
each is also a builtin (``ValueError`` or ``RuntimeError``) so that callers that
do not know cmtool can still catch it sensibly.
"""

__all__ = [
    "CmtoolError",
    "CmtoolWarning",
    "InvalidParameterError",
    "RecordingError",
    "RecordingLockedError",
    "ResolutionWarning",
    "SimulationError",
]


class CmtoolError(Exception):
    """Base class of every error cmtool raises on purpose."""


class InvalidParameterError(CmtoolError, ValueError):
    """A parameter has a bad value, option or shape; the message names it."""


class RecordingError(CmtoolError, ValueError):
    """A recording cannot be read or violates the recording format."""


class RecordingLockedError(RecordingError):
    """A recording is locked by another process (being written): try again later.

    Not damage to the file: a folder that an acquisition system writes into
    holds such files for a while; the trend skips them and reads them next time.
    """


class SimulationError(CmtoolError, RuntimeError):
    """The dynamic model diverged or its Newton iteration did not converge."""


class CmtoolWarning(UserWarning):
    """Base class of cmtool's warnings."""


class ResolutionWarning(CmtoolWarning):
    """Spectral lines lie closer together than the frequency resolution."""
