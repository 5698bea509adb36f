"""The controller's own nominal model of robot and object, and the rigid-body terms Zhao et al.'s law needs.

The model is the plant's (`components.dynamics.model.build_model`), built from
the controller's parameters, which may differ from the plant's (model
mismatch). Every term is one Pinocchio call or a reading of its results;
time-derivative terms are exact: Pinocchio's classical accelerations and
centroidal momentum rate evaluated at zero generalized acceleration give
J-dot v and P-dot v (no finite differences).
"""
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from components.dynamics.model import build_model, pack_configuration

_PLANAR_ROWS = [0, 1, 5]                    # x, y, wz of a 6D motion or force
_LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED


@dataclass(frozen=True)
class RigidBodyTerms:
    """Rigid-body terms at one state (q, v) of robot and object; nr = 3 + 2N robot coordinates.

    H : (nr, nr) robot mass matrix; n : (nr,) robot bias forces; M_c : (3, 3), C_c : (3,) the
    object's; J_h : (6, nr) hand Jacobians (x, y, wz of hand 1 then 2 at the hand point, in I);
    J_h_dot_v : (6,) hand classical accelerations at zero acceleration; P : (3, nr + 3) total
    momentum (px, py, L about the origin of I) per generalized velocity; P_dot_v : (3,) its rate
    at zero acceleration; r : (2, 2) grip points minus the object centroid in I; v : (nr + 3,).
    """
    H: np.ndarray
    n: np.ndarray
    M_c: np.ndarray
    C_c: np.ndarray
    J_h: np.ndarray
    J_h_dot_v: np.ndarray
    P: np.ndarray
    P_dot_v: np.ndarray
    r: np.ndarray
    v: np.ndarray


def momentum_about_origin(linear, angular_at_com, com):
    """(px, py, L_O) from linear momentum rows and angular momentum about the centre of mass: L_O = L_G + c x p.

    The same transport holds for the rates at zero acceleration, because c-dot x p = 0 (c-dot = p / m).
    """
    return np.vstack((linear[0], linear[1], angular_at_com + com[0] * linear[1] - com[1] * linear[0]))


class NominalModel:
    """Pinocchio model of robot and object from the controller's parameters, and one data workspace."""

    def __init__(self, robot, target):
        self.model, self.layout = build_model(robot, target)
        self.data = self.model.createData()
        self.nr = self.layout.object.start
        self._zero = np.zeros(self.model.nv)

    def configuration(self, base, q_arms, obj):
        """Generalized coordinates (or velocities) from base (3,), joints (2N,) and object (3,)."""
        return pack_configuration(self.layout, base, q_arms, obj)

    def terms(self, q, v):
        """All `RigidBodyTerms` at (q, v)."""
        model, data, nr, lay = self.model, self.data, self.nr, self.layout
        M = pin.crba(model, data, q)
        M = np.triu(M) + np.triu(M, 1).T              # crba fills the upper triangle only
        n = pin.nonLinearEffects(model, data, q, v)
        A_g = pin.computeCentroidalMap(model, data, q)
        P = momentum_about_origin(A_g[:2], A_g[5], data.com[0])
        pin.computeCentroidalMomentumTimeVariation(model, data, q, v, self._zero)   # also kinematics with a = 0
        P_dot_v = momentum_about_origin(data.dhg.linear[:2, None], data.dhg.angular[2:], data.com[0]).ravel()
        pin.updateFramePlacements(model, data)
        J_h_dot_v = np.concatenate([pin.getFrameClassicalAcceleration(model, data, ee, _LWA).vector[_PLANAR_ROWS]
                                    for ee in lay.ee_frames])
        pin.computeJointJacobians(model, data, q)
        J_h = np.vstack([pin.getFrameJacobian(model, data, ee, _LWA)[_PLANAR_ROWS, :nr] for ee in lay.ee_frames])
        centroid = q[lay.object][:2]
        r = np.array([data.oMf[g].translation[:2] - centroid for g in lay.grip_frames])
        obj = lay.object
        return RigidBodyTerms(M[:nr, :nr], n[:nr], M[obj, obj], n[obj], J_h, J_h_dot_v, P, P_dot_v, r, v)
