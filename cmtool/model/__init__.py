"""The dynamic model of a rolling bearing with both races turning.

A 4-DOF model of an inter-shaft roller bearing (Tian et al., after the
corrections of ``docs/model.md``), with localized defects on either race or on
a rolling element, integrated by an implicit Newmark scheme in a compiled kernel.

Public API
----------
simulate -- simulate a bearing; returns a SimulationResult
minimum_sample_rate -- the output rate simulate needs for the given defects
SimulationResult -- times, displacements, velocities, accelerations; ``.to_recording()``
LocalizedDefect -- a defect of width B and depth H on a race or an element
ModelParameters -- masses, damping, stiffness, slip, transfer path, noise, step rule
contact_stiffness -- the default load-deflection coefficient K of a bearing
static_load_distribution -- element loads under the radial load (StaticSolution)
newmark -- a generic Newmark-beta / Newton integrator (the readable reference)
defect_depth_profile -- the half-sine drop of an element in a defect
"""

from ._defects import LocalizedDefect, defect_depth_profile
from ._newmark import NewmarkResult, newmark
from ._parameters import ModelParameters, contact_stiffness
from ._results import DOF_NAMES, SimulationResult
from ._simulate import minimum_sample_rate, simulate
from ._static import StaticSolution, static_load_distribution

__all__ = [
    "DOF_NAMES",
    "LocalizedDefect",
    "ModelParameters",
    "NewmarkResult",
    "SimulationResult",
    "StaticSolution",
    "contact_stiffness",
    "defect_depth_profile",
    "minimum_sample_rate",
    "newmark",
    "simulate",
    "static_load_distribution",
]
