"""Zhao et al.'s coordinated control of a held object by a free-floating dual-arm robot, in 3D (plain Python, no FMI).

tau = tau_p + tau_i (eq. 18): tau_p = A_c X_c-ddot_cmd + B_c (eq. 19) moves the object,
tau_i = J^T P_N (F_I^d + K_i z) (eq. 20) sets the internal wrench, z-dot = F_I^d - P_N F
with F the 12 measured grip wrenches (eq. 14). A_c, B_c (eq. 17) come from the
controller's own model (`nominal.NominalModel3D`) through eqs. (9)-(16) (`zhao3d`);
the commanded object acceleration is the servo law of eq. (19) with an attitude error on
SO(3) (`zhao3d.servo_acceleration`).

With 7-joint arms J_e is 12 x 14: the law uses its pseudo-inverse (eq. 16), i.e. the
joint acceleration of least norm that moves the object as commanded; the arms' self-
motion (the 2-dimensional null space of J_e) gets no acceleration from the law. The law
is still exact: with tau as above, q-ddot = J_e^+ (J_ce X_c-ddot + J_ce-dot X_c-dot - J_e-dot
q-dot), X_c-ddot = the command and F = (J_ce^T)^+ (M_c X_c-ddot + C_c) + P_N (F_I^d + K_i z)
solve eqs. (12), (13) and (16) together, whose solution is unique while J_e has full row rank.

Timing, singularities and errors as in the plane (`components.control.coordinated`):
the torque is a direct feedthrough of the measured state and desired motion at t_k,
`step` advances z over [t_k, t_k+1) with the wrenches at t_k; a condition number of
J_e or J_ce above `condition.max` makes the torques 0 and flags `singular`, and the
next `step` raises `SingularConfiguration` naming the condition number.
"""
from dataclasses import dataclass
from operator import itemgetter

import numpy as np
import pinocchio as pin

from components.control import zhao
from components.control.coordinated import LawTerms
from components.control3d import zhao3d
from components.control3d.nominal import NominalModel3D
from components.control3d.parameters import Coordinated3DParameters
from components.errors import InputError, SingularConfiguration, require_finite
from components.interfaces import (ACCELERATION_3D, ARMS, MAX_JOINTS_3D, POSE_3D, TWIST_3D, WRENCH_3D,
                                   coordinated3d_state_inputs, coordinated3d_wrench_inputs, desired_motion_3d)

STATE = tuple(p.name for p in coordinated3d_state_inputs())
WRENCHES = tuple(p.name for p in coordinated3d_wrench_inputs())
DESIRED = tuple(p.name for p in desired_motion_3d())
_INTERNAL = tuple(f"internal{a}.{c}" for a in ARMS for c in WRENCH_3D)
_INTERNAL_CMD = tuple(f"internal_cmd{a}.{c}" for a in ARMS for c in WRENCH_3D)
_COMMAND = tuple(f"command.{c}" for c in ACCELERATION_3D)
_read_state, _read_wrenches, _read_desired = itemgetter(*STATE), itemgetter(*WRENCHES), itemgetter(*DESIRED)
_read_inputs = itemgetter(*(STATE + WRENCHES + DESIRED))
_BODY = {body: itemgetter(*(f"{body}.{c}" for c in POSE_3D + TWIST_3D)) for body in ("base", "object")}


@dataclass(frozen=True)
class Sample:
    """What one set of inputs gives, whatever the integral state z: the law's terms, the commanded object
    acceleration (6,), the position torque tau_p (n,) of eq. (19) and the internal part P_N F (12,) of the measured
    wrenches F (12,)."""
    law: LawTerms
    acceleration: np.ndarray
    tau_p: np.ndarray
    F_I: np.ndarray
    F: np.ndarray


@dataclass(frozen=True)
class HeldObject:
    """The measured object: centroid p_c (3,) and attitude R (3, 3) in I, twist V = (v, omega) (6,) in I."""
    p_c: np.ndarray
    R: np.ndarray
    V: np.ndarray


QUATERNION_TOLERANCE = 1e-6   # the contract's quaternions are unit (the plant's to 1e-14); far off means miswired


def unit_quaternion(quat_wxyz, prefix):
    """The quaternion inputs `prefix`.qw..qz, normalized; InputError naming them unless their norm is 1 to 1e-6."""
    norm = float(np.linalg.norm(quat_wxyz))
    if not abs(norm - 1.0) <= QUATERNION_TOLERANCE:   # also refuses a NaN
        raise InputError(f"inputs {prefix}.qw, {prefix}.qx, {prefix}.qy, {prefix}.qz are not a unit quaternion: "
                         f"norm {norm!r} (a connection missing?)")
    return np.asarray(quat_wxyz, dtype=float) / norm


def body_state(signals, body):
    """(position (3,), unit quaternion wxyz (4,), velocity (3,), angular velocity (3,)) of `body` ('base', 'object')
    from its 13 measured outputs."""
    values = np.asarray(_BODY[body](signals), dtype=float)
    return values[:3], unit_quaternion(values[3:7], body), values[7:10], values[10:13]


def law_terms(terms, held, target, cond_grasp, condition_max):
    """Compose eqs. (9)-(17) from one state's `nominal.RigidBodyTerms3D` and the held object; `LawTerms`.

    target : the controller's `spatial.model.Target` (object mass and inertia); r_i are the weld points
    (the tool points, where the plant's wrenches act) minus the object's centroid.
    """
    r, omega = terms.p_ee - held.p_c, held.V[3:]
    J_ce, J_c = zhao3d.grasp_matrix(r), zhao3d.hand_to_object_map(r)
    obj = zhao3d.ObjectDynamics3D(target.mass, target.inertia, held.R, omega)
    shift = zhao3d.momentum_shift(held.p_c)
    P_c = shift @ obj.M_c
    G = zhao3d.held_momentum_map(terms.P_r, P_c, terms.J_h, J_c)
    J_e_inv, cond_Je = zhao3d.pseudo_inverse_and_condition(zhao3d.generalized_jacobian(terms.J_h,
                                                                                         zhao3d.base_velocity_map(G)))
    reduced = zhao3d.reduced_dynamics(terms.H, terms.n, terms.J_h)
    J_ce_T_pinv, P_N = zhao3d.force_decomposition(J_ce)
    if max(cond_Je, cond_grasp) > condition_max:
        return LawTerms(None, None, reduced.J, P_N, cond_Je, cond_grasp)
    J_c_dot = zhao3d.hand_to_object_map_rate(r, omega, terms.J_h @ terms.v_r)
    drift = terms.P_r_dot_v + shift @ obj.C_c
    J_e_dot_qd = zhao3d.generalized_jacobian_rate(G, P_c, drift, terms.J_h, terms.J_h_dot_v, J_c, J_c_dot)
    b_chain = zhao3d.grasp_matrix_rate(r, omega) - J_e_dot_qd
    A_c, B_c = zhao.combined_dynamics(reduced, J_e_inv, J_ce, J_ce_T_pinv, zhao.ObjectDynamics(obj.M_c, obj.C_c),
                                      b_chain)
    return LawTerms(A_c, B_c, reduced.J, P_N, cond_Je, cond_grasp)


def grasp_condition(target):
    """Condition number of J_ce at the grip frames of `target`: a constant of the grips (J_ce only turns with the object)."""
    r = np.array([g.translation for g in target.grips])
    return zhao.inverse_and_condition(zhao3d.grasp_matrix(r))[1]


def rotation(quat_wxyz):
    """Rotation matrix (body to I) of a unit quaternion (qw, qx, qy, qz)."""
    qw, qx, qy, qz = quat_wxyz
    return pin.Quaternion(qw, qx, qy, qz).toRotationMatrix()


class CoordinatedControl3D:
    """The 3D coordinated controller block: state z (12,), the internal-force integral of eq. (20)."""

    def __init__(self, params):
        self.params = params
        self.nominal = NominalModel3D(params.urdf, params.tools, params.object, params.scales)
        lay = self.nominal.layout
        self.z = params.z0
        self.F_I_d = np.array(params.F_I_d)
        self.cond_grasp = grasp_condition(params.object)
        self._cached, self._sampled = (None, None), (None, None)
        names = [(f"arm{a}", k) for a, n in zip(ARMS, lay.n_joints) for k in range(1, n + 1)]
        self._tau_index = self.nominal.v_index - 6     # joint k of arm a in the reduced dynamics' joint order
        self._torque_names = tuple(f"{arm}.tau{k}" for arm, k in names)
        self._read_angles = itemgetter(*(f"{arm}.q{k}" for arm, k in names))
        self._read_rates = itemgetter(*(f"{arm}.qd{k}" for arm, k in names))
        self._unused = {f"arm{a}.tau{k}": 0.0 for a, n in zip(ARMS, lay.n_joints) for k in range(n + 1, MAX_JOINTS_3D + 1)}

    @classmethod
    def from_parameters(cls, signals, resources=None):
        return cls(Coordinated3DParameters.from_signals(signals, resources))

    # ------------------------------------------------------------------ evaluation
    def state(self, signals):
        """(q, v) of the controller's model from the measured plant outputs."""
        joints = (self._read_angles(signals), self._read_rates(signals))
        return self.nominal.configuration(body_state(signals, "base"), joints)

    def held_object(self, signals):
        p_c, quat, v_c, omega = body_state(signals, "object")
        return HeldObject(p_c, rotation(quat), np.concatenate((v_c, omega)))

    def law(self, signals):
        """`LawTerms` at the measured state, evaluated once per distinct state."""
        return self._law_and_object(signals)[0]

    def _law_and_object(self, signals):
        """(`LawTerms`, `HeldObject`) at the measured state, evaluated once per distinct state."""
        key = _read_state(signals)
        if self._cached[0] != key:
            held = self.held_object(signals)
            terms = self.nominal.terms(*self.state(signals))
            self._cached = (key, (law_terms(terms, held, self.params.object, self.cond_grasp, self.params.condition_max),
                                  held))
        return self._cached[1]

    def closed_chain_velocity(self, q, X_c_dot, self_motion=None):
        """Generalized velocity of the model moving the held object at X_c_dot (6,) with zero total momentum.

        q : (nq,) configuration on the closed chain. Joint rates from eq. (15), q-dot = J_e^+ J_ce X_c-dot
        plus `self_motion` (n,) projected on the null space of J_e (the arms' self-motion, which moves no
        hand); base velocity from eq. (9), V_0 = J_s q-dot. Returns v (nv,), e.g. a consistent state for a plant.
        """
        nominal = self.nominal
        terms = nominal.terms(q, np.zeros(nominal.model.nv))
        pin.forwardKinematics(nominal.model, nominal.data, q)
        placement = nominal.data.oMi[nominal.layout.object_joint]
        r = terms.p_ee - placement.translation
        obj = zhao3d.ObjectDynamics3D(self.params.object.mass, self.params.object.inertia, placement.rotation, X_c_dot[3:])
        J_c = zhao3d.hand_to_object_map(r)
        J_s = zhao3d.base_velocity_map(zhao3d.held_momentum_map(terms.P_r, zhao3d.momentum_shift(placement.translation)
                                                                 @ obj.M_c, terms.J_h, J_c))
        J_e = zhao3d.generalized_jacobian(terms.J_h, J_s)
        J_e_inv = zhao3d.pseudo_inverse_and_condition(J_e)[0]
        q_dot = J_e_inv @ zhao3d.grasp_matrix(r) @ X_c_dot
        if self_motion is not None:
            q_dot += self_motion - J_e_inv @ (J_e @ self_motion)
        v = np.zeros(nominal.model.nv)
        v[:6], v[6:nominal.nr] = J_s @ q_dot, q_dot
        v[nominal.layout.object_v] = np.concatenate((placement.rotation.T @ X_c_dot[:3], placement.rotation.T @ X_c_dot[3:]))
        return v

    def commanded_acceleration(self, signals, held=None):
        """Servo acceleration of eq. (19), (6,): position and attitude (on SO(3)) from the desired and measured motion.

        held : the measured `HeldObject`, if already read from `signals`.
        """
        held = self.held_object(signals) if held is None else held
        d = np.array(_read_desired(signals), dtype=float)
        desired = (d[:3], rotation(unit_quaternion(d[3:7], "xd")), d[7:13], d[13:19])
        gains = self.params.gains
        return zhao3d.servo_acceleration(desired, (held.p_c, held.R, held.V), (gains.kp, gains.kv))

    def sample(self, signals):
        """`Sample` of the current inputs, evaluated once per distinct set of inputs (then reused by `step`)."""
        key = _read_inputs(signals)
        if self._sampled[0] != key:
            law, held = self._law_and_object(signals)
            acceleration = self.commanded_acceleration(signals, held)
            F = np.array(_read_wrenches(signals))
            tau_p = None if law.singular else zhao.position_torque(law.A_c, law.B_c, acceleration)
            self._sampled = (key, Sample(law, acceleration, tau_p, law.P_N @ F, F))
        return self._sampled[1]

    def torque(self, sample):
        """tau = tau_p + tau_i (eq. 18), (n,) in the model's joint order; zero when singular."""
        law = sample.law
        if law.singular:
            return np.zeros(len(self._torque_names))
        return sample.tau_p + zhao.internal_force_torque(law.J, law.P_N, self.F_I_d, self.params.gains.ki, self.z)

    # ------------------------------------------------------------------ block protocol
    def outputs(self, signals):
        sample = self.sample(signals)
        law = sample.law
        F_cmd = law.P_N @ (self.F_I_d + self.params.gains.ki * self.z)
        out = dict(zip(self._torque_names, self.torque(sample)[self._tau_index].tolist()), **self._unused)
        out.update(zip(_INTERNAL, sample.F_I.tolist()))
        out.update(zip(_INTERNAL_CMD, F_cmd.tolist()))
        out.update(zip(_COMMAND, sample.acceleration.tolist()))
        out["condition.Je"], out["condition.grasp"], out["singular"] = law.cond_Je, law.cond_grasp, law.singular
        return out

    def step(self, signals, t, dt):
        if not np.isfinite(_read_inputs(signals)).all():
            require_finite(signals, STATE + WRENCHES + DESIRED)   # names the first culprit
        sample = self.sample(signals)
        law = sample.law
        if law.singular:
            raise SingularConfiguration(
                f"condition number of J_e {law.cond_Je:.3g}, of J_ce {law.cond_grasp:.3g}, above condition.max = "
                f"{self.params.condition_max:g} at t = {t:.9g} s: the arms are at a singular configuration of the "
                "closed chain")
        self.z = self.z + dt * zhao.internal_force_error(self.F_I_d, law.P_N, sample.F)
        return self.outputs(signals)

    def get_state(self):
        return {"z": self.z.tolist()}

    def set_state(self, state):
        self.z = np.array(state["z"], dtype=float)
