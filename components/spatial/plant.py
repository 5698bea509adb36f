"""The 3D plant block: a free-flying dual-arm robot from a URDF and its object, free or grasped (no FMI).

State: the configuration q (Pinocchio's, with the two free-flyers' unit
quaternions), the velocity v, the grasp (a `closure.Closure` with its weld
offsets, or None) and the reference signs of the end-effector quaternions.
Inputs are held over each communication step, as in the plane
(components/dynamics/plant.py); the ODE is integrated with scipy's DOP853 (or
DOPRI5) inside the step, restarted at each communication point.

Integration on the configuration manifold: the integrator's state is (q, v)
in R^(nq + nv) with q' = T(q) v, T Pinocchio's tangent map (exact: for a free-
flyer, p' = R v_lin and quat' = quat * (0, omega) / 2). Its exact flow keeps
each quaternion's norm (quat' is orthogonal to quat), so the numerical
solution leaves the unit sphere only by the integrator's local error; at the
end of a communication step the quaternions are normalized when a norm is off
by more than `NORM_TOLERANCE`, a projection onto the invariant manifold that
keeps the order of the method (Hairer, Lubich and Wanner, Geometric Numerical
Integration, sec. IV.4). Measured on the servicer, a 10 ms step moves the norms
by one rounding unit (2e-16), so the projection is rarely needed; within a step
the rotation matrices Pinocchio builds are off by as little.

The outputs need the accelerations and weld forces at the end state with the
held inputs: when the integrator's last evaluation was at exactly that state
(DOPRI5 and DOP853 end an accepted step with it) and neither normalization nor
projection changed it, they are taken from it instead of being computed again.
"""
import weakref

import numpy as np
import pinocchio as pin
from scipy.integrate import ode

from components.errors import IntegrationError, require_finite
from components.interfaces import ARMS, plant3d_inputs
from components.spatial.closure import Closure, hand_offsets, is_redundant, mass_weighted_correction, relative_motion
from components.spatial.initial import check_grasp, initial_coordinates, solve_grasp_ik
from components.spatial.model import load
from components.spatial.outputs import EndEffectorSigns, plant_outputs
from components.spatial.parameters import Plant3DParameters

MAX_INTERNAL_STEPS = 100_000   # per communication step; more means the ODE is too stiff for an explicit method
NORM_TOLERANCE = 1e-14         # quaternions further than this from unit norm are normalized (outputs promise 1e-12)
ACTUATION = tuple(p.name for p in plant3d_inputs() if p.kind == "Real")
BASE_FORCE = tuple(f"base.f{c}" for c in "xyz")
BASE_TORQUE = tuple(f"base.t{c}" for c in "xyz")


class DualArmPlant3DModel:
    """Rigid-body dynamics of the robot (from its URDF) and its object on Pinocchio; the block protocol."""

    def __init__(self, params):
        self.params = params
        self.model, self.layout = load(params.urdf, params.tools, params.target)
        self.data = self.model.createData()
        self.nq, self.nv = self.model.nq, self.model.nv
        self.closure = None
        self._forces = _ForceMap(self.layout)
        self.q, self.v = self._initial_state()
        self.signs = EndEffectorSigns.at(self)
        self._solvers, self._tau, self._last = {}, np.zeros(self.nv), (None, None)

    @classmethod
    def from_parameters(cls, signals, resources=None):
        return cls(Plant3DParameters.from_signals(signals, resources))

    @property
    def grasped(self):
        return self.closure is not None

    def _initial_state(self):
        init = self.params.initial
        q, v = initial_coordinates(self.layout, init)
        if init.grasped:
            if init.solve_ik:
                q = solve_grasp_ik(self.model, self.data, self.layout, q)
            nominal = Closure(self.model, self.layout, self.params.target.grips)
            pin.forwardKinematics(self.model, self.data, q)
            check_grasp(nominal.errors(self.data), self.params.capture)
            self._weld(q)
            q, v = self.closure.project(self.data, q, v)
        return q, v

    # ------------------------------------------------------------------ grasp events
    def _weld(self, q, offsets=None, redundant=None):
        """Close both hands with these offsets (default: where they are, each hand's pose in its grip frame).

        redundant : whether the welds' rows are dependent (default: found from the Jacobian at q).
        """
        if offsets is None:
            offsets = hand_offsets(self.model, self.data, self.layout, q)
        if redundant is None:
            nominal = Closure(self.model, self.layout, self.params.target.grips, offsets)
            redundant = is_redundant(nominal.jacobian(self.data, q))
        self.closure = Closure(self.model, self.layout, self.params.target.grips, offsets, redundant)

    def within_capture(self, q, v):
        """True when both hands are within the capture tolerances of their grip frames (position, angle, speed, rate)."""
        tol = self.params.capture
        limits = np.array([tol.position, tol.angle, tol.speed, tol.rate])
        return bool(np.all(relative_motion(self.model, self.data, self.layout, q, v) <= limits))

    def _update_grasp(self, want_grasp):
        if self.grasped and not want_grasp:
            self.closure = None
        elif want_grasp and not self.grasped and self.within_capture(self.q, self.v):
            self._weld(self.q)   # plastic impact: the constraint impulse zeroes the relative hand twists
            jacobian = self.closure.jacobian(self.data, self.q)
            self.v = self.v - mass_weighted_correction(self.model, self.data, self.q, jacobian, jacobian @ self.v)

    # ------------------------------------------------------------------ dynamics
    def generalized_forces(self, signals):
        """Joint torques, and the base force and torque (base body frame, force at the centroid), as generalized forces."""
        return self._forces(signals)

    def acceleration(self, q, v, tau):
        """Generalized acceleration: constrained dynamics when grasped, ABA otherwise."""
        if self.closure is not None:
            return self.closure.acceleration(self.data, q, v, tau)
        return pin.aba(self.model, self.data, q, v, tau)

    def _rhs(self, _t, x):
        q, v = x[:self.nq], x[self.nq:]
        acceleration = self.acceleration(q, v, self._tau)
        self._last = (x.copy(), acceleration)   # x may be the integrator's work memory: keep a copy
        return np.concatenate((pin.tangentMapProduct(self.model, q, v), acceleration))

    def _solver(self, dt):
        """A scipy `ode` per communication step size, kept (building one costs as much as 2 aba): its
        `set_initial_value` resets it fully, so every step starts afresh and a restored state continues bit for bit.

        It holds the plant only weakly, as the planar plant's does: scipy's `ode` never releases some references
        it takes at each integration, so a strong one would keep every plant alive (components/dynamics/plant.py).
        The first try is the whole communication step (as in the plane): one DOPRI5 step usually suffices.
        """
        if dt not in self._solvers:
            if len(self._solvers) >= 8:   # a master varying its step: keep the few latest
                self._solvers.pop(next(iter(self._solvers)))
            cfg = self.params.integrator
            rhs = weakref.WeakMethod(self._rhs)
            self._solvers[dt] = ode(lambda t, x: rhs()(t, x)).set_integrator(
                cfg.method.lower(), rtol=cfg.rtol, atol=cfg.atol, nsteps=MAX_INTERNAL_STEPS, first_step=dt)
        return self._solvers[dt]

    def _integrate(self, tau, t, dt):
        """(q, v) at t + dt with the held generalized forces, and the acceleration there if the last evaluation
        was at exactly that state (then data.lambda_c holds its weld forces), else None."""
        self._tau = tau
        solver = self._solver(dt)
        solver.set_initial_value(np.concatenate((self.q, self.v)), t)
        x = solver.integrate(t + dt)
        if not solver.successful():
            cfg = self.params.integrator
            raise IntegrationError(f"{cfg.method} failed between t = {t:.9g} s and {t + dt:.9g} s "
                                   f"(return code {solver.get_return_code()}); reduce the communication step "
                                   f"or loosen integrator.rtol / integrator.atol")
        q, v = x[:self.nq], x[self.nq:]
        evaluated = self._last[1] if np.array_equal(self._last[0], x) else None
        if not pin.isNormalized(self.model, q, NORM_TOLERANCE):
            q, evaluated = pin.normalize(self.model, q), None
        return q, v, evaluated

    # ------------------------------------------------------------------ block protocol
    def step(self, signals, t, dt):
        require_finite(signals, ACTUATION)
        self._update_grasp(bool(signals["grasp"]))
        tau = self.generalized_forces(signals)
        q, v, evaluated = self._integrate(tau, t, dt)
        if self.closure is not None:
            projected = self.closure.project(self.data, q, v)
            if projected[0] is not q or projected[1] is not v:
                q, v, evaluated = projected[0], projected[1], None
        self.q, self.v = q, v
        return plant_outputs(self, tau, evaluated)

    def outputs(self, signals):
        return plant_outputs(self, self.generalized_forces(signals))

    def get_state(self):
        grasp = None if self.closure is None else {"offsets": [o.homogeneous.tolist() for o in self.closure.offsets],
                                                    "redundant": self.closure.redundant}
        return {"q": self.q.tolist(), "v": self.v.tolist(), "signs": self.signs.get_state(), "grasp": grasp}

    def set_state(self, state):
        self.q, self.v = np.array(state["q"], dtype=float), np.array(state["v"], dtype=float)
        self.signs.set_state(state["signs"])
        grasp = state["grasp"]
        self.closure = None
        if grasp is not None:
            self._weld(self.q, [pin.SE3(np.array(o)) for o in grasp["offsets"]], grasp["redundant"])


class _ForceMap:
    """Generalized forces from the input signals: joint torques, base force (at the centroid) and torque.

    The base's generalized force is a wrench in its joint frame, the root link
    frame: constant while the inputs are held, however the base turns.
    """

    def __init__(self, layout):
        arms = [(f"arm{a}.tau{k}", arm_v.start + k - 1) for a, n, arm_v in zip(ARMS, layout.n_joints, layout.arm_v)
                for k in range(1, n + 1)]
        self.names = BASE_FORCE + BASE_TORQUE + tuple(name for name, _ in arms)
        self.index = np.array([0, 1, 2, 3, 4, 5] + [i for _, i in arms])
        self.nv = layout.nv
        self.com_cross = pin.skew(layout.base_com)   # c x f as a matrix (np.cross costs 20 us per call)

    def __call__(self, signals):
        values = np.array([signals[n] for n in self.names], dtype=float)
        tau = np.zeros(self.nv)
        tau[self.index] = values
        tau[3:6] += self.com_cross @ values[:3]
        return tau
