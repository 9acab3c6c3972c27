"""cmtool: condition monitoring of rolling bearings, with a bearing model as reference.

Both races of an inter-shaft bearing may turn, in the same sense (co-rotation)
or in opposite senses (counter-rotation); the ordinary machine with a
stationary outer race is the special case.

Public API
----------
BearingGeometry, OperatingCondition, FaultType, RotationSense
    The bearing and how it runs (SI units inside).
fault_frequencies, get_bearing, example_bearing, CATALOGUE
    Two-race kinematics and the bearing catalogue.
SpeedProfile, fault_phase, fault_phases, FaultPhases
    Time-varying race speeds and the fault phases they drive.
Recording, Channel
    An immutable multichannel recording.

Subpackages: :mod:`cmtool.io` (HDF5 format and importers), :mod:`cmtool.dsp`
(signal processing), :mod:`cmtool.model` (the dynamic bearing model) and
:mod:`cmtool.diagnose` (fault diagnosis).
"""


def _defer_signals_while_loading() -> list[int]:
    """Hold SIGINT and SIGTERM while the package loads, when it loads as the program.

    ``cmtool`` (the console script) and ``python -m cmtool`` load this package and
    numpy (about 0.4 s) before any code of the command line runs: Ctrl-C then would
    print Python's traceback and end the process by the signal. The signals taken
    here are listed; :func:`cmtool.cli.main` ends the run with them (exit 130 or 143,
    one line) once it has started. Imported as a library, nothing changes.
    """
    import os
    import signal
    import sys

    held: list[int] = []
    argv = getattr(sys, "orig_argv", [])
    script = (getattr(sys, "argv", None) or [""])[0]  # an embedding host may leave no argv
    program = os.path.basename(str(script)) in ("cmtool", "cmtool.exe") or any(
        argv[i:i + 2] == ["-m", "cmtool"] for i in range(len(argv)))
    if not program:
        return held
    for signum in (signal.SIGINT, signal.SIGTERM):  # an ignored signal stays ignored
        if signal.getsignal(signum) in (signal.default_int_handler, signal.SIG_DFL):
            try:
                signal.signal(signum, lambda signum, frame: held.append(signum))
            except ValueError:  # not the main thread: Python sets no handler there
                break
    return held


_signals_while_loading = _defer_signals_while_loading()

import logging  # noqa: E402  (after the signals are held, as every import here)

from .bearing import (  # noqa: E402  (after the signals are held)
    CATALOGUE,
    BearingGeometry,
    FaultFrequencies,
    FaultPhases,
    FaultType,
    OperatingCondition,
    RotationSense,
    example_bearing,
    fault_frequencies,
    fault_phase,
    fault_phases,
    get_bearing,
)
from .exceptions import (  # noqa: E402
    CmtoolError,
    CmtoolWarning,
    InvalidParameterError,
    RecordingError,
    RecordingLockedError,
    ResolutionWarning,
    SimulationError,
)
from .recording import Channel, Recording  # noqa: E402
from .speed import SpeedProfile  # noqa: E402

__version__ = "0.1.0"

__all__ = [
    "CATALOGUE",
    "BearingGeometry",
    "Channel",
    "CmtoolError",
    "CmtoolWarning",
    "FaultFrequencies",
    "FaultPhases",
    "FaultType",
    "InvalidParameterError",
    "OperatingCondition",
    "Recording",
    "RecordingError",
    "RecordingLockedError",
    "ResolutionWarning",
    "RotationSense",
    "SimulationError",
    "SpeedProfile",
    "__version__",
    "example_bearing",
    "fault_frequencies",
    "fault_phase",
    "fault_phases",
    "get_bearing",
]

logging.getLogger(__name__).addHandler(logging.NullHandler())
