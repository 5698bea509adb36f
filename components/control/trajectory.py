"""Desired object motion X_d(t) with its exact derivatives (plain Python, no FMI).

Default: the trajectory of Zhao et al. sec. 4, X_d(t) = (1.5 + 0.2 cos 2t,
1.0 + 0.2 cos 2t, 0.05 cos 2t). Each axis is c + a cos(w t + phi), with its
own centre c, amplitude a, angular frequency w and phase phi.

Timing: the outputs are the values at the block's current time. It starts at
the start time (``signals["start_time"]``, 0 when absent) and `step(t, dt)`
moves it to t + dt, the time the caller gives (never accumulated here).
"""
from dataclasses import dataclass
import math

import numpy as np

from components.errors import ConfigurationError
from components.interfaces import TRAJECTORY_AXES, desired_motion

AXES = tuple(axis for axis, *_ in TRAJECTORY_AXES)
OUTPUTS = tuple(p.name for p in desired_motion())   # x, y, theta | vx, vy, omega | ax, ay, alpha
START_TIME = "start_time"


def cosine_motion(c, a, w, phi, t):
    """Position, rate and acceleration of c + a cos(w t + phi), Zhao et al. sec. 4 (desired trajectory).

    c, a, w, phi : (3,) centre, amplitude, angular frequency (rad/s), phase (rad) per axis; t : time, s.
    Returns (X_d, X_d-dot, X_d-ddot), each (3,).
    """
    angle = w * t + phi
    cos, sin = np.cos(angle), np.sin(angle)
    return c + a * cos, -a * w * sin, -a * w ** 2 * cos


@dataclass(frozen=True)
class CosineTrajectory:
    centre: np.ndarray
    amplitude: np.ndarray
    frequency: np.ndarray
    phase: np.ndarray

    @classmethod
    def from_signals(cls, p):
        """Read and validate per-axis parameters `x.centre`, `x.amplitude`, `x.frequency`, `x.phase` (and y, theta)."""
        fields = {}
        for field in ("centre", "amplitude", "frequency", "phase"):
            values = []
            for axis in AXES:
                name = f"{axis}.{field}"
                value = float(p[name])
                if not math.isfinite(value):
                    raise ConfigurationError(f"{name} must be finite, got {value!r}")
                if field == "frequency" and value < 0:
                    raise ConfigurationError(f"{name} must be >= 0, got {value!r}")
                values.append(value)
            fields[field] = np.array(values)
        return cls(**fields)

    def at(self, t):
        return cosine_motion(self.centre, self.amplitude, self.frequency, self.phase, t)


class ObjectTrajectoryModel:
    """Block of the desired object motion; its only state is the current time.

    `TRAJECTORY` reads the motion from the parameters (`from_signals`) and gives its arrays at a time
    (`at`); `OUTPUTS` names their concatenated values. The 3D block sets both (`control3d.trajectory`).
    """
    TRAJECTORY = CosineTrajectory
    OUTPUTS = OUTPUTS

    def __init__(self, trajectory, start_time=0.0):
        self.trajectory = trajectory
        self.t = float(start_time)

    @classmethod
    def from_parameters(cls, signals):
        return cls(cls.TRAJECTORY.from_signals(signals), signals.get(START_TIME, 0.0))

    def outputs(self, signals=None):
        return dict(zip(self.OUTPUTS, np.concatenate(self.trajectory.at(self.t)).tolist()))

    def step(self, signals, t, dt):
        self.t = t + dt
        return self.outputs(signals)

    def get_state(self):
        return {"t": self.t}

    def set_state(self, state):
        self.t = float(state["t"])
