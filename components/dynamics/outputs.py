"""The plant's outputs (INTERFACES.md) computed from its state and generalized forces."""
from functools import lru_cache

import numpy as np
import pinocchio as pin

from components.interfaces import ARMS, MAX_LINKS

_LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
_POSE_TWIST = ("x", "y", "theta", "vx", "vy", "omega")
_NO_WRENCH = (0.0,) * 6


def total_momentum(model, data, q, v):
    """Total linear momentum (px, py) in I and angular momentum about the origin of I, from Pinocchio.

    `computeCentroidalMomentum` gives the momentum about the centre of mass;
    moving the reference point to the origin adds c x p.
    """
    px, py, _, _, _, L_G = pin.computeCentroidalMomentum(model, data, q, v).vector.tolist()
    cx, cy, _ = data.com[0].tolist()
    return px, py, L_G + cx * py - cy * px


@lru_cache(maxsize=None)
def _names(n_links):
    """Output names in the order `plant_outputs` lists their values, and the absent joints' zeros (once per n_links).

    The order follows the state vector x = (q, v) (`model.Layout`), so that the state's values
    are taken in one slice: base pose, joints, object pose, then the same rates.
    """
    joints = [f"arm{a}.{{}}{k}" for a in ARMS for k in range(1, n_links + 1)]
    state = ([f"base.{c}" for c in _POSE_TWIST[:3]] + [j.format("q") for j in joints]
             + [f"object.{c}" for c in _POSE_TWIST[:3]] + [f"base.{c}" for c in _POSE_TWIST[3:]]
             + [j.format("qd") for j in joints] + [f"object.{c}" for c in _POSE_TWIST[3:]])
    ends = [f"ee{a}.{c}" for a in ARMS for c in _POSE_TWIST]
    wrenches = [f"wrench{a}.{c}" for a in ARMS for c in ("fx", "fy", "mz")]
    rest = ["object.ax", "object.ay", "object.alpha", "momentum.px", "momentum.py", "momentum.L", "energy.kinetic",
            "constraint.residual", "grasped"]
    absent = {f"arm{a}.{kind}{k}": 0.0 for a in ARMS for kind in ("q", "qd") for k in range(n_links + 1, MAX_LINKS + 1)}
    return tuple(state + ends + wrenches + rest), absent


def end_effector_values(model, data, layout, state):
    """x, y, theta, vx, vy, omega of each end-effector in I, (12 floats). Needs forwardKinematics at (q, v).

    The planar chain's absolute attitude is the sum of its angles: continuous, unlike atan2 of the rotation.
    """
    values, placements = [], data.oMf
    for ee, arm in zip(layout.ee_frames, layout.arms):
        x, y, _ = placements[ee].translation.tolist()
        vx, vy, _, _, _, omega = pin.getFrameVelocity(model, data, ee, _LWA).vector.tolist()
        values += (x, y, state[2] + sum(state[arm]), vx, vy, omega)
    return values


def plant_outputs(plant, tau, dynamics=None, kinematics_done=False, residual=None):
    """All outputs at the plant's current state, with generalized forces `tau` (the held inputs).

    dynamics : (acceleration (nv,), wrenches (2, 3)) at this state and `tau`, when the caller has them
    (the integrator's last evaluation is at the end of the step); computed here otherwise.
    kinematics_done : True when `plant.data` already holds forwardKinematics(q, v) with frame placements
    at this state (`Closure.project` leaves them there).
    residual : `Closure.residual` at this state, when the caller has it (`Closure.project_state`).
    """
    model, data, lay = plant.model, plant.data, plant.layout
    q, v = plant.x[:plant.nv], plant.x[plant.nv:]
    names, absent = _names(lay.n_links)
    if dynamics is None:
        acceleration = plant.acceleration(q, v, tau)
        dynamics = acceleration, plant.closure.wrenches(data) if plant.grasped else None
    acceleration, wrenches = dynamics
    if not kinematics_done:
        pin.forwardKinematics(model, data, q, v)
        pin.updateFramePlacements(model, data)
    state = plant.x.tolist()
    values = state + end_effector_values(model, data, lay, state)
    values += _NO_WRENCH if wrenches is None else wrenches.ravel().tolist()
    values += acceleration[lay.object].tolist()
    values += total_momentum(model, data, q, v)
    values += (float(pin.computeKineticEnergy(model, data, q, v)),
               (plant.closure.residual(data, q) if residual is None else residual) if plant.grasped else 0.0,
               plant.grasped)
    out = dict(absent)
    out.update(zip(names, values))
    return out
