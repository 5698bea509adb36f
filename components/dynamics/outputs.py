"""The plant's outputs (INTERFACES.md) computed from its state and generalized forces."""
from functools import lru_cache

import numpy as np
import pinocchio as pin

from components.interfaces import ARMS, MAX_LINKS

_LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
_POSE_TWIST = ("x", "y", "theta", "vx", "vy", "omega")


def total_momentum(model, data, q, v):
    """Total linear momentum (px, py) in I and angular momentum about the origin of I, from Pinocchio.

    `computeCentroidalMomentum` gives the momentum about the centre of mass;
    moving the reference point to the origin adds c x p.
    """
    hg = pin.computeCentroidalMomentum(model, data, q, v)
    c, p = data.com[0], hg.linear
    return float(p[0]), float(p[1]), float(hg.angular[2] + c[0] * p[1] - c[1] * p[0])


@lru_cache(maxsize=None)
def _names(n_links):
    """Output names in the order `plant_outputs` fills them (built once per n_links)."""
    joints = tuple(tuple(f"arm{a}.{kind}{k}" for k in range(1, n_links + 1)) for a in ARMS for kind in ("q", "qd"))
    absent = {f"arm{a}.{kind}{k}": 0.0 for a in ARMS for kind in ("q", "qd") for k in range(n_links + 1, MAX_LINKS + 1)}
    ends = tuple(tuple(f"ee{a}.{c}" for c in _POSE_TWIST) for a in ARMS)
    wrenches = tuple(f"wrench{a}.{c}" for a in ARMS for c in ("fx", "fy", "mz"))
    return joints, absent, ends, wrenches


def plant_outputs(plant, tau):
    """All outputs at the plant's current state, with generalized forces `tau` (the held inputs)."""
    model, data, lay = plant.model, plant.data, plant.layout
    q, v = plant.x[:plant.nv], plant.x[plant.nv:]
    joints, absent, ends, wrench_names = _names(lay.n_links)
    acceleration = plant.acceleration(q, v, tau)
    wrenches = plant.closure.wrenches(data) if plant.grasped else np.zeros((2, 3))
    pin.forwardKinematics(model, data, q, v)
    pin.updateFramePlacements(model, data)
    out = dict(absent)
    state = plant.x.tolist()
    out.update(zip(("base." + c for c in _POSE_TWIST), state[0:3] + state[plant.nv:plant.nv + 3]))
    obj = lay.object
    out.update(zip(("object." + c for c in _POSE_TWIST), state[obj.start:obj.stop] + state[plant.nv + obj.start:]))
    for (q_names, qd_names), arm in zip((joints[0:2], joints[2:4]), lay.arms):
        out.update(zip(q_names, state[arm.start:arm.stop]))
        out.update(zip(qd_names, state[plant.nv + arm.start:plant.nv + arm.stop]))
    for names, ee, arm in zip(ends, lay.ee_frames, lay.arms):
        position = data.oMf[ee].translation
        twist = pin.getFrameVelocity(model, data, ee, _LWA)
        # The planar chain's absolute attitude is the sum of its angles: continuous, unlike atan2 of the rotation.
        attitude = state[2] + sum(state[arm.start:arm.stop])
        linear, angular = twist.linear, twist.angular
        out.update(zip(names, (float(position[0]), float(position[1]), attitude,
                               float(linear[0]), float(linear[1]), float(angular[2]))))
    out.update(zip(("object.ax", "object.ay", "object.alpha"), acceleration[obj].tolist()))
    out.update(zip(wrench_names, wrenches.ravel().tolist()))
    out["momentum.px"], out["momentum.py"], out["momentum.L"] = total_momentum(model, data, q, v)
    out["energy.kinetic"] = float(pin.computeKineticEnergy(model, data, q, v))
    out["constraint.residual"] = plant.closure.residual(data, q) if plant.grasped else 0.0
    out["grasped"] = plant.grasped
    return out
