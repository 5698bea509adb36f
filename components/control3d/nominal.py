"""The 3D controller's own model of robot and object, and the rigid-body terms Zhao et al.'s law needs.

The model is the 3D plant's (`components.spatial.model.build_model` on the same
URDF and object parameters), with the URDF's masses and inertias optionally
scaled per body (a model mismatch). Every robot term is a Pinocchio call or a
reading of its results; rates are exact, never finite differences:

- J-dot v of the hands: Pinocchio's classical frame accelerations (LOCAL_WORLD_ALIGNED)
  after forward kinematics at zero generalized acceleration;
- the robot's momentum and its rate: the free-flyer base rows of the mass matrix
  and of the bias forces. For a root free-flyer, H_b v is the whole robot's spatial
  momentum in the base joint frame and the bias rows n_b (RNEA at zero acceleration)
  the net force the robot would need through that joint, i.e. the rate of that
  momentum (in an inertial frame momentarily at the base frame); the dual action of
  the base placement oMb takes both to the origin of I, so the robot's momentum is
  P_r v_r = Ad*_oMb H_b v_r and its rate P_r a_r + Ad*_oMb n_b. tests/model cross-checks
  both against `computeCentroidalMomentum` and its time variation.

The object's terms are its Newton-Euler equation (13) in I (`zhao3d.ObjectDynamics3D`)
with the controller's object mass and inertia.
"""
from dataclasses import dataclass

import numpy as np
import pinocchio as pin

from components.spatial.model import build_model
from components.spatial.urdf import read_robot

_LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED


@dataclass(frozen=True)
class RigidBodyTerms3D:
    """Robot terms at one state; nr = 6 + n robot velocities (base in its joint frame, joints).

    H : (nr, nr) robot mass matrix; n : (nr,) robot bias forces; J_h : (12, nr) hand Jacobians (tool
    point velocity and angular velocity in I, hand 1 then 2); J_h_dot_v : (12,) hand classical
    accelerations at zero acceleration; P_r : (6, nr) robot momentum (p, L about the origin of I) per
    robot velocity; P_r_dot_v : (6,) its rate at zero acceleration; p_ee : (2, 3) tool points in I;
    v_r : (nr,) robot velocity.
    """
    H: np.ndarray
    n: np.ndarray
    J_h: np.ndarray
    J_h_dot_v: np.ndarray
    P_r: np.ndarray
    P_r_dot_v: np.ndarray
    p_ee: np.ndarray
    v_r: np.ndarray


def scale_inertias(model, joint_ids, scales):
    """Multiply the mass and rotational inertia of the body of each joint in `joint_ids` by its scale (centroid kept)."""
    for joint, scale in zip(joint_ids, scales):
        inertia = model.inertias[joint]
        model.inertias[joint] = pin.Inertia(scale * inertia.mass, inertia.lever.copy(), scale * inertia.inertia)


class NominalModel3D:
    """Pinocchio model of robot and object from the controller's parameters, and one data workspace."""

    def __init__(self, urdf, tools, target, scales):
        """scales : (base scale, (arm 1 scales per joint), (arm 2 scales per joint)); a scale per joint beyond an
        arm's own is ignored."""
        robot = read_robot(urdf, tools)
        self.model, self.layout = build_model(robot, target)
        base_scale, arm_scales = scales[0], scales[1:]
        joints = [1] + [self.model.getJointId(j) for arm in robot.arms for j in arm.joints]
        factors = [base_scale] + [s for arm, arm_s in zip(robot.arms, arm_scales) for s in arm_s[:len(arm.joints)]]
        scale_inertias(self.model, joints, factors)
        self.base_com = self.model.inertias[1].lever.copy()   # the scaled base keeps its centroid
        self.data = self.model.createData()
        self.nr = self.layout.object_v.start
        self._zero = np.zeros(self.model.nv)
        self._upper = np.triu(np.ones((self.model.nv, self.model.nv), dtype=bool))
        # Where arm 1's then arm 2's joints are in q and v (arm 1 need not come first in the URDF).
        self.q_index = np.concatenate([np.arange(s.start, s.stop) for s in self.layout.arm_q])
        self.v_index = np.concatenate([np.arange(s.start, s.stop) for s in self.layout.arm_v])
        self._q, self._v = pin.neutral(self.model), np.zeros(self.model.nv)

    def configuration(self, base, joints):
        """(q, v) of the model from the base's measured centroid pose and twist in I and the joint angles and rates.

        base : (position (3,), quaternion (qw, qx, qy, qz) body to I, velocity (3,), angular velocity (3,)); joints :
        (angles (n,), rates (n,)), arm 1's joints then arm 2's. The object's coordinates stay at rest at
        the origin: no robot term depends on them (the object is a separate subtree of the model).
        """
        position, (qw, qx, qy, qz), velocity, omega = base
        quaternion = pin.Quaternion(qw, qx, qy, qz)   # unit (checked by the block)
        rotation = quaternion.toRotationMatrix()
        q, v = self._q.copy(), self._v.copy()
        q[:3] = position - rotation @ self.base_com
        q[3:7] = quaternion.coeffs()
        omega_local = rotation.T @ omega
        v[:3] = rotation.T @ velocity - pin.skew(omega_local) @ self.base_com
        v[3:6] = omega_local
        q[self.q_index], v[self.v_index] = joints
        return q, v

    def terms(self, q, v):
        """`RigidBodyTerms3D` at (q, v)."""
        model, data, nr, lay = self.model, self.data, self.nr, self.layout
        H = pin.crba(model, data, q)
        H = np.where(self._upper, H, H.T)[:nr, :nr]     # crba fills the upper triangle only
        n = pin.rnea(model, data, q, v, self._zero)[:nr]
        pin.forwardKinematics(model, data, q, v, self._zero)
        pin.updateFramePlacements(model, data)
        J_h_dot_v = np.concatenate([pin.getFrameClassicalAcceleration(model, data, ee, _LWA).vector
                                    for ee in lay.ee_frames])
        pin.computeJointJacobians(model, data)          # on the placements just computed
        J_h = np.vstack([pin.getFrameJacobian(model, data, ee, _LWA)[:, :nr] for ee in lay.ee_frames])
        to_origin = data.oMi[1].toDualActionMatrix()     # base joint frame -> origin of I, for momenta and forces
        p_ee = np.array([data.oMf[ee].translation for ee in lay.ee_frames])
        return RigidBodyTerms3D(H, n, J_h, J_h_dot_v, to_origin @ H[:6], to_origin @ n[:6], p_ee, v[:nr])
