"""The grasp in 3D: each tool frame welded to its target on the object by a 6D constraint.

A weld's target is the grip frame composed with the small offset the hand had
when it closed (`hand_offsets`), so that nothing jumps at engagement. The
constrained accelerations and forces come from Pinocchio's `constraintDynamics`
with one `CONTACT_6D` `RigidConstraintModel` per hand (LOCAL: the constraint
twist and force are expressed in the hand's tool frame), as in the plane
(components/dynamics/closure.py). The proximal settings (mu = 1e-12) also cover
redundant welds: a robot whose joint axes are all parallel (the planar special
case) leaves two out-of-plane rows of the 12 dependent.

Drift control, as in the plane: after each communication step the state is
projected back onto the closed chain in the metric of M, positions by Gauss-
Newton on log6 of the weld errors (configuration updated with pin.integrate),
then velocities. Both corrections are impulses of internal constraint forces at
coincident frames: total linear and angular momentum do not change.
"""
import math

import numpy as np
import pinocchio as pin

PROXIMAL = pin.ProximalSettings(1e-14, 1e-12, 10)   # accuracy, mu, max iterations (NOTES.md: mu = 1e-12)
EXACT = pin.ProximalSettings(1e-14, 0.0, 1)         # independent welds: one exact solve of the KKT system
LOCAL = pin.ReferenceFrame.LOCAL
PROJECTION_THRESHOLD = 1e-12   # m, rad, m/s, rad/s: the drift of one step is ~5e-14 (tests/model), the promise 1e-9


class Closure:
    """Both hands welded to their targets on the object, for one model and one pair of offsets."""

    def __init__(self, model, layout, grips, offsets=None, redundant=True):
        """grips : pin.SE3 of each grip frame in the object frame; offsets : each hand's pose in its grip frame.

        redundant : whether the 12 weld rows may be dependent (`is_redundant`); independent welds are
        solved exactly without the proximal iterations, at 15 % less cost.
        """
        self.model, self.layout, self.redundant = model, layout, redundant
        self.settings = PROXIMAL if redundant else EXACT
        self.offsets = tuple(offsets) if offsets is not None else (pin.SE3.Identity(), pin.SE3.Identity())
        self.targets = tuple(g * o for g, o in zip(grips, self.offsets))   # in the object frame
        self.welds = pin.StdVec_RigidConstraintModel()
        self.weld_datas = pin.StdVec_RigidConstraintData()
        for ee, target in zip(layout.ee_frames, self.targets):
            hand = model.frames[ee]
            weld = pin.RigidConstraintModel(pin.ContactType.CONTACT_6D, model, hand.parentJoint, hand.placement,
                                            layout.object_joint, target, LOCAL)
            self.welds.append(weld)
            self.weld_datas.append(weld.createData())
        # Python lists of references to the same two elements: iterating a Pinocchio StdVec costs ~2 us per element.
        self._welds = [self.welds[i] for i in range(2)]
        self._weld_datas = [self.weld_datas[i] for i in range(2)]
        self._initialized_for = None

    def acceleration(self, data, q, v, tau):
        """Generalized acceleration of the closed chain (fills data.lambda_c, the weld forces)."""
        if self._initialized_for is not data:
            pin.initConstraintDynamics(self.model, data, self.welds, self.weld_datas)
            self._initialized_for = data
        return pin.constraintDynamics(self.model, data, q, v, tau, self.welds, self.weld_datas, self.settings)

    def _place(self, data):
        """Weld frames from data.oMi (forward kinematics done): oMc1 (hand), oMc2 (target), c1Mc2. Returns the datas."""
        for weld, weld_data in zip(self._welds, self._weld_datas):
            weld.calc(self.model, data, weld_data)
        return self._weld_datas

    def errors(self, data):
        """Position error (m) and attitude error (rad) of each weld, (2, 2). Needs forward kinematics (data.oMi)."""
        self._place(data)
        return np.array([distance_and_angle(d.c1Mc2) for d in self._weld_datas])

    def residual(self, data):
        """The largest position (m) or attitude (rad) error of either weld. Needs forward kinematics."""
        return max(max(distance_and_angle(d.c1Mc2)) for d in self._place(data))

    def _error_vector(self, data):
        """log6 of each target in its hand frame, (12,): the hand displacement (hand frame) that closes the weld."""
        return np.concatenate([pin.log6(d.c1Mc2).vector for d in self._weld_datas])

    def jacobian(self, data, q):
        """(12, nv) rate of the weld twists (hand relative to target, hand frame): zero on the closed chain."""
        pin.computeJointJacobians(self.model, data, q)
        self._place(data)
        return pin.getConstraintsJacobian(self.model, data, self.welds, self.weld_datas)

    def violations(self, data, q, v):
        """Weld errors (`_error_vector`) and weld twists J v, (12,) each."""
        error, rate, _ = self._violations(data, q, v)
        return error, rate

    def _violations(self, data, q, v):
        # One computeJointJacobians and getConstraintsJacobian cost less than the weld twists from frame
        # velocities (measured 3.9 us against 11 us: fewer Python calls).
        jacobian = self.jacobian(data, q)
        return self._error_vector(data), jacobian @ v, jacobian

    def project(self, data, q, v, iterations=4, threshold=PROJECTION_THRESHOLD):
        """Project (q, v) onto the closed chain: Gauss-Newton position steps in the M metric, then velocities.

        A correction is applied only while an error exceeds `threshold` (m, rad; m/s, rad/s): it spares
        the mass-matrix solves on the many steps that need none. Returns the same arrays when none is needed.
        """
        error, rate, jacobian = self._violations(data, q, v)
        for _ in range(iterations):
            if np.abs(error).max() < threshold:
                break
            q = pin.integrate(self.model, q, mass_weighted_correction(self.model, data, q, jacobian, error))
            error, rate, jacobian = self._violations(data, q, v)
        if np.abs(rate).max() < threshold:
            return q, v
        return q, v - mass_weighted_correction(self.model, data, q, jacobian, rate)

    def wrenches(self, data):
        """Wrench (fx, fy, fz, mx, my, mz) each hand applies to the object, in I, about the weld point, (2, 6).

        Pinocchio's lambda_c is the force on the first body of each constraint
        (the hand), in the hand's frame; the object receives its opposite.
        Valid after `acceleration` with the same data.
        """
        rotations = np.array([d.oMc1.rotation for d in self._weld_datas])[:, None]   # (2, 1, 3, 3): hand to I
        force = -data.lambda_c.reshape(2, 2, 3, 1)    # (weld, force / moment, xyz, 1), in the hand frames
        return (rotations @ force).reshape(2, 6)


def distance_and_angle(placement):
    """Length of the translation (m) and angle of the rotation (rad) of a pin.SE3, accurate near zero."""
    x, y, z, qx, qy, qz, qw = pin.SE3ToXYZQUAT(placement).tolist()
    return math.sqrt(x * x + y * y + z * z), 2.0 * math.atan2(math.sqrt(qx * qx + qy * qy + qz * qz), abs(qw))


def mass_weighted_correction(model, data, q, jacobian, error):
    """The smallest M-norm dx with J dx = error: dx = M^-1 J^T (J M^-1 J^T)^+ error.

    The pseudo-inverse (least squares) keeps it exact when welds are
    redundant (the planar special case): `error` is then in the range of J.
    As a velocity change it is the impulse of the constraint forces alone,
    which are internal: total linear and angular momentum do not change.
    """
    minv = pin.computeMinverse(model, data, q)
    minv = np.triu(minv) + np.triu(minv, 1).T   # computeMinverse fills the upper triangle only
    mjt = minv @ jacobian.T
    return mjt @ np.linalg.lstsq(jacobian @ mjt, error, rcond=1e-12)[0]


def hand_offsets(model, data, layout, q):
    """Each hand's pose in its grip frame (the weld offsets if the grasp closed now). Computes frame placements."""
    pin.framesForwardKinematics(model, data, q)
    return tuple(data.oMf[grip].actInv(data.oMf[ee]) for ee, grip in zip(layout.ee_frames, layout.grip_frames))


def relative_motion(model, data, layout, q, v):
    """Each hand against its grip frame: distance (m), angle (rad), relative speed (m/s) and rate (rad/s), (2, 4).

    The relative velocity is the hand's twist minus the object's twist taken at
    the hand's origin (the velocity of the object's material point there).
    """
    pin.forwardKinematics(model, data, q, v)
    pin.updateFramePlacements(model, data)
    rows = np.empty((2, 4))
    for i, (ee, grip) in enumerate(zip(layout.ee_frames, layout.grip_frames)):
        hand = pin.getFrameVelocity(model, data, ee, LOCAL)
        carried = data.oMf[ee].actInv(data.oMi[layout.object_joint].act(data.v[layout.object_joint]))
        relative = hand - carried
        rows[i] = distance_and_angle(data.oMf[grip].actInv(data.oMf[ee])) + (
            math.hypot(*relative.linear.tolist()), math.hypot(*relative.angular.tolist()))
    return rows


def is_redundant(jacobian):
    """Whether the weld rows (12, nv) are dependent: a robot whose joint axes are all parallel (planar) gives 10."""
    singular = np.linalg.svd(jacobian, compute_uv=False)
    return bool(singular[-1] < 1e-9 * singular[0])
