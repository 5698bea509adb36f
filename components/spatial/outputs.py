"""The 3D plant's outputs (the 3D section of INTERFACES.md) from its state and generalized forces.

Attitudes are quaternions (qw, qx, qy, qz), Hamilton, body to I. Those of the
base and the object are the state's own (continuous in time: the integrator
moves them continuously and normalization keeps their sign). Those of the tool
frames come from rotation matrices, whose conversion picks either sign; each
is given the sign closest to the previous output (`EndEffectorSigns`, part of
the state), which is the continuous choice as long as a hand turns by less
than pi between two communication points.
"""
from functools import lru_cache

import numpy as np
import pinocchio as pin

from components.interfaces import ARMS, MAX_JOINTS_3D, POSE_3D, TWIST_3D, plant3d_outputs

LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED


class EndEffectorSigns:
    """The last output quaternion of each tool frame, to keep their signs continuous."""

    def __init__(self, references):
        self.references = np.array(references, dtype=float)

    @classmethod
    def at(cls, plant):
        """References at the plant's initial state: the quaternions with qw >= 0."""
        pin.framesForwardKinematics(plant.model, plant.data, plant.q)
        quats = [wxyz(plant.data.oMf[ee].rotation) for ee in plant.layout.ee_frames]
        return cls([quat if quat[0] >= 0 else -quat for quat in quats])

    def orient(self, i, quat):
        """`quat` or -quat, whichever is closer to the last output of tool frame i; becomes the new reference."""
        if quat @ self.references[i] < 0:
            quat = -quat
        self.references[i] = quat
        return quat

    def get_state(self):
        return self.references.tolist()

    def set_state(self, state):
        self.references = np.array(state, dtype=float)


def wxyz(rotation):
    """Unit quaternion (qw, qx, qy, qz) of a rotation matrix (either sign)."""
    x, y, z, w = pin.Quaternion(rotation).coeffs()
    return np.array([w, x, y, z])


def total_momentum(model, data, q, v):
    """Total linear momentum in I and angular momentum about the origin of I, (6,), from Pinocchio.

    `computeCentroidalMomentum` gives them about the centre of mass; moving the reference point to the origin adds c x p.
    """
    hg = pin.computeCentroidalMomentum(model, data, q, v)
    p = hg.linear
    return np.concatenate((p, hg.angular + np.cross(data.com[0], p)))


@lru_cache(maxsize=None)
def _names(n_joints):
    """Output names in the order `plant_outputs` fills them, and the absent joints' zeros (per arm lengths)."""
    joints = tuple(f"arm{a}.{kind}{k}" for a, n in zip(ARMS, n_joints) for kind in ("q", "qd") for k in range(1, n + 1))
    absent = {f"arm{a}.{kind}{k}": 0.0 for a, n in zip(ARMS, n_joints) for kind in ("q", "qd")
              for k in range(n + 1, MAX_JOINTS_3D + 1)}
    bodies = tuple(f"{body}.{c}" for body in ("base", "ee1", "ee2", "object") for c in POSE_3D + TWIST_3D)
    rest = tuple(p.name for p in plant3d_outputs() if p.name.startswith(("object.a", "wrench", "momentum")))
    rest += ("energy.kinetic", "constraint.residual")
    assert len(set(joints + bodies + rest) | set(absent)) == len(plant3d_outputs()) - 1, "every output but 'grasped'"
    return joints + bodies + rest, absent


def _free_body(q_joint, v_joint, com):
    """Centroid position, quaternion (wxyz), centroid velocity and angular velocity in I, of a free-flyer (13,)."""
    rotation = pin.Quaternion(q_joint[6], q_joint[3], q_joint[4], q_joint[5]).toRotationMatrix()
    linear, angular = v_joint[:3], v_joint[3:]
    return np.concatenate((q_joint[:3] + rotation @ com, (q_joint[6], q_joint[3], q_joint[4], q_joint[5]),
                           rotation @ (linear + np.cross(angular, com)), rotation @ angular))


def _end_effectors(plant):
    """Tool frame poses (quaternion sign-continuous) and tip velocities in I, (26,). Needs FK with velocities."""
    values = []
    for i, ee in enumerate(plant.layout.ee_frames):
        placement = plant.data.oMf[ee]
        twist = pin.getFrameVelocity(plant.model, plant.data, ee, LWA)
        values += [placement.translation, plant.signs.orient(i, wxyz(placement.rotation)), twist.linear, twist.angular]
    return np.concatenate(values)


def _object_acceleration(q_object, v_object, a_object):
    """Classical acceleration of the object's centroid and its angular acceleration, in I, (6,).

    Pinocchio's a is the rate of the body-frame twist; the centroid is the joint origin, so
    d/dt (R v) = R (a_lin + omega x v) and d/dt (R omega) = R a_ang.
    """
    rotation = pin.Quaternion(q_object[6], q_object[3], q_object[4], q_object[5]).toRotationMatrix()
    return np.concatenate((rotation @ (a_object[:3] + np.cross(v_object[3:], v_object[:3])), rotation @ a_object[3:]))


def plant_outputs(plant, tau):
    """Every output at the plant's current state, with generalized forces `tau` (the held inputs)."""
    model, data, lay = plant.model, plant.data, plant.layout
    q, v = plant.q, plant.v
    names, absent = _names(lay.n_joints)
    acceleration = plant.acceleration(q, v, tau)
    wrenches = plant.closure.wrenches(data) if plant.grasped else np.zeros((2, 6))
    pin.forwardKinematics(model, data, q, v)
    pin.updateFramePlacements(model, data)
    residual = plant.closure.residual(data) if plant.grasped else 0.0
    energy = pin.computeKineticEnergy(model, data)
    values = np.concatenate(
        [np.concatenate((q[aq], v[av])) for aq, av in zip(lay.arm_q, lay.arm_v)]
        + [_free_body(q[0:7], v[0:6], lay.base_com), _end_effectors(plant),
           _free_body(q[lay.object_q], v[lay.object_v], np.zeros(3)),
           _object_acceleration(q[lay.object_q], v[lay.object_v], acceleration[lay.object_v]),
           wrenches.ravel(), total_momentum(model, data, q, v), (energy, residual)])
    out = dict(absent)
    out.update(zip(names, values.tolist()))
    out["grasped"] = plant.grasped
    return out
