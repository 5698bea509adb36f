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
solution leaves the unit sphere only by the integrator's local error; the
quaternions are normalized at the end of each communication step, a
projection onto the invariant manifold that keeps the order of the method
(Hairer, Lubich and Wanner, Geometric Numerical Integration, sec. IV.4).
Within a step they are off unit by the local error (1e-13 at the default
tolerances), which perturbs the rotation matrices Pinocchio builds by as much:
below the integrator's own tolerance.
"""
import numpy as np
import pinocchio as pin
from scipy.integrate import ode

from components.errors import IntegrationError, require_finite
from components.interfaces import ARMS, plant3d_inputs
from components.spatial.closure import Closure, hand_offsets, mass_weighted_correction, relative_motion
from components.spatial.initial import check_grasp, initial_coordinates, solve_grasp_ik
from components.spatial.model import load
from components.spatial.outputs import EndEffectorSigns, plant_outputs
from components.spatial.parameters import Plant3DParameters

MAX_INTERNAL_STEPS = 100_000   # per communication step; more means the ODE is too stiff for an explicit method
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
        self._torque_names = tuple(tuple(f"arm{a}.tau{k}" for k in range(1, n + 1))
                                   for a, n in zip(ARMS, self.layout.n_joints))
        self.q, self.v = self._initial_state()
        self.signs = EndEffectorSigns.at(self)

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
    def _weld(self, q):
        """Close both hands where they are: each weld offset is the hand's pose in its grip frame."""
        offsets = hand_offsets(self.model, self.data, self.layout, q)
        self.closure = Closure(self.model, self.layout, self.params.target.grips, offsets)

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
        """Joint torques, and the base force and torque (base body frame, force at the centroid), as generalized forces.

        The base's generalized force is a wrench in its joint frame, the root
        link frame: constant while the inputs are held, however the base turns.
        """
        tau = np.zeros(self.nv)
        force = np.array([signals[n] for n in BASE_FORCE], dtype=float)
        tau[0:3] = force
        tau[3:6] = np.array([signals[n] for n in BASE_TORQUE], dtype=float) + np.cross(self.layout.base_com, force)
        for arm_v, names in zip(self.layout.arm_v, self._torque_names):
            tau[arm_v] = [signals[n] for n in names]
        return tau

    def acceleration(self, q, v, tau):
        """Generalized acceleration: constrained dynamics when grasped, ABA otherwise."""
        if self.closure is not None:
            return self.closure.acceleration(self.data, q, v, tau)
        return pin.aba(self.model, self.data, q, v, tau)

    def _integrate(self, tau, t, dt):
        model, nq = self.model, self.nq

        def rhs(_t, x):
            q, v = x[:nq], x[nq:]
            return np.concatenate((pin.tangentMapProduct(model, q, v), self.acceleration(q, v, tau)))

        cfg = self.params.integrator
        # First try the whole communication step (as in the plane): one DOP853 step of 12 stages usually suffices.
        solver = ode(rhs).set_integrator(cfg.method.lower(), rtol=cfg.rtol, atol=cfg.atol, nsteps=MAX_INTERNAL_STEPS,
                                         first_step=dt)
        solver.set_initial_value(np.concatenate((self.q, self.v)), t)
        x = solver.integrate(t + dt)
        if not solver.successful():
            raise IntegrationError(f"{cfg.method} failed between t = {t:.9g} s and {t + dt:.9g} s "
                                   f"(return code {solver.get_return_code()}); reduce the communication step "
                                   f"or loosen integrator.rtol / integrator.atol")
        return pin.normalize(model, x[:nq]), x[nq:]

    # ------------------------------------------------------------------ block protocol
    def step(self, signals, t, dt):
        require_finite(signals, ACTUATION)
        self._update_grasp(bool(signals["grasp"]))
        tau = self.generalized_forces(signals)
        q, v = self._integrate(tau, t, dt)
        if self.closure is not None:
            q, v = self.closure.project(self.data, q, v)
        self.q, self.v = q, v
        return plant_outputs(self, tau)

    def outputs(self, signals):
        return plant_outputs(self, self.generalized_forces(signals))

    def get_state(self):
        return {"q": self.q.tolist(), "v": self.v.tolist(), "signs": self.signs.get_state(),
                "offsets": None if self.closure is None else [o.homogeneous.tolist() for o in self.closure.offsets]}

    def set_state(self, state):
        self.q, self.v = np.array(state["q"], dtype=float), np.array(state["v"], dtype=float)
        self.signs.set_state(state["signs"])
        offsets = state["offsets"]
        self.closure = None if offsets is None else Closure(self.model, self.layout, self.params.target.grips,
                                                            [pin.SE3(np.array(o)) for o in offsets])
