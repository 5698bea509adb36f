"""Parameters of the 3D coordinated controller, read from its named FMU parameters and validated.

The model's parameters carry the 3D plant's names and defaults (`robot.urdf`,
`robot.tool1/2`, `object.mass`, `object.inertia.*`, `object.grip*`) and are read
by the plant's own functions, so that a message names the parameter as the user
set it; `mass_scale.*` scale the URDF's masses in the controller's model only.
"""
from dataclasses import dataclass
from pathlib import Path

from components.control.parameters import Gains, InternalForceStart, law_settings, wrench_parameters
from components.dynamics.parameters import positive_parameter
from components.interfaces import ARMS, MAX_JOINTS_3D, WRENCH_3D
from components.spatial.model import Target
from components.spatial.parameters import PACKAGE_ROOT, target
from components.spatial.urdf import resolve_urdf


@dataclass(frozen=True)
class Coordinated3DParameters(InternalForceStart):
    urdf: Path
    tools: tuple
    object: Target
    scales: tuple           # (base, (arm 1 joints 1..7), (arm 2 joints 1..7))
    gains: Gains
    F_I_d: tuple            # desired internal wrench, hand 1 then hand 2, (fx, fy, fz, mx, my, mz) each, in I
    F_I_0: tuple            # commanded internal wrench at the start
    condition_max: float

    @classmethod
    def from_signals(cls, p, resources=None):
        """Read and validate from a name -> value mapping; relative URDF paths from `resources`."""
        urdf = resolve_urdf(p["robot.urdf"], resources or PACKAGE_ROOT)
        gains, limit = law_settings(p)
        return cls(urdf, (str(p["robot.tool1"]), str(p["robot.tool2"])), target(p), _scales(p), gains,
                   wrench_parameters(p, "internal.desired", WRENCH_3D), wrench_parameters(p, "internal.initial", WRENCH_3D),
                   limit)


def _scales(p):
    base = positive_parameter(p, "mass_scale.base")
    return (base,) + tuple(tuple(positive_parameter(p, f"mass_scale.arm{a}.link{k}") for k in range(1, MAX_JOINTS_3D + 1))
                           for a in ARMS)

