"""Zhao et al.'s coordinated control of a held object by a free-floating dual-arm robot (plain Python, no FMI).

tau = tau_p + tau_i (eq. 18): tau_p = A_c (X_d-ddot + K_v e-dot + K_p e) + B_c
(eq. 19) moves the object, tau_i = J^T P_N (F_I^d + K_i z) (eq. 20) sets the
internal force, z-dot = F_I^d - F_I with F_I the internal part of the measured
grip wrenches (eq. 14). A_c, B_c (eq. 17) come from the controller's own
nominal model (`nominal.NominalModel`) through eqs. (9)-(16) (`zhao`).

Timing (the block protocol of `components.fmu.ports`): the torque is a direct
feedthrough of the measured state and desired motion at t_k; `step` then
advances z over [t_k, t_k+1) with the wrenches measured at t_k (forward
Euler, the paper's sampled integral). The wrenches never reach the torque
within the same instant, so the controller-plant loop has no algebraic loop.

A singular configuration (condition number of J_e or J_ce above
`condition.max`) makes the torque outputs 0 and flags `singular`; the next
`step` raises `SingularConfiguration` with the time and the condition
number (an FMU reports it as fmi2Discard with that message), rather than
failing inside an output read.
"""
import math
from operator import itemgetter
from typing import NamedTuple

import numpy as np

from components.control import zhao
from components.control.nominal import NominalModel
from components.control.parameters import CoordinatedParameters
from components.errors import SingularConfiguration, require_finite
from components.interfaces import ARMS, MAX_LINKS, coordinated_state_inputs, coordinated_wrench_inputs, desired_motion

STATE = tuple(p.name for p in coordinated_state_inputs())
WRENCHES = tuple(p.name for p in coordinated_wrench_inputs())
DESIRED = tuple(p.name for p in desired_motion())
_TWIST = ("x", "y", "theta", "vx", "vy", "omega")
_INTERNAL = tuple(f"internal{a}.{c}" for a in ARMS for c in ("fx", "fy", "mz"))
_INTERNAL_CMD = tuple(f"internal_cmd{a}.{c}" for a in ARMS for c in ("fx", "fy", "mz"))
_COMMAND = ("command.ax", "command.ay", "command.alpha")
_read_state, _read_wrenches = itemgetter(*STATE), itemgetter(*WRENCHES)
_read_inputs = itemgetter(*(STATE + WRENCHES + DESIRED))
_read_object, _read_desired = itemgetter(*(f"object.{c}" for c in _TWIST)), itemgetter(*DESIRED)


class LawTerms(NamedTuple):
    """What the law needs from the measured state: eqs. (9)-(17) evaluated once per state.

    A_c : (n, m), B_c : (n,) of eq. (17), or None when singular; J : (2m, n) of eq. (12);
    P_N : (2m, 2m) of eq. (14); cond_Je, cond_grasp : condition numbers of J_e and J_ce. n joints
    (2N planar, 14 in 3D), m object coordinates (3 planar, 6 in 3D): the 3D law uses it too.
    """
    A_c: np.ndarray | None
    B_c: np.ndarray | None
    J: np.ndarray
    P_N: np.ndarray
    cond_Je: float
    cond_grasp: float

    @property
    def singular(self):
        return self.A_c is None


def law_terms(terms, cond_grasp, condition_max):
    """Compose eqs. (9)-(17) from one state's `nominal.RigidBodyTerms`; `LawTerms`.

    cond_grasp : condition number of J_ce, a constant of the grip geometry (J_ce only turns with the object).
    """
    nr = terms.J_h.shape[1]
    J_ce = zhao.grasp_matrix(terms.r)
    J_c = zhao.hand_to_object_map(terms.r)
    G = zhao.held_momentum_map(terms.P, terms.J_h, J_c)   # shared by eq. (9) and its rate
    J_e = zhao.generalized_jacobian(terms.J_h, zhao.base_velocity_map(terms.P, terms.J_h, J_c, G))
    J_e_inv, cond_Je = zhao.inverse_and_condition(J_e)
    reduced = zhao.reduced_dynamics(terms.H, terms.n, terms.J_h)
    J_ce_T_pinv, P_N = zhao.force_decomposition(J_ce)
    if max(cond_Je, cond_grasp) > condition_max:
        return LawTerms(None, None, reduced.J, P_N, cond_Je, cond_grasp)
    omega_c = terms.v[-1]
    J_c_dot = zhao.hand_to_object_map_rate(terms.r, omega_c, terms.J_h @ terms.v[:nr])
    J_e_dot_qd = zhao.generalized_jacobian_rate(terms.P, terms.P_dot_v, terms.J_h, terms.J_h_dot_v, J_c, J_c_dot, G)
    b_chain = zhao.grasp_matrix_rate(terms.r, omega_c) - J_e_dot_qd
    A_c, B_c = zhao.combined_dynamics(reduced, J_e_inv, J_ce, J_ce_T_pinv, zhao.ObjectDynamics(terms.M_c, terms.C_c),
                                      b_chain)
    return LawTerms(A_c, B_c, reduced.J, P_N, cond_Je, cond_grasp)


def grasp_condition(target):
    """Condition number of J_ce for the grip points of `target` (parameters.TargetObject), at any object attitude."""
    r = np.array([g[:2] for g in target.grips])
    return zhao.inverse_and_condition(zhao.grasp_matrix(r))[1]


class CoordinatedControl:
    """The coordinated controller block: state z (6,), the internal-force integral of eq. (20)."""

    def __init__(self, params):
        self.params = params
        self.nominal = NominalModel(params.robot, params.object)
        self.n_links = self.nominal.layout.n_links
        self.z = params.z0
        self.F_I_d = np.array(params.F_I_d)
        self.cond_grasp = grasp_condition(params.object)
        self._cached, self._sampled = (None, None), (None, None)
        n = self.n_links
        self._torque_names = tuple(f"arm{a}.tau{k}" for a in ARMS for k in range(1, n + 1))
        self._unused = {f"arm{a}.tau{k}": 0.0 for a in ARMS for k in range(n + 1, MAX_LINKS + 1)}
        self._output_names = self._torque_names + _INTERNAL + _INTERNAL_CMD + _COMMAND
        joints = [f"arm{a}.{{}}{k}" for a in ARMS for k in range(1, n + 1)]   # in the nominal model's order
        self._read_q = itemgetter("base.x", "base.y", "base.theta", *(j.format("q") for j in joints),
                                  "object.x", "object.y", "object.theta")
        self._read_v = itemgetter("base.vx", "base.vy", "base.omega", *(j.format("qd") for j in joints),
                                  "object.vx", "object.vy", "object.omega")

    @classmethod
    def from_parameters(cls, signals):
        return cls(CoordinatedParameters.from_signals(signals))

    # ------------------------------------------------------------------ evaluation
    def state(self, signals):
        """Generalized coordinates and velocities (q, v) of the nominal model from the measured plant outputs."""
        return np.array(self._read_q(signals)), np.array(self._read_v(signals))

    def law(self, signals):
        """`LawTerms` at the measured state, evaluated once per distinct state."""
        key = _read_state(signals)
        if self._cached[0] != key:
            self._cached = (key, law_terms(self.nominal.terms(*self.state(signals)), self.cond_grasp,
                                                self.params.condition_max))
        return self._cached[1]

    def closed_chain_velocity(self, q, X_c_dot):
        """Generalized velocity of the nominal model moving the object at X_c_dot with zero total momentum.

        q : (nr + 3,) configuration on the closed chain; X_c_dot : (3,). Joint rates from
        eq. (15), q-dot = J_e^-1 J_ce X_c-dot, base twist from eq. (9), V_0 = J_s q-dot.
        Returns v : (nr + 3,) (e.g. a consistent initial state for a plant).
        """
        terms = self.nominal.terms(q, np.zeros_like(q))
        J_c = zhao.hand_to_object_map(terms.r)
        J_s = zhao.base_velocity_map(terms.P, terms.J_h, J_c)
        J_e_inv, _ = zhao.inverse_and_condition(zhao.generalized_jacobian(terms.J_h, J_s))
        q_dot = J_e_inv @ zhao.grasp_matrix(terms.r) @ X_c_dot
        return np.concatenate((J_s @ q_dot, q_dot, X_c_dot))

    def commanded_acceleration(self, signals):
        """Servo acceleration of eq. (19) from the desired motion and the measured object motion, (3,)."""
        m = np.array(_read_object(signals) + _read_desired(signals))   # X, V, X_d, V_d, A_d: one array, then views
        return zhao.servo_acceleration(m[6:9], m[9:12], m[12:15], m[0:3], m[3:6], (self.params.gains.kp, self.params.gains.kv))

    def _sample(self, signals):
        """(law, X_c-ddot_cmd, tau_p, F_I): what the outputs take from the inputs alone, once per distinct input.

        The adapter asks for the outputs when an input changed, then `step` asks again after z moved:
        only the internal-force terms depend on z. tau_p is None when singular.
        """
        key = _read_inputs(signals)
        if self._sampled[0] != key:
            law = self.law(signals)
            acceleration = self.commanded_acceleration(signals)
            tau_p = None if law.singular else zhao.position_torque(law.A_c, law.B_c, acceleration)
            F_I = law.P_N @ np.array(_read_wrenches(signals))   # internal part of the measured wrenches, eq. (14)
            self._sampled = (key, (law, acceleration, tau_p, F_I))
        return self._sampled[1]

    # ------------------------------------------------------------------ block protocol
    def outputs(self, signals):
        law, acceleration, tau_p, F_I = self._sample(signals)
        ki = self.params.gains.ki
        F_cmd = law.P_N @ (self.F_I_d + ki * self.z)
        if law.singular:
            tau = np.zeros(2 * self.n_links)
        else:   # tau = tau_p + tau_i, eq. (18)
            tau = tau_p + zhao.internal_force_torque(law.J, law.P_N, self.F_I_d, ki, self.z)
        out = dict(self._unused)
        out.update(zip(self._output_names, np.concatenate((tau, F_I, F_cmd, acceleration)).tolist()))
        out["condition.Je"], out["condition.grasp"], out["singular"] = law.cond_Je, law.cond_grasp, law.singular
        return out

    def step(self, signals, t, dt):
        if not math.isfinite(sum(_read_inputs(signals))):
            require_finite(signals, STATE + WRENCHES + DESIRED)   # names the first culprit (a sum of finite
            # values may overflow: then none is named and the step goes on)
        law = self._sample(signals)[0]
        if law.singular:
            raise SingularConfiguration(
                f"condition number of J_e {law.cond_Je:.3g}, of J_ce {law.cond_grasp:.3g}, above condition.max = "
                f"{self.params.condition_max:g} at t = {t:.9g} s: the arms are at a singular configuration of the "
                "closed chain")
        self.z = self.z + dt * zhao.internal_force_error(self.F_I_d, law.P_N, np.array(_read_wrenches(signals)))
        return self.outputs(signals)

    def get_state(self):
        return {"z": self.z.tolist()}

    def set_state(self, state):
        self.z = np.array(state["z"], dtype=float)

