"""The 3D plant's initial state: generalized coordinates from the parameters, and the grasp by inverse kinematics.

Redundancy: a 7-joint arm reaching a 6D grip frame has a one-dimensional
family of solutions. `solve_grasp_ik` returns the one closest to the posture
given by the parameters `arm*.q*_0` (a local minimum of |q - q_0| on the
solution set: at the solution, q - q_0 is orthogonal to the self-motion
directions, the null space of the hand Jacobian). With fewer than 6 joints it
is the least-squares solution, exact when the grip frame is reachable (the
planar special case). Base and object stay where the parameters put them.
"""
import numpy as np
import pinocchio as pin

from components.errors import InconsistentStateError
from components.spatial.model import free_flyer_configuration, free_flyer_velocity

LOCAL = pin.ReferenceFrame.LOCAL
IK_ITERATIONS = 200
IK_TOLERANCE = 1e-14      # rad, m: log6 of the hand's error and the null-space step
MAX_IK_STEP = 0.5         # rad: a longer Newton step is shortened (far from the solution the model is poor)


def initial_coordinates(layout, initial):
    """(q, v) of the model from `parameters.InitialState3D` (centroid poses and velocities in I)."""
    q, v = np.zeros(layout.nq), np.zeros(layout.nv)
    base, obj = initial.base, initial.object
    q[0:7] = free_flyer_configuration(base.position, base.quaternion, layout.base_com)
    q[layout.object_q] = free_flyer_configuration(obj.position, obj.quaternion)
    v[0:6] = free_flyer_velocity(q[0:7], base.velocity, base.omega, layout.base_com)
    v[layout.object_v] = free_flyer_velocity(q[layout.object_q], obj.velocity, obj.omega)
    for arm_q, arm_v, n, angles, rates in zip(layout.arm_q, layout.arm_v, layout.n_joints, initial.q, initial.qd):
        q[arm_q] = angles[:n]
        v[arm_v] = rates[:n]
    return q, v


def solve_grasp_ik(model, data, layout, q):
    """Joint angles putting each tool frame on its grip frame, closest to the posture in `q`; returns the new q."""
    q = q.copy()
    for ee, grip, arm_q, arm_v in zip(layout.ee_frames, layout.grip_frames, layout.arm_q, layout.arm_v):
        reference = q[arm_q].copy()
        for _ in range(IK_ITERATIONS):
            pin.framesForwardKinematics(model, data, q)
            error = pin.log6(data.oMf[ee].actInv(data.oMf[grip])).vector   # grip frame seen from the hand
            jacobian = pin.computeFrameJacobian(model, data, q, ee, LOCAL)[:, arm_v]
            pseudo_inverse = np.linalg.pinv(jacobian, rcond=1e-10)
            null_step = (np.eye(jacobian.shape[1]) - pseudo_inverse @ jacobian) @ (reference - q[arm_q])
            step = pseudo_inverse @ error + null_step
            length = float(np.linalg.norm(step))
            q[arm_q] += step * min(1.0, MAX_IK_STEP / length) if length > 0 else 0.0
            if np.max(np.abs(error)) < IK_TOLERANCE and np.max(np.abs(null_step)) < IK_TOLERANCE:
                break
    return q


def check_grasp(errors, capture):
    """Refuse a grasped start whose hands are off their grip frames beyond the capture tolerances.

    errors : (2, 2) distance (m) and angle (rad) of each hand to its grip frame.
    """
    for a, (distance, angle) in zip((1, 2), errors):
        if distance > capture.position or angle > capture.angle:
            raise InconsistentStateError(
                f"grasped0 is true but end-effector {a} is {distance:.3g} m and {angle:.3g} rad from grip frame {a} "
                f"(capture.position = {capture.position:g} m, capture.angle = {capture.angle:g} rad): change base.*0, "
                f"arm{a}.q*_0 or object.*0, set solve_ik0 = true, or set grasped0 = false")
