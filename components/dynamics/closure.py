"""The grasp as a closed kinematic chain: each end-effector welded to its grip frame.

Planar weld: 3 constraints per arm (x, y and attitude of the end-effector equal
those of its weld target: the grip frame composed with the small offset the
hand had when it closed). The constrained accelerations and forces come from
Pinocchio's `constraintDynamics` with one `CONTACT_6D` constraint per hand;
NOTES.md measured it equal to a planar KKT system on `crba`,
`nonLinearEffects` and frame Jacobians to 5e-16 at a fraction of the cost, and
tests/model cross-check it again. Out-of-plane rows of the 6D weld are
identically zero in this planar model; the proximal solver's small
regularisation mu handles that rank deficiency.

Drift control: exact projection at the end of every communication step
(`Closure.project`), in the metric of the mass matrix. The correction is the
impulse of internal constraint forces, so it leaves the total linear momentum
exactly unchanged (and the angular momentum up to the square of the
correction, about 1e-24 here). Baumgarte terms are not used: at the tolerances
used the drift within one step stays below 1e-12 m, and projection removes it.
"""
import math

import numpy as np
import pinocchio as pin

from components.dynamics.model import planar_placement

PROXIMAL = pin.ProximalSettings(1e-14, 1e-12, 10)   # accuracy, mu, max iterations (NOTES.md: mu = 1e-12)
_LWA = pin.ReferenceFrame.LOCAL_WORLD_ALIGNED
NO_OFFSET = ((0.0, 0.0, 0.0), (0.0, 0.0, 0.0))


def compose_planar(a, b):
    """Planar pose a o b: b = (x, y, theta) expressed in frame a."""
    c, s = math.cos(a[2]), math.sin(a[2])
    return (a[0] + c * b[0] - s * b[1], a[1] + s * b[0] + c * b[1], a[2] + b[2])


class Closure:
    """Both hands welded to their targets on the object, for one model and one set of offsets."""

    def __init__(self, model, layout, grips, offsets=NO_OFFSET):
        """grips : (x, y, theta) of each grip frame in the object frame; offsets : each hand's pose in its grip frame."""
        self.model, self.layout, self.grips, self.offsets = model, layout, tuple(grips), tuple(tuple(o) for o in offsets)
        self.targets = tuple(compose_planar(g, o) for g, o in zip(grips, self.offsets))  # in the object frame
        self.welds = pin.StdVec_RigidConstraintModel()
        self.weld_datas = pin.StdVec_RigidConstraintData()
        for ee, target in zip(layout.ee_frames, self.targets):
            hand = model.frames[ee]
            weld = pin.RigidConstraintModel(pin.ContactType.CONTACT_6D, model, hand.parentJoint, hand.placement,
                                            layout.object_joint, planar_placement(*target), pin.ReferenceFrame.LOCAL)
            self.welds.append(weld)
            self.weld_datas.append(weld.createData())
        # Python references to the elements (constraintDynamics fills them in place): iterating the
        # bound std::vector builds a wrapper per element, 1.5 us each.
        self._weld_datas = tuple(self.weld_datas[i] for i in range(len(self.weld_datas)))
        self._initialized_for = None

    def retarget(self, offsets):
        """Weld the hands at new `offsets` (each hand's pose in its grip frame), in place.

        The same constraint objects with their second placement moved: the accelerations equal those
        of a new `Closure(model, layout, grips, offsets)` to the last bit, without the 20 us of building
        one (a controller re-welds its nominal chain where the hands are at every sample).
        """
        self.offsets = tuple(tuple(o) for o in offsets)
        self.targets = tuple(compose_planar(g, o) for g, o in zip(self.grips, self.offsets))
        for weld, target in zip(self.welds, self.targets):
            weld.joint2_placement = planar_placement(*target)

    def acceleration(self, data, q, v, tau):
        """Generalized acceleration of the closed chain (fills data.lambda_c)."""
        if self._initialized_for is not data:
            pin.initConstraintDynamics(self.model, data, self.welds, self.weld_datas)
            self._initialized_for = data
        return pin.constraintDynamics(self.model, data, q, v, tau, self.welds, self.weld_datas, PROXIMAL)

    def target_poses(self, q):
        """World pose (x, y, theta) of each weld target, from the object's coordinates."""
        return tuple(compose_planar(q[self.layout.object], t) for t in self.targets)

    def _pose_errors(self, data, q):
        """`hand_errors` as 6 floats (dx1, dy1, dth1, dx2, dy2, dth2). Needs frame placements.

        Python floats, not numpy: on 2 x 3 numbers each numpy call costs more than the arithmetic
        (this runs at every communication step, for the projection and for the residual output).
        """
        qs, lay, placements = q.tolist(), self.layout, data.oMf
        obj, base_theta = qs[lay.object], qs[lay.base][2]
        errors = []
        for ee, arm, target in zip(lay.ee_frames, lay.arms, self.targets):
            x, y, theta = compose_planar(obj, target)
            hand_x, hand_y, _ = placements[ee].translation.tolist()
            errors += (hand_x - x, hand_y - y, math.remainder(base_theta + sum(qs[arm]) - theta, math.tau))
        return errors

    def hand_errors(self, data, q):
        """Pose error of each hand against its target, (2, 3): dx, dy in I, dtheta. Needs frame placements."""
        return np.array(self._pose_errors(data, q)).reshape(2, 3)

    def jacobian(self, data, q):
        """Rows x, y, wz of the rate of `hand_errors`, (6, nv). Needs computeJointJacobians and frame placements.

        The target is a point of the object: its velocity is the grip frame's
        transported to the target point, v_t = v_g + omega x (p_t - p_g).
        """
        rows = np.empty((6, self.model.nv))
        for i, (ee, grip, target) in enumerate(zip(self.layout.ee_frames, self.layout.grip_frames, self.target_poses(q))):
            j_grip = pin.getFrameJacobian(self.model, data, grip, _LWA)
            relative = pin.getFrameJacobian(self.model, data, ee, _LWA) - j_grip
            p_grip = data.oMf[grip].translation
            rx, ry = target[0] - p_grip[0], target[1] - p_grip[1]
            rows[3 * i] = relative[0] + ry * j_grip[5]
            rows[3 * i + 1] = relative[1] - rx * j_grip[5]
            rows[3 * i + 2] = relative[5]
        return rows

    def residual(self, data, q):
        """Largest hand error (m, and rad counted as m at 1 m). Needs frame placements."""
        return max(map(abs, self._pose_errors(data, q)))

    def _rate_list(self, data, q):
        """`rates` as 6 floats, from the frame velocities already in `data` (forwardKinematics at (q, v))."""
        rates, obj, placements = [], q[self.layout.object].tolist(), data.oMf
        for ee, grip, target in zip(self.layout.ee_frames, self.layout.grip_frames, self.targets):
            x, y, _ = compose_planar(obj, target)
            vx_h, vy_h, _, _, _, omega_h = pin.getFrameVelocity(self.model, data, ee, _LWA).vector.tolist()
            vx_g, vy_g, _, _, _, omega = pin.getFrameVelocity(self.model, data, grip, _LWA).vector.tolist()
            grip_x, grip_y, _ = placements[grip].translation.tolist()
            rates += (vx_h - (vx_g - omega * (y - grip_y)), vy_h - (vy_g + omega * (x - grip_x)), omega_h - omega)
        return rates

    def rates(self, data, q, v):
        """The rate of `hand_errors`, (6,), from frame velocities: equal to `jacobian(data, q) @ v`, cheaper."""
        pin.forwardKinematics(self.model, data, q, v)
        pin.updateFramePlacements(self.model, data)
        return np.array(self._rate_list(data, q))

    def project(self, data, q, v, iterations=4, threshold=1e-13):
        """Project (q, v) onto the closed chain: Gauss-Newton position steps in the M metric, then velocities.

        A correction is applied only while the error exceeds `threshold`
        (m, rad; m/s, rad/s): far below the 1e-9 m the plant promises, and it
        spares the mass-matrix solves on the many steps that need none. Returns
        (q, v); the very arrays given when neither needed a correction (the
        usual case after a step: the drift is about 1e-15), so that a caller
        can keep what it computed at that state. Leaves the frame placements
        and velocities of the returned state in `data`.
        """
        return self.project_state(data, q, v, iterations, threshold)[:2]

    def project_state(self, data, q, v, iterations=4, threshold=1e-13):
        """`project`, and the `residual` at the state it returns: (q, v, residual).

        The position check has computed the hand errors there (unless the last Gauss-Newton step
        used up the iterations): the residual output costs nothing more.
        """
        model = self.model
        pin.forwardKinematics(model, data, q, v)   # placements and velocities: both checks read them
        pin.updateFramePlacements(model, data)
        for _ in range(iterations):
            error = self._pose_errors(data, q)
            residual = max(map(abs, error))
            if residual < threshold:
                break
            pin.computeJointJacobians(model, data, q)
            q = q + mass_weighted_correction(model, data, q, self.jacobian(data, q), np.array(error))
            pin.forwardKinematics(model, data, q, v)
            pin.updateFramePlacements(model, data)
        else:
            residual = self.residual(data, q)
        rate = self._rate_list(data, q)
        if max(map(abs, rate)) < threshold:
            return q, v, residual
        pin.computeJointJacobians(model, data, q)
        pin.updateFramePlacements(model, data)
        v = v + mass_weighted_correction(model, data, q, self.jacobian(data, q), np.array(rate))
        pin.forwardKinematics(model, data, q, v)
        pin.updateFramePlacements(model, data)
        return q, v, residual

    def wrenches(self, data):
        """Wrench (fx, fy, mz) each hand applies to the object, in I, about its grip point, (2, 3).

        Pinocchio's lambda_c is the constraint force on the first body of each
        constraint (the hand), in the LOCAL frame of the hand's contact frame;
        the object receives its opposite. Valid after `acceleration`.
        """
        forces = -data.lambda_c.reshape(2, 2, 3)   # per hand: linear, angular (LOCAL)
        wrenches = np.empty((2, 3))
        for i, weld_data in enumerate(self._weld_datas):
            in_world = weld_data.oMc1.rotation @ forces[i].T   # (3, 2): force and moment in I
            wrenches[i] = in_world[0, 0], in_world[1, 0], in_world[2, 1]
        return wrenches


def mass_weighted_correction(model, data, q, jacobian, error):
    """The smallest M-norm dx with J dx = -error: dx = -M^-1 J^T (J M^-1 J^T)^-1 error.

    As a velocity change it is the impulse of the constraint forces alone,
    which are internal: total linear and angular momentum do not change.
    """
    minv = pin.computeMinverse(model, data, q)
    minv = np.triu(minv) + np.triu(minv, 1).T   # computeMinverse fills the upper triangle only
    mjt = minv @ jacobian.T
    return -mjt @ np.linalg.solve(jacobian @ mjt, error)


def hand_poses_in_grips(data, layout, q, grips):
    """Each hand's planar pose expressed in its grip frame (the weld offset if it closed now)."""
    offsets = []
    for ee, arm, grip in zip(layout.ee_frames, layout.arms, grips):
        target = compose_planar(q[layout.object], grip)
        hand = data.oMf[ee].translation
        dx, dy = hand[0] - target[0], hand[1] - target[1]
        c, s = math.cos(target[2]), math.sin(target[2])
        offsets.append((c * dx + s * dy, -s * dx + c * dy, math.remainder(q[layout.base][2] + q[arm].sum() - target[2], math.tau)))
    return tuple(offsets)
