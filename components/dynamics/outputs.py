"""The plant's outputs (INTERFACES.md) computed from its state and generalized forces."""
import numpy as np
import pinocchio as pin

from components.interfaces import ARMS, MAX_LINKS

_LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED


def total_momentum(model, data, q, v):
    """Total linear momentum (px, py) in I and angular momentum about the origin of I, from Pinocchio.

    `computeCentroidalMomentum` gives the momentum about the centre of mass;
    moving the reference point to the origin adds c x p.
    """
    hg = pin.computeCentroidalMomentum(model, data, q, v)
    c = data.com[0]
    p = hg.linear
    return p[0], p[1], hg.angular[2] + c[0] * p[1] - c[1] * p[0]


def _pose_twist(prefix, pose, twist):
    return {f"{prefix}.x": pose[0], f"{prefix}.y": pose[1], f"{prefix}.theta": pose[2],
            f"{prefix}.vx": twist[0], f"{prefix}.vy": twist[1], f"{prefix}.omega": twist[2]}


def _arm_outputs(plant, q, v):
    out = {}
    lay = plant.layout
    for a, arm, ee in zip(ARMS, lay.arms, lay.ee_frames):
        joints, rates = q[arm], v[arm]
        for k in range(1, MAX_LINKS + 1):
            inside = k <= lay.n_links
            out[f"arm{a}.q{k}"] = float(joints[k - 1]) if inside else 0.0
            out[f"arm{a}.qd{k}"] = float(rates[k - 1]) if inside else 0.0
        position = plant.data.oMf[ee].translation
        twist = pin.getFrameVelocity(plant.model, plant.data, ee, _LWA)
        # The planar chain's absolute attitude is the sum of its angles: continuous, unlike atan2 of the rotation.
        attitude = q[lay.base][2] + joints.sum()
        out.update(_pose_twist(f"ee{a}", (position[0], position[1], attitude), (*twist.linear[:2], twist.angular[2])))
    return out


def plant_outputs(plant, tau):
    """All outputs at the plant's current state, with generalized forces `tau` (the held inputs)."""
    model, data, lay = plant.model, plant.data, plant.layout
    q, v = plant.x[:plant.nv], plant.x[plant.nv:]
    acceleration = plant.acceleration(q, v, tau)
    wrenches = plant.closure.wrenches(data) if plant.grasped else np.zeros((2, 3))
    pin.forwardKinematics(model, data, q, v)
    pin.updateFramePlacements(model, data)
    out = _pose_twist("base", q[lay.base], v[lay.base])
    out.update(_pose_twist("object", q[lay.object], v[lay.object]))
    out.update(_arm_outputs(plant, q, v))
    a_obj = acceleration[lay.object]
    out["object.ax"], out["object.ay"], out["object.alpha"] = a_obj
    for a, (fx, fy, mz) in zip(ARMS, wrenches):
        out[f"wrench{a}.fx"], out[f"wrench{a}.fy"], out[f"wrench{a}.mz"] = fx, fy, mz
    out["momentum.px"], out["momentum.py"], out["momentum.L"] = total_momentum(model, data, q, v)
    out["energy.kinetic"] = pin.computeKineticEnergy(model, data, q, v)
    out["constraint.residual"] = plant.closure.residual(data, q) if plant.grasped else 0.0
    out["grasped"] = plant.grasped
    return {k: (float(val) if not isinstance(val, bool) else val) for k, val in out.items()}
