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

import logging

from .bearing import (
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
from .exceptions import (
    CmtoolError,
    CmtoolWarning,
    InvalidParameterError,
    RecordingError,
    RecordingLockedError,
    ResolutionWarning,
    SimulationError,
)
from .recording import Channel, Recording
from .speed import SpeedProfile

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
