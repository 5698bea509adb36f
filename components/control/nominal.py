"""The controller's own nominal model of robot and object, and the rigid-body terms Zhao et al.'s law needs.

The model is the plant's (`components.dynamics.model.build_model`), built from
the controller's parameters, which may differ from the plant's (model
mismatch). Every term is a Pinocchio call or a reading of its results;
time-derivative terms are exact, never finite differences:

- J-dot v of the hands: Pinocchio's classical frame accelerations after
  forward kinematics at zero generalized acceleration;
- the total momentum P v and its rate P-dot v: read from the floating-base
  rows of the mass matrix and of the bias forces. The base and the object
  are each a PX -> PY -> RZ chain whose RZ axis passes through the body's
  centroid, so the generalized momenta conjugate to (x, y, theta) are the
  subtree's linear momentum and its angular momentum about that centroid,
  and the bias forces on those rows (RNEA at zero acceleration) are the
  wrench the joint transmits, i.e. the rate of the subtree's momentum, with
  the moment taken about the (momentarily fixed) point on the axis: moving
  it to the origin of I adds p x f. tests/model
  cross-checks both against `computeCentroidalMap` and
  `computeCentroidalMomentumTimeVariation`.
"""
from typing import NamedTuple

import numpy as np
import pinocchio as pin

from components.dynamics.model import build_model, pack_configuration

_PLANAR_ROWS = [0, 1, 5]                    # x, y, wz of a 6D motion or force
_TWO_HANDS_PLANAR = np.array([0, 1, 5, 6, 7, 11])   # the same rows of two 6D motions stacked
_LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED


class RigidBodyTerms(NamedTuple):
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


def moment_transfer(point):
    """The (3, 3) map of (px, py, L_p) to (px, py, L_O), L_O = L_p + x py - y px, for `point` = (x, y) in I."""
    x, y = float(point[0]), float(point[1])
    return np.array([[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [-y, x, 1.0]])


class NominalModel:
    """Pinocchio model of robot and object from the controller's parameters, and one data workspace."""

    def __init__(self, robot, target):
        self.model, self.layout = build_model(robot, target)
        self.data = self.model.createData()
        self.nr = self.layout.object.start
        self._zero = np.zeros(self.model.nv)
        self._upper = np.triu(np.ones((self.model.nv, self.model.nv), dtype=bool))

    def configuration(self, base, q_arms, obj):
        """Generalized coordinates (or velocities) from base (3,), joints (2N,) and object (3,)."""
        return pack_configuration(self.layout, base, q_arms, obj)

    def terms(self, q, v):
        """All `RigidBodyTerms` at (q, v).

        Each numpy call on these small arrays costs 1 to 3 us, more than the arithmetic: the two hands'
        Jacobians and accelerations are stacked before their planar rows are taken, and each momentum
        transfer is one (3, 3) product.
        """
        model, data, nr, obj = self.model, self.data, self.nr, self.layout.object
        M = pin.crba(model, data, q)
        M = np.where(self._upper, M, M.T)            # crba fills the upper triangle only
        n = pin.rnea(model, data, q, v, self._zero)  # bias forces (rnea leaves data.oMi as it was)
        pin.forwardKinematics(model, data, q, v, self._zero)
        pin.updateFramePlacements(model, data)
        ee1, ee2 = self.layout.ee_frames
        J_h_dot_v = np.concatenate((pin.getFrameClassicalAcceleration(model, data, ee1, _LWA).vector,
                                    pin.getFrameClassicalAcceleration(model, data, ee2, _LWA).vector))
        pin.computeJointJacobians(model, data)       # on the placements just computed
        J_h = np.concatenate((pin.getFrameJacobian(model, data, ee1, _LWA), pin.getFrameJacobian(model, data, ee2, _LWA)))
        base, target = moment_transfer(q[:2]), moment_transfer(q[obj])
        P = np.concatenate((base @ M[:3, :nr], target @ M[obj, obj]), axis=1)
        P_dot_v = base @ n[:3] + target @ n[obj]
        placements, (x_c, y_c, _) = data.oMf, q[obj].tolist()
        r = np.array([placements[g].translation[:2].tolist() for g in self.layout.grip_frames]) - (x_c, y_c)
        return RigidBodyTerms(M[:nr, :nr], n[:nr], M[obj, obj], n[obj], J_h[_TWO_HANDS_PLANAR, :nr],
                              J_h_dot_v[_TWO_HANDS_PLANAR], P, P_dot_v, r, v)
