"""Parameters of the coordinated controller, read from its named FMU parameters and validated.

The nominal model's parameters carry the plant's names and defaults, and are
read and checked by the plant's own dataclasses (`PlantParameters`), so that a
message names the parameter as the user set it, e.g. "base.mass must be > 0".
"""
from dataclasses import dataclass

import numpy as np

from components.dynamics.parameters import (PlantParameters, Robot, TargetObject, default_signals, finite_parameter,
                                            positive_parameter)
from components.errors import ConfigurationError
from components.interfaces import ARMS, coordinated_model_parameters

WRENCH = ("fx", "fy", "mz")


@dataclass(frozen=True)
class Gains:
    kp: float   # position gain, 1/s2
    kv: float   # velocity gain, 1/s
    ki: float   # internal-force integral gain, 1/s


class InternalForceStart:
    """z(0) of the internal-force integral, for parameters with `gains`, `F_I_d` and `F_I_0` (planar and 3D)."""

    @property
    def z0(self):
        """Initial integral state: K_i z(0) + F_I^d = F_I(0)."""
        return (np.array(self.F_I_0) - np.array(self.F_I_d)) / self.gains.ki


def law_settings(p):
    """(Gains, condition.max) of a coordinated law from its parameters; each refusal names the parameter."""
    gains = Gains(*(positive_parameter(p, f"gain.{k}") for k in ("kp", "kv", "ki")))
    limit = positive_parameter(p, "condition.max")
    if limit <= 1.0:
        raise ConfigurationError(f"condition.max must be > 1, got {limit!r}")
    return gains, limit


def wrench_parameters(p, prefix, components=WRENCH):
    """The wrench parameters PREFIX1.fx ... PREFIX2.mz (hand 1, then hand 2), checked finite."""
    return tuple(finite_parameter(p, f"{prefix}{a}.{c}") for a in ARMS for c in components)


@dataclass(frozen=True)
class CoordinatedParameters(InternalForceStart):
    robot: Robot
    object: TargetObject
    gains: Gains
    F_I_d: tuple            # desired internal force, hand 1 then hand 2, (fx, fy, mz) each
    F_I_0: tuple            # commanded internal force at the start
    condition_max: float

    @classmethod
    def from_signals(cls, p):
        """Read and validate from a name -> value mapping (the FMU's parameters)."""
        plant = default_signals()
        plant.update({port.name: p[port.name] for port in coordinated_model_parameters()})
        nominal = PlantParameters.from_signals(plant)
        if nominal.n_links < 3:
            raise ConfigurationError(f"n_links must be >= 3 for a full-rank generalized Jacobian (6 hand coordinates, "
                                     f"2 n_links joints), got {nominal.n_links}")
        gains, limit = law_settings(p)
        return cls(nominal.robot, nominal.object, gains, wrench_parameters(p, "internal.desired"),
                   wrench_parameters(p, "internal.initial"), limit)
