"""The plant block: free-flying dual-arm robot and object, free or grasped (plain Python, no FMI).

State: generalized coordinates x = (q, v) of `model.Layout`, the grasp (a
`closure.Closure` with the weld offsets, or None) and the integrator's next
step size. Inputs are held over each communication step; the ODE is
integrated with scipy's embedded Runge-Kutta methods inside the step. The
integrator restarts at every communication point because the inputs jump
there; the step size it last proposed is kept as part of the state, so that a
restored state continues bit for bit.
"""
import math
import weakref
from functools import partial
from operator import itemgetter

import numpy as np
import pinocchio as pin
from scipy.integrate import ode
from scipy.optimize import least_squares

from components.dynamics.closure import Closure, hand_poses_in_grips, mass_weighted_correction
from components.dynamics.model import build_model, pack_configuration
from components.dynamics.outputs import plant_outputs
from components.dynamics.parameters import PlantParameters
from components.errors import InconsistentStateError, IntegrationError, require_finite
from components.interfaces import ARMS, plant_inputs

MAX_INTERNAL_STEPS = 100_000   # per communication step; more means the ODE is too stiff for an explicit method
ACTUATION = tuple(p.name for p in plant_inputs() if p.kind == "Real")


class _WeakRhs:
    """The plant's right-hand side for scipy's `ode`, holding the plant weakly (see `DualArmPlantModel._solver`)."""

    __slots__ = ("plant",)

    def __init__(self, plant):
        self.plant = weakref.ref(plant)

    def __call__(self, t, x):
        return self.plant()._rhs(t, x)


class DualArmPlantModel:
    """Rigid-body dynamics of the robot and its object on Pinocchio; implements the block protocol."""

    def __init__(self, params):
        self.params = params
        self.model, self.layout = build_model(params.robot, params.object)
        self.data = self.model.createData()
        self.nv = self.model.nv
        self.closure = None
        self._nominal = None
        self._ode, self._ode_dt, self._tau, self._body_force, self._t_rhs = None, None, None, None, None
        self._accelerate = None
        self._xdot = np.empty(2 * self.nv)
        self._read_actuation = itemgetter(*ACTUATION)
        self._torque_names = tuple(tuple(f"arm{a}.tau{k}" for k in range(1, self.layout.n_links + 1)) for a in ARMS)
        self._read_forces = itemgetter("base.fx", "base.fy", "base.tau", *(n for names in self._torque_names for n in names))
        self.x = np.concatenate(self._initial_state())

    @classmethod
    def from_parameters(cls, signals):
        return cls(PlantParameters.from_signals(signals))

    @property
    def grasped(self):
        return self.closure is not None

    # ------------------------------------------------------------------ initial state
    def _initial_state(self):
        init, lay = self.params.initial, self.layout
        q = pack_configuration(lay, init.base[:3], init.q, init.object[:3])
        v = pack_configuration(lay, init.base[3:], init.qd, init.object[3:])
        if init.grasped:
            if init.solve_ik:
                q = self._solve_closure_ik(q)
            self._check_initial_closure(q)
            self._weld(q)
            q, v = self.closure.project(self.data, q, v)
        return q, v

    def _solve_closure_ik(self, q):
        """Joint angles of each arm that put its hand on its grip frame; base and object stay as given."""
        q = q.copy()
        exact = self._unwelded()
        for i, arm in enumerate(self.layout.arms):
            def residual(q_arm, arm=arm, i=i):
                q[arm] = q_arm
                pin.framesForwardKinematics(self.model, self.data, q)
                return exact.hand_errors(self.data, q)[i]
            q[arm] = least_squares(residual, q[arm], xtol=1e-15, ftol=1e-15, gtol=1e-15).x
        return q

    def _check_initial_closure(self, q):
        pin.framesForwardKinematics(self.model, self.data, q)
        errors = np.array(hand_poses_in_grips(self.data, self.layout, q, self.params.object.grips))
        tol = self.params.capture
        for a, (dx, dy, dth) in zip(ARMS, errors):
            distance = float(np.hypot(dx, dy))
            if distance > tol.position or abs(dth) > tol.angle:
                raise InconsistentStateError(
                    f"grasped0 is true but end-effector {a} is {distance:.3g} m and {dth:.3g} rad from grip point {a} "
                    f"(capture.position = {tol.position:g} m, capture.angle = {tol.angle:g} rad): change base.*0, "
                    f"arm{a}.q*_0 or object.*0, set solve_ik0 = true, or set grasped0 = false")

    # ------------------------------------------------------------------ grasp events
    def _weld(self, q):
        """Close both hands where they are: each weld offset is the hand's pose in its grip frame."""
        pin.framesForwardKinematics(self.model, self.data, q)
        grips = self.params.object.grips
        self.closure = Closure(self.model, self.layout, grips, hand_poses_in_grips(self.data, self.layout, q, grips))

    def _unwelded(self):
        """The closure with zero offsets (hands exactly on the grip frames), built once: it measures the capture."""
        if self._nominal is None:
            self._nominal = Closure(self.model, self.layout, self.params.object.grips)
        return self._nominal

    def within_capture(self, q, v):
        """True when both hands are within the capture tolerances of their grip frames."""
        nominal = self._unwelded()
        pin.computeJointJacobians(self.model, self.data, q)
        pin.updateFramePlacements(self.model, self.data)
        errors = nominal.hand_errors(self.data, q)
        rates = (nominal.jacobian(self.data, q) @ v).reshape(2, 3)
        tol = self.params.capture
        return bool(np.all(np.hypot(errors[:, 0], errors[:, 1]) <= tol.position) and np.all(np.abs(errors[:, 2]) <= tol.angle)
                    and np.all(np.hypot(rates[:, 0], rates[:, 1]) <= tol.speed) and np.all(np.abs(rates[:, 2]) <= tol.rate))

    def _update_grasp(self, want_grasp):
        q, v = self.x[:self.nv], self.x[self.nv:]
        if self.grasped and not want_grasp:
            self.closure = None
        elif want_grasp and not self.grasped and self.within_capture(q, v):
            self._weld(q)   # plastic impact: the constraint impulse zeroes the relative hand velocities
            pin.computeJointJacobians(self.model, self.data, q)
            pin.updateFramePlacements(self.model, self.data)
            jacobian = self.closure.jacobian(self.data, q)
            self.x[self.nv:] = v + mass_weighted_correction(self.model, self.data, q, jacobian, jacobian @ v)

    # ------------------------------------------------------------------ dynamics
    def generalized_forces(self, signals, theta=None):
        """Joint torques, and the base force (body frame) and torque, as generalized forces.

        The base force is given in the base's body frame, so it turns with the base: its components in I
        depend on the attitude `theta` (default: the current one) and are recomputed at every evaluation.
        """
        theta = self.x[2] if theta is None else theta
        c, s = np.cos(theta), np.sin(theta)
        fx, fy, torque, *joints = self._read_forces(signals)
        # the object's coordinates (last 3) are not actuated
        return np.array([c * fx - s * fy, s * fx + c * fy, torque, *joints, 0.0, 0.0, 0.0])

    def acceleration(self, q, v, tau):
        """Generalized acceleration: constrained dynamics when grasped, ABA otherwise."""
        if self.closure is not None:
            return self.closure.acceleration(self.data, q, v, tau)
        return pin.aba(self.model, self.data, q, v, tau)

    def _dynamics(self):
        """`acceleration` for the grasp of this step, as one function (q, v, tau) -> a.

        Chosen once per step, not at each of the 13 evaluations: each Python call layer costs about 0.3 us.
        """
        if self.closure is not None:
            return partial(self.closure.acceleration, self.data)
        return partial(pin.aba, self.model, self.data)

    def _rhs(self, t, x):
        """dx/dt = (v, a(q, v, tau)) with the held inputs of `_integrate`; notes the time of the evaluation.

        Writes into one buffer (scipy copies the returned values): a new array per evaluation costs more
        than the copy. The time is kept so that `_integrate` knows whether the last evaluation was the end
        of the step.
        """
        nv, tau, out = self.nv, self._tau, self._xdot
        if self._body_force is not None:   # the body-frame base force turns with the base within the step
            fx, fy = self._body_force
            c, s = np.cos(x[2]), np.sin(x[2])
            tau[0], tau[1] = c * fx - s * fy, s * fx + c * fy
        out[:nv] = x[nv:]
        out[nv:] = self._accelerate(x[:nv], x[nv:], tau)
        self._t_rhs = t
        return out

    def _solver(self, dt):
        """scipy's ode on `_rhs`, made once per step size: building it costs 6 us, resetting it 2 us.

        First try the whole communication step: the code's own estimate starts tiny when the state is at
        rest (86 evaluations instead of 13 for a resting robot), and a rejected try costs one step.
        `set_initial_value` resets the integrator completely (work arrays, step size): a reused solver
        gives the same numbers as a new one. The solver holds the plant only weakly (`_WeakRhs`): scipy
        1.17's `ode` never releases some references it takes at each integration (64 bytes per integrate,
        measured), and a strong reference to the plant there kept every plant ever built alive (355 kB each).
        """
        if self._ode is None or self._ode_dt != dt:
            cfg = self.params.integrator
            self._ode = ode(_WeakRhs(self)).set_integrator(cfg.method.lower(), rtol=cfg.rtol, atol=cfg.atol,
                                                      nsteps=MAX_INTERNAL_STEPS, first_step=dt)
            self._ode_dt = dt
        return self._ode

    def _integrate(self, signals, t, dt, tau=None):
        """The state at t + dt, and the acceleration there if the integrator's last evaluation was at t + dt.

        DOP853 and DOPRI5 evaluate f at the end point of every step they take (their last stage; "first
        same as last"), so the acceleration at the end of the communication step, with the inputs held,
        is already computed: the outputs need it and the grip wrenches the same evaluation leaves in
        `data`. Returns (x, acceleration or None).
        """
        self._tau = self.generalized_forces(signals) if tau is None else tau.copy()
        fx, fy = signals["base.fx"], signals["base.fy"]
        self._body_force = (fx, fy) if (fx != 0.0 or fy != 0.0) else None
        self._accelerate = self._dynamics()
        solver = self._solver(dt)
        solver.set_initial_value(self.x, t)
        self._t_rhs = None
        x = solver.integrate(t + dt)
        if not solver.successful():
            cfg = self.params.integrator
            raise IntegrationError(f"{cfg.method} failed between t = {t:.9g} s and {t + dt:.9g} s "
                                   f"(return code {solver.get_return_code()}); reduce the communication step "
                                   f"or loosen integrator.rtol / integrator.atol")
        # The last evaluation is at t + dt only in the step that reaches t + dt and is accepted (a rejected
        # try is followed by more evaluations before it); the rates compared are the state's own, at no cost.
        at_end = self._t_rhs == t + dt and self._xdot[:self.nv].tolist() == x[self.nv:].tolist()
        return x, (self._xdot[self.nv:].copy() if at_end else None)

    # ------------------------------------------------------------------ block protocol
    def step(self, signals, t, dt):
        if not math.isfinite(sum(self._read_actuation(signals))):
            require_finite(signals, ACTUATION)   # names the first culprit (a sum of finite values may overflow:
            # then none is named and the step goes on)
        self._update_grasp(bool(signals["grasp"]))
        x, acceleration = self._integrate(signals, t, dt)
        if self.closure is None:
            self.x = x
            return plant_outputs(self, None, (acceleration, None)) if acceleration is not None else self.outputs(signals)
        q, v = x[:self.nv], x[self.nv:]
        q_p, v_p, residual = self.closure.project_state(self.data, q, v)
        if q_p is not q or v_p is not v:   # corrected: the dynamics at the end are no longer the ones computed
            self.x = np.concatenate((q_p, v_p))
            return self.outputs(signals)
        self.x = x
        if acceleration is None:
            return self.outputs(signals)
        # the integrator's last constraintDynamics call was at this state: lambda_c in data is this state's
        return plant_outputs(self, None, (acceleration, self.closure.wrenches(self.data)), kinematics_done=True,
                             residual=residual)

    def outputs(self, signals):
        return plant_outputs(self, self.generalized_forces(signals))

    def get_state(self):
        return {"x": self.x.tolist(),
                "offsets": None if self.closure is None else [list(o) for o in self.closure.offsets]}

    def set_state(self, state):
        self.x = np.array(state["x"], dtype=float)
        offsets = state["offsets"]
        self.closure = None if offsets is None else Closure(self.model, self.layout, self.params.object.grips, offsets)
