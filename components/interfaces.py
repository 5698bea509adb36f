"""INTERFACES.md as code: every port of every FMU, with unit, meaning and start value.

An FMU adapter declares its ports from these tables, and `build.py` reads the
same tables to write units, output dependencies and `InitialUnknowns` into each
modelDescription.xml. Names, frames and units follow docs/interfaces.md.

Joint ports exist for `MAX_LINKS` joints per arm, because an FMU's variables
are fixed when it is built while the number of links N is a parameter: joints
beyond N are absent from the dynamics (their outputs stay 0, their torques are
ignored with a warning if non-zero).
"""
from dataclasses import dataclass
from math import pi

MAX_LINKS = 6
ARMS = (1, 2)


@dataclass(frozen=True)
class Port:
    """One FMI variable: name, unit, description and start value.

    kind : 'Real', 'Integer', 'Boolean' or 'String'.
    depends_on : for outputs, the inputs the output depends on directly while
        stepping (direct feedthrough); () means none. `None` for non-outputs.
    init_depends_on : for outputs, the inputs it depends on in initialization
        mode (build.py adds every parameter); defaults to `depends_on`.
    """
    name: str
    unit: str | None
    description: str
    start: object = 0.0
    kind: str = "Real"
    depends_on: tuple | None = None
    init_depends_on: tuple | None = None


def _out(name, unit, description, depends_on=(), init_depends_on=None, kind="Real", start=0.0):
    return Port(name, unit, description, start, kind, tuple(depends_on),
                None if init_depends_on is None else tuple(init_depends_on))


# ----------------------------------------------------------------------------- plant
def plant_inputs():
    ports = [Port(f"arm{a}.tau{k}", "N.m", f"joint torque of arm {a}, joint {k} (ignored beyond n_links)")
             for a in ARMS for k in range(1, MAX_LINKS + 1)]
    ports += [
        Port("base.fx", "N", "control force on the base centroid along the base body x axis (Wang's f_c); 0 = free-floating"),
        Port("base.fy", "N", "control force on the base centroid along the base body y axis"),
        Port("base.tau", "N.m", "control torque on the base (Wang's tau_c)"),
        Port("grasp", None, "true: close the grippers (engage once both end-effectors are within capture tolerance); "
             "false: release. Starts true so that a plant started grasped (grasped0) keeps its grasp", start=True, kind="Boolean"),
    ]
    return tuple(ports)


def _pose_twist(prefix, what):
    return [(f"{prefix}.x", "m", f"{what} x position in I"), (f"{prefix}.y", "m", f"{what} y position in I"),
            (f"{prefix}.theta", "rad", f"{what} attitude in I"),
            (f"{prefix}.vx", "m/s", f"{what} x velocity in I"), (f"{prefix}.vy", "m/s", f"{what} y velocity in I"),
            (f"{prefix}.omega", "rad/s", f"{what} angular rate")]


def plant_outputs():
    """Plant outputs: all are states or functions of the state and the held inputs.

    While stepping none has direct feedthrough (outputs are the values at the end
    of the step, computed with the inputs held over it: a sensor sampled before
    the actuators change). In initialization mode the wrenches and accelerations
    depend on the inputs set there, so that a user can read the constrained
    dynamics at a hand-made state and torque.
    """
    actuation = tuple(p.name for p in plant_inputs())
    rows = _pose_twist("base", "base centroid")
    for a in ARMS:
        rows += [(f"arm{a}.q{k}", "rad", f"joint angle of arm {a}, joint {k} (relative to the previous link; q1 against the base)")
                 for k in range(1, MAX_LINKS + 1)]
        rows += [(f"arm{a}.qd{k}", "rad/s", f"joint rate of arm {a}, joint {k}") for k in range(1, MAX_LINKS + 1)]
    for a in ARMS:
        rows += _pose_twist(f"ee{a}", f"end-effector {a} (tip of the last link)")
    rows += _pose_twist("object", "object centroid")
    ports = [_out(n, u, d) for n, u, d in rows]
    accel = [("object.ax", "m/s2", "object centroid x acceleration in I (held inputs)"),
             ("object.ay", "m/s2", "object centroid y acceleration in I (held inputs)"),
             ("object.alpha", "rad/s2", "object angular acceleration (held inputs)")]
    ports += [_out(n, u, d, init_depends_on=actuation) for n, u, d in accel]
    for a in ARMS:
        ports += [_out(f"wrench{a}.fx", "N", f"x force that end-effector {a} applies to the object, in I; 0 when not grasped",
                       init_depends_on=actuation),
                  _out(f"wrench{a}.fy", "N", f"y force that end-effector {a} applies to the object, in I",
                       init_depends_on=actuation),
                  _out(f"wrench{a}.mz", "N.m", f"moment that end-effector {a} applies to the object, about its grip point",
                       init_depends_on=actuation)]
    ports += [
        _out("grasped", None, "both grasps engaged (closed kinematic chain)", init_depends_on=("grasp",), kind="Boolean",
             start=False),
        _out("momentum.px", "N.s", "total linear momentum of robot and object, x, in I"),
        _out("momentum.py", "N.s", "total linear momentum of robot and object, y, in I"),
        _out("momentum.L", "N.m.s", "total angular momentum about the origin of I"),
        _out("energy.kinetic", "J", "total kinetic energy"),
        _out("constraint.residual", "m", "largest violation of the grasp constraints (angles times 1 m); 0 when not grasped"),
    ]
    return tuple(ports)


ZHAO_LINKS = ((15.0, 0.3), (10.0, 0.2), (5.0, 0.1))  # (mass kg, inertia kg m2) of links 1..3, Zhao et al. sec. 4
SPARE_LINK = (1.0, 0.02)                            # links 4..6: unused with the default n_links = 3
# Initial joint angles selecting the elbow-out IK branch for Zhao's closed chain (solved exactly at start).
ZHAO_Q0 = {1: (5 * pi / 6, -2 * pi / 3, -pi / 6), 2: (pi / 6, 2 * pi / 3, pi / 6)}


def plant_parameters():
    """Parameters; defaults reproduce the simulation of Zhao et al. (sec. 4)."""
    p = [Port("n_links", None, "number N of revolute joints per arm (1..6)", 3, "Integer"),
         Port("base.mass", "kg", "base mass m0", 100.0), Port("base.inertia", "kg.m2", "base inertia I0 about its centroid", 200.0),
         Port("base.width", "m", "base rectangle extent along the body x axis (geometry only)", 3.0),
         Port("base.height", "m", "base rectangle extent along the body y axis (geometry only)", 1.0),
         Port("base.rect.cx", "m", "rectangle centre relative to the base centroid, body x (geometry only)", 0.0),
         Port("base.rect.cy", "m", "rectangle centre relative to the base centroid, body y (geometry only)", 0.0)]
    for a, x in zip(ARMS, (-1.5, 1.5)):
        p += [Port(f"base.mount{a}.x", "m", f"shoulder of arm {a}, body x from the base centroid", x),
              Port(f"base.mount{a}.y", "m", f"shoulder of arm {a}, body y from the base centroid", 0.0)]
    for a in ARMS:
        for k in range(1, MAX_LINKS + 1):
            mass, inertia = ZHAO_LINKS[k - 1] if k <= 3 else SPARE_LINK
            length = 1.0 if k <= 3 else 0.5
            p += [Port(f"arm{a}.link{k}.length", "m", f"length of link {k} of arm {a} (joint to next joint)", length),
                  Port(f"arm{a}.link{k}.mass", "kg", f"mass of link {k} of arm {a}", mass),
                  Port(f"arm{a}.link{k}.com", "m", f"distance from joint {k} to the centroid of link {k}, along the link", length / 2),
                  Port(f"arm{a}.link{k}.inertia", "kg.m2", f"inertia of link {k} of arm {a} about its centroid", inertia)]
    p += [Port("object.mass", "kg", "object mass m_c", 10.0),
          Port("object.inertia", "kg.m2", "object inertia I_c about its centroid", 15.0),
          Port("object.outline", None, "convex outline in the object frame: 'x1,y1;x2,y2;...' (m)",
               "-0.5,-0.1;0.5,-0.1;0.5,0.1;-0.5,0.1", "String")]
    for a, (x, th) in zip(ARMS, ((-0.5, 0.0), (0.5, pi))):
        p += [Port(f"object.grip{a}.x", "m", f"grip point {a}, object frame x", x),
              Port(f"object.grip{a}.y", "m", f"grip point {a}, object frame y", 0.0),
              Port(f"object.grip{a}.theta", "rad", f"attitude of end-effector {a} when gripping, in the object frame", th)]
    p += [Port("object.approach", "rad", "direction of approach for gripping (Wang's n_O), angle in the object frame", pi / 2),
          Port("capture.position", "m", "capture tolerance on each end-effector's distance to its grip point", 0.01),
          Port("capture.angle", "rad", "capture tolerance on each end-effector's attitude error", 0.02),
          Port("capture.speed", "m/s", "capture tolerance on each end-effector's speed relative to its grip point", 0.05),
          Port("capture.rate", "rad/s", "capture tolerance on each end-effector's angular rate relative to the object", 0.05)]
    p += initial_state_parameters()
    p += [Port("integrator.method", None, "integrator (scipy.integrate.ode, Hairer's codes): 'DOP853' or 'DOPRI5'", "DOP853", "String"),
          Port("integrator.rtol", None, "relative tolerance of the integrator", 1e-10),
          Port("integrator.atol", None, "absolute tolerance of the integrator (SI units of each state)", 1e-12)]
    return tuple(p)


def initial_state_parameters():
    p = []
    for n, u, d, v in (("base.x0", "m", "initial base x", 1.5), ("base.y0", "m", "initial base y", 0.0),
                       ("base.theta0", "rad", "initial base attitude", 0.0)):
        p.append(Port(n, u, d, v))
    p += [Port("base.vx0", "m/s", "initial base x velocity in I"), Port("base.vy0", "m/s", "initial base y velocity in I"),
          Port("base.omega0", "rad/s", "initial base angular rate")]
    for a in ARMS:
        for k in range(1, MAX_LINKS + 1):
            q0 = ZHAO_Q0[a][k - 1] if k <= 3 else 0.0
            p += [Port(f"arm{a}.q{k}_0", "rad", f"initial angle of arm {a}, joint {k} (IK initial guess when solve_ik0)", q0),
                  Port(f"arm{a}.qd{k}_0", "rad/s", f"initial rate of arm {a}, joint {k}")]
    p += [Port("object.x0", "m", "initial object x", 1.5), Port("object.y0", "m", "initial object y", 1.0),
          Port("object.theta0", "rad", "initial object attitude", 0.0),
          Port("object.vx0", "m/s", "initial object x velocity in I"), Port("object.vy0", "m/s", "initial object y velocity in I"),
          Port("object.omega0", "rad/s", "initial object angular rate"),
          Port("grasped0", None, "start with the grasp engaged (closed chain); the state must satisfy it within capture tolerance",
               True, "Boolean"),
          Port("solve_ik0", None, "with grasped0: find the joint angles by inverse kinematics (q_0 pick the branch) "
               "and make the velocities consistent, keeping the base and object as given", True, "Boolean")]
    return p


# ----------------------------------------------------------------------------- desired motion
def desired_motion():
    """Desired object motion `xd.*` (from a trajectory FMU or the supervisor)."""
    return (Port("xd.x", "m", "desired object x in I"), Port("xd.y", "m", "desired object y in I"),
            Port("xd.theta", "rad", "desired object attitude"),
            Port("xd.vx", "m/s", "desired object x velocity"), Port("xd.vy", "m/s", "desired object y velocity"),
            Port("xd.omega", "rad/s", "desired object angular rate"),
            Port("xd.ax", "m/s2", "desired object x acceleration"), Port("xd.ay", "m/s2", "desired object y acceleration"),
            Port("xd.alpha", "rad/s2", "desired object angular acceleration"))


def as_outputs(ports, depends_on=()):
    """The same ports as outputs with the given direct feedthrough."""
    return tuple(Port(p.name, p.unit, p.description, p.start, p.kind, tuple(depends_on), None) for p in ports)


def as_inputs(ports):
    return tuple(Port(p.name, p.unit, p.description, p.start, p.kind) for p in ports)


def plant_port(name):
    """The plant's port of that name (controllers read plant outputs under the same names)."""
    for p in plant_outputs() + plant_inputs():
        if p.name == name:
            return p
    raise KeyError(name)


# ----------------------------------------------------------------------------- coordinated controller (Zhao et al.)
def coordinated_state_inputs():
    """Plant outputs the control law reads as the system's state (under the plant's names)."""
    twist = ("x", "y", "theta", "vx", "vy", "omega")
    names = [f"base.{c}" for c in twist]
    names += [f"arm{a}.{v}{k}" for a in ARMS for v in ("q", "qd") for k in range(1, MAX_LINKS + 1)]
    names += [f"object.{c}" for c in twist]
    return tuple(as_inputs(plant_port(n) for n in names))


def coordinated_wrench_inputs():
    """Measured grip wrenches (plant outputs `wrench{1,2}.*`): they feed only the internal-force integral."""
    return tuple(as_inputs(plant_port(f"wrench{a}.{c}") for a in ARMS for c in ("fx", "fy", "mz")))


def coordinated_inputs():
    return coordinated_state_inputs() + coordinated_wrench_inputs() + as_inputs(desired_motion())


_POSE = ("base.x", "base.y", "base.theta", "object.x", "object.y", "object.theta")


def coordinated_outputs():
    """Joint torques (direct feedthrough of the state and desired motion, not of the wrenches) and diagnostics."""
    state = tuple(p.name for p in coordinated_state_inputs())
    desired = tuple(p.name for p in desired_motion())
    poses = _POSE + tuple(f"arm{a}.q{k}" for a in ARMS for k in range(1, MAX_LINKS + 1))
    wrench = tuple(p.name for p in coordinated_wrench_inputs())
    ports = [_out(f"arm{a}.tau{k}", "N.m", f"joint torque of arm {a}, joint {k}: tau_p + tau_i of Zhao et al. (18)"
                  " (0 beyond n_links)", state + desired) for a in ARMS for k in range(1, MAX_LINKS + 1)]
    for a in ARMS:
        for c, unit in (("fx", "N"), ("fy", "N"), ("mz", "N.m")):
            ports.append(_out(f"internal{a}.{c}", unit, f"internal (null-space, eq. 14) part of the measured wrench of "
                              f"end-effector {a}, {c}", wrench + ("object.theta",)))
            ports.append(_out(f"internal_cmd{a}.{c}", unit, f"commanded internal force of end-effector {a}, {c}: "
                              "null-space projection of F_I^d + Ki z (eq. 20)", ("object.theta",)))
    ports += [_out(f"command.{c}", u, f"commanded object {what} (servo acceleration of eq. 19)",
                   ("object.x", "object.y", "object.theta", "object.vx", "object.vy", "object.omega") + desired)
              for c, u, what in (("ax", "m/s2", "x acceleration"), ("ay", "m/s2", "y acceleration"),
                                 ("alpha", "rad/s2", "angular acceleration"))]
    ports += [_out("condition.Je", None, "condition number of the generalized Jacobian J_e (eq. 11)", poses),
              _out("condition.grasp", None, "condition number of the grasp matrix J_ce (eq. 15); a constant of the grips"),
              _out("singular", None, "condition number above condition.max: torques are 0 and the next step fails",
                   poses, kind="Boolean", start=False)]
    return tuple(ports)


NOMINAL_MODEL_PREFIXES = ("n_links", "base.mass", "base.inertia", "base.mount", "arm", "object.mass", "object.inertia",
                          "object.grip")


def coordinated_model_parameters():
    """The controller's own nominal model: the plant's physical parameters, same names and defaults (Zhao et al.)."""
    return tuple(p for p in plant_parameters() if p.name.startswith(NOMINAL_MODEL_PREFIXES) and not p.name.endswith("_0"))


def coordinated_parameters():
    """Nominal model, gains, desired and initial internal force, singularity limit; defaults = Zhao et al. sec. 4."""
    p = list(coordinated_model_parameters())
    p += [Port("gain.kp", None, "position gain Kp, 1/s2 (Kp E3 of eq. 19)", 100.0),
          Port("gain.kv", "1/s", "velocity gain Kv (Kv E3 of eq. 19)", 6.7),
          Port("gain.ki", "1/s", "internal-force integral gain Ki (Ki E of eq. 20)", 1.2)]
    for a, fx0 in zip(ARMS, (5.0, -5.0)):
        for c, unit in (("fx", "N"), ("fy", "N"), ("mz", "N.m")):
            p.append(Port(f"internal.desired{a}.{c}", unit, f"desired internal force F_I^d of end-effector {a}, {c} "
                          "(projected on the null space of J_ce^T)", 0.0))
            p.append(Port(f"internal.initial{a}.{c}", unit, f"initial commanded internal force F_I(0) of end-effector {a}, "
                          f"{c}: sets z(0) = (F_I(0) - F_I^d) / Ki", fx0 if c == "fx" else 0.0))
    p.append(Port("condition.max", None, "largest condition number of J_e and J_ce accepted before the step fails "
                  "with SingularConfiguration", 1e4))
    return tuple(p)


# ----------------------------------------------------------------------------- object trajectory
TRAJECTORY_AXES = (("x", "m", 1.5, 0.2), ("y", "m", 1.0, 0.2), ("theta", "rad", 0.0, 0.05))


def trajectory_parameters():
    """X_d(t) = centre + amplitude cos(frequency t + phase) per axis; defaults = Zhao et al. sec. 4."""
    p = []
    for axis, unit, centre, amplitude in TRAJECTORY_AXES:
        p += [Port(f"{axis}.centre", unit, f"centre of the desired object {axis}", centre),
              Port(f"{axis}.amplitude", unit, f"amplitude of the desired object {axis}", amplitude),
              Port(f"{axis}.frequency", "rad/s", f"angular frequency of the desired object {axis}", 2.0),
              Port(f"{axis}.phase", "rad", f"phase of the desired object {axis} at t = 0", 0.0)]
    return tuple(p)


def trajectory_outputs():
    """`xd.*` at the FMU's current time: a function of time only (no inputs, no feedthrough)."""
    return as_outputs(desired_motion())


# ----------------------------------------------------------------------------- Wang: maneuver controller, supervisor
# Wang gives no numbers for his robot. This one is a plausible small free flyer (our choice): a 2 m x 1 m,
# 200 kg base, both shoulders on its front edge (body y = +0.5 m, facing the object along the heading n_R,
# body +y), 1.2 m apart, two 2-link arms of 0.5 m + 0.4 m (8 kg, 5 kg; centroids at mid-link; thin-rod
# inertias m l^2 / 12). (C1): l1 = 0.5 > l2 = 0.4 and l1 + l1' = 1.0 < w = 1.2. (C2) eq. (3), re-derived
# in components.geometry.admissibility: 0.977 < q1 < 2.164 rad with eps_bar = 0.05 rad.
def _wang_robot():
    values = {"n_links": 2, "base.mass": 200.0, "base.inertia": 200.0 * (2.0 ** 2 + 1.0 ** 2) / 12,
              "base.width": 2.0, "base.height": 1.0, "base.rect.cx": 0.0, "base.rect.cy": 0.0,
              "base.mount1.x": -0.6, "base.mount1.y": 0.5, "base.mount2.x": 0.6, "base.mount2.y": 0.5}
    for a in ARMS:
        for k, (length, mass) in enumerate(((0.5, 8.0), (0.4, 5.0)), start=1):
            values.update({f"arm{a}.link{k}.length": length, f"arm{a}.link{k}.mass": mass,
                           f"arm{a}.link{k}.com": length / 2, f"arm{a}.link{k}.inertia": mass * length * length / 12})
    return values


WANG_ROBOT = _wang_robot()
# Wang's marked object for this robot: a 1.2 m x 0.24 m, 10 kg slab; grip points on the edge facing the
# robot, 0.55 m either side of the centroid; approach along the object's +y (n_O); the last links point
# along n_O when gripping (grip attitude pi/2 in the object frame), so a straight approach along n_O
# reaches both grip points, elbows slightly in (q = (pi/2 + asin(0.1), -asin(0.1)) for arm 1, mirrored).
WANG_OBJECT = {"object.mass": 10.0, "object.inertia": 10.0 * (1.2 ** 2 + 0.24 ** 2) / 12,
               "object.outline": "-0.6,-0.12;0.6,-0.12;0.6,0.12;-0.6,0.12",
               "object.grip1.x": -0.55, "object.grip1.y": -0.12, "object.grip1.theta": pi / 2,
               "object.grip2.x": 0.55, "object.grip2.y": -0.12, "object.grip2.theta": pi / 2,
               "object.approach": pi / 2}


def _with_defaults(ports, values):
    return tuple(Port(p.name, p.unit, p.description, values.get(p.name, p.start), p.kind) for p in ports)


def _named(ports, keep):
    return tuple(p for p in ports if keep(p.name))


def robot_physical_parameters():
    """The plant's physical robot parameters (same names), defaulting to our Wang robot (WANG_ROBOT)."""
    physical = ("n_links", "base.mass", "base.inertia", "base.mount")
    return _with_defaults(_named(plant_parameters(), lambda n: n.startswith(physical) or ".link" in n), WANG_ROBOT)


def robot_geometry_parameters():
    """The plant's robot geometry parameters (base rectangle, mounts, link lengths), Wang defaults."""
    keep = ("n_links", "base.width", "base.height", "base.rect", "base.mount")
    return _with_defaults(_named(plant_parameters(), lambda n: n.startswith(keep) or n.endswith(".length")),
                          WANG_ROBOT)


def object_parameters():
    """The plant's object parameters (mass, inertia, outline, grips, approach), defaulting to WANG_OBJECT."""
    keep = ("object.mass", "object.inertia", "object.outline", "object.grip", "object.approach")
    return _with_defaults(_named(plant_parameters(), lambda n: n.startswith(keep)), WANG_OBJECT)


MANEUVERS = {0: "rest (damp every rate to zero)", 1: "heading alignment (joints and base position held)",
             2: "straight-line translation (attitude and joints held)", 3: "joint repositioning (base held)"}


def maneuver_command():
    """Supervisor -> maneuver controller: the active maneuver and the set-points of every variable."""
    ids = ", ".join(f"{k} {v}" for k, v in MANEUVERS.items())
    ports = [Port("maneuver", None, f"active elementary maneuver: {ids}", 0, "Integer"),
             Port("setpoint.base.x", "m", "base centroid x set-point in I"),
             Port("setpoint.base.y", "m", "base centroid y set-point in I"),
             Port("setpoint.base.theta", "rad", "base attitude set-point (heading n_R = attitude + pi/2)")]
    ports += [Port(f"setpoint.arm{a}.q{k}", "rad", f"set-point of joint {k} of arm {a}")
              for a in ARMS for k in range(1, MAX_LINKS + 1)]
    return tuple(ports)


def robot_state_inputs():
    """The plant's base and joint state outputs, as inputs (on-board measurements)."""
    keep = ("base.", "arm")
    return as_inputs(_named(plant_outputs(), lambda n: n.startswith(keep)))


def held_object_inputs():
    """The object's pose and twist and the grasp state: the controller's model of a held object (P3)."""
    keep = tuple(f"object.{c}" for c in ("x", "y", "theta", "vx", "vy", "omega")) + ("grasped",)
    return as_inputs(_named(plant_outputs(), lambda n: n in keep))


def maneuver_controller_inputs():
    return robot_state_inputs() + held_object_inputs() + maneuver_command()


def maneuver_controller_outputs():
    """Base force (body frame), base torque, joint torques: direct feedthrough of every Real input.

    The torques are the computed-torque law evaluated at the state sampled at the communication point
    (zero-order hold), so they depend directly on the state and set-point inputs; the plant has no
    feedthrough, so the master evaluates plant -> controller in order without an algebraic loop.
    """
    inputs = tuple(p.name for p in maneuver_controller_inputs())
    names = ("base.fx", "base.fy", "base.tau") + tuple(f"arm{a}.tau{k}" for a in ARMS for k in range(1, MAX_LINKS + 1))
    return as_outputs(_named(plant_inputs(), lambda n: n in names), depends_on=inputs)


def maneuver_gains():
    """Gains of the elementary maneuvers (Wang eqs. 29-30: Kp, Kr) and of the holding laws."""
    rows = [("heading", "heading alignment (Wang's Kp, Kr)", 1.0, 2.0),
            ("translation", "straight-line translation", 0.64, 1.6),
            ("joint", "joint repositioning", 4.0, 4.0),
            ("hold", "held variables during any maneuver", 16.0, 8.0)]
    ports = []
    for key, what, kp, kr in rows:
        ports += [Port(f"gain.{key}.kp", None, f"proportional gain Kp of {what}, 1/s2", kp),
                  Port(f"gain.{key}.kr", "1/s", f"rate gain Kr of {what}", kr)]
    ports.append(Port("gain.rest.kr", "1/s", "rate gain of the rest maneuver (every rate damped to zero)", 1.0))
    return tuple(ports)


def maneuver_controller_parameters():
    """Robot and object physical parameters (the plant's names, Wang defaults) and the gains."""
    held = _named(object_parameters(), lambda n: n.startswith(("object.mass", "object.inertia", "object.grip")))
    return robot_physical_parameters() + held + maneuver_gains()


PHASES = {0: "not started", 1: "alignment", 2: "acquisition", 3: "task", 4: "done", -1: "aborted"}


def supervisor_inputs():
    """On-board measurements (sec. 3 (c)): base pose and rates, joints, the object's pose from vision, grasp state."""
    keep = ("object.x", "object.y", "object.theta")
    return robot_state_inputs() + as_inputs(_named(plant_outputs(), lambda n: n in keep or n == "grasped"))


def supervisor_outputs():
    """Phase, active maneuver, set-points, grasp, and diagnostics; none is direct feedthrough (set by each step)."""
    phases = ", ".join(f"{k} {v}" for k, v in PHASES.items())
    measured = tuple(p.name for p in supervisor_inputs())
    ports = [_out("phase", None, f"phase of Wang's strategy: {phases}", kind="Integer", start=0),
             _out("grasp", None, "close the grippers (true during the final approach and while carrying)",
                  kind="Boolean", start=False),
             _out("retreat.case", None, "case (1-4) of sec. 4.1 used for the first retreat; 0 if none was needed",
                  kind="Integer", start=0),
             _out("plan.step", None, "number of maneuvers begun so far", kind="Integer", start=0),
             # Diagnostics of the measurements: in initialization mode computed from the inputs set there.
             _out("approach.dp1", "m", "||Delta p^1||: end-effector 1 to grip point 1, from measurements", (), measured),
             _out("approach.dp2", "m", "||Delta p^2||: end-effector 2 to grip point 2, from measurements", (), measured),
             _out("approach.dn", None, "||Delta n|| = ||n_R - n_O|| (unit vectors; 2 sin(angle / 2))", (), measured),
             _out("clearance", "m", "exact distance between the robot's domain and the object (0 when touching)",
                  (), measured),
             _out("task.dx", "m", "object x minus dest.x (vision)", (), measured),
             _out("task.dy", "m", "object y minus dest.y", (), measured),
             _out("task.dtheta", "rad", "object attitude minus dest.theta, wrapped to [-pi, pi)", (), measured)]
    command = as_outputs(maneuver_command())
    return tuple(ports) + command


def supervisor_settings():
    """Tolerances and the task of the supervisor (Wang's eps_A, eps_bar; the destination pose)."""
    rows = [("clearance.eps_A", "m", "clearance eps_A of eq. (5) between the swept domain Gamma and the object", 0.1),
            ("clearance.eps_bar", "rad", "margin angle eps_bar of the joint-angle constraints (C2)", 0.05),
            ("dest.x", "m", "destination of the object centroid, x in I", 0.0),
            ("dest.y", "m", "destination of the object centroid, y in I", 0.0),
            ("dest.theta", "rad", "destination attitude of the object", 0.0),
            ("backaway.distance", "m", "length of the straight back-away after the release", 0.5),
            ("tol.position", "m", "a maneuver is finished when every position error is below this", 1e-3),
            ("tol.angle", "rad", "... and every angle error below this", 1e-3),
            ("tol.speed", "m/s", "... and every base speed component below this", 1e-3),
            ("tol.rate", "rad/s", "... and every angular rate below this", 1e-3),
            ("tol.still", None, "rate bound (m/s and rad/s) before the release: the object must not drift", 1e-5),
            ("start_time", "s", "time at which the supervisor starts (phase 0 before)", 0.0)]
    return tuple(Port(n, u, d, v) for n, u, d, v in rows)


def supervisor_parameters():
    keep = lambda n: not n.startswith(("object.mass", "object.inertia"))  # noqa: E731
    capture = _named(plant_parameters(), lambda n: n.startswith("capture."))
    return robot_geometry_parameters() + _named(object_parameters(), keep) + capture + supervisor_settings()


# ============================================================================= 3D plant (DualArmPlant3D)
# The 3D section of INTERFACES.md: quaternions qw, qx, qy, qz (Hamilton, body to I), velocities of centroids
# (of the tool point for ee*) in I, angular velocities in I, wrenches in I about the grip point.
MAX_JOINTS_3D = 7
POSE_3D = ("x", "y", "z", "qw", "qx", "qy", "qz")
TWIST_3D = ("vx", "vy", "vz", "wx", "wy", "wz")
ACCELERATION_3D = ("ax", "ay", "az", "alphax", "alphay", "alphaz")
WRENCH_3D = ("fx", "fy", "fz", "mx", "my", "mz")
DEFAULT_ROBOT_URDF = "components/spatial/robots/servicer.urdf"   # relative to the FMU's resources/
PLANAR_ROBOT_URDF = "components/spatial/robots/zhao_planar.urdf"


def plant3d_inputs():
    ports = [Port(f"arm{a}.tau{k}", "N.m", f"joint torque of arm {a}, joint {k} (ignored beyond the arm's joints)")
             for a in ARMS for k in range(1, MAX_JOINTS_3D + 1)]
    ports += [Port(f"base.f{c}", "N", f"control force on the base centroid along the base body {c} axis; 0 = free-floating")
              for c in "xyz"]
    ports += [Port(f"base.t{c}", "N.m", f"control torque on the base about its body {c} axis") for c in "xyz"]
    ports.append(Port("grasp", None, "true: close the grippers (engage once both end-effectors are within capture "
                      "tolerance); false: release. Starts true so that a plant started grasped (grasped0) keeps its grasp",
                      start=True, kind="Boolean"))
    return tuple(ports)


def _pose_twist_3d(prefix, what, point):
    rows = [(f"{prefix}.{c}", "m", f"{what}: {point} {c} position in I") for c in "xyz"]
    rows += [(f"{prefix}.q{c}", None, f"{what}: attitude quaternion {c} (Hamilton, body to I; unit, sign-continuous)")
             for c in "wxyz"]
    rows += [(f"{prefix}.v{c}", "m/s", f"{what}: {point} velocity {c} in I") for c in "xyz"]
    rows += [(f"{prefix}.w{c}", "rad/s", f"{what}: angular velocity {c} in I") for c in "xyz"]
    return rows


def plant3d_outputs():
    """Outputs of the 3D plant: none has direct feedthrough while stepping (see `plant_outputs`)."""
    actuation = tuple(p.name for p in plant3d_inputs())
    rows = _pose_twist_3d("base", "base", "centroid")
    for a in ARMS:
        rows += [(f"arm{a}.q{k}", "rad", f"joint angle of arm {a}, joint {k} (0 beyond the arm's joints)")
                 for k in range(1, MAX_JOINTS_3D + 1)]
        rows += [(f"arm{a}.qd{k}", "rad/s", f"joint rate of arm {a}, joint {k}") for k in range(1, MAX_JOINTS_3D + 1)]
    for a in ARMS:
        rows += _pose_twist_3d(f"ee{a}", f"end-effector {a} (tool frame of arm {a})", "tool point")
    rows += _pose_twist_3d("object", "object", "centroid")
    ports = [_out(n, u, d) for n, u, d in rows]
    ports += [_out(f"object.{c}", "m/s2", f"object centroid acceleration {c[1]} in I (held inputs)", init_depends_on=actuation)
              for c in ACCELERATION_3D[:3]]
    ports += [_out(f"object.{c}", "rad/s2", f"object angular acceleration {c[-1]} in I (held inputs)",
                   init_depends_on=actuation) for c in ACCELERATION_3D[3:]]
    for a in ARMS:
        ports += [_out(f"wrench{a}.{c}", "N" if c[0] == "f" else "N.m",
                       f"{'force' if c[0] == 'f' else 'moment about the grip point'} {c[1]} that end-effector {a} applies "
                       "to the object, in I; 0 when not grasped", init_depends_on=actuation) for c in WRENCH_3D]
    ports += [_out("grasped", None, "both grasps engaged (closed kinematic chain)", init_depends_on=("grasp",),
                   kind="Boolean", start=False)]
    ports += [_out(f"momentum.p{c}", "N.s", f"total linear momentum of robot and object, {c}, in I") for c in "xyz"]
    ports += [_out(f"momentum.L{c}", "N.m.s", f"total angular momentum about the origin of I, {c}") for c in "xyz"]
    ports += [_out("energy.kinetic", "J", "total kinetic energy"),
              _out("constraint.residual", "m", "largest position error (m) or attitude error (rad) of either weld; "
                   "0 when not grasped")]
    return tuple(ports)


# The default object: a 1 m x 0.4 m x 0.4 m, 50 kg box (a uniform box's inertia) held by its two 0.4 m x 0.4 m end
# faces, 0.5 m either side of its centroid along its y axis; each tool frame's z axis points into the object.
SERVICER_OBJECT = {"object.mass": 50.0, "object.size.x": 0.4, "object.size.y": 1.0, "object.size.z": 0.4}
SERVICER_GRIPS = {1: (0.0, 0.5, 0.0, pi / 2, 0.0, 0.0), 2: (0.0, -0.5, 0.0, -pi / 2, 0.0, 0.0)}   # x y z roll pitch yaw
# Initial posture of each arm (the IK's reference: the grasp closest to it), elbows up (z = 0.79 m) and slightly out:
# the exact grasp is within 0.01 rad of it, and each arm's 6 x 7 tool Jacobian has condition number 3.7 there.
SERVICER_Q0 = {1: (-0.21, -0.94, 0.53, 1.84, 1.86, -1.91, 1.0), 2: (0.21, -0.94, -0.53, 1.84, -1.86, -1.91, -1.0)}
SERVICER_OBJECT_POSITION = (2.0, 0.0, 0.0)   # centroid 1.3 m in front of the base's face


def _box_inertia(mass, x, y, z):
    return {"object.inertia.xx": mass * (y * y + z * z) / 12, "object.inertia.yy": mass * (x * x + z * z) / 12,
            "object.inertia.zz": mass * (x * x + y * y) / 12}


def plant3d_robot_parameters():
    """The robot and its tool frames (URDF conventions: components/spatial/urdf.py)."""
    return (Port("robot.urdf", None, "URDF file of the robot (root link = base, two chains of revolute joints = the arms); "
                 "a relative path is taken from the FMU's resources/ folder", DEFAULT_ROBOT_URDF, "String"),
            Port("robot.tool1", None, "URDF link whose frame is the tool frame of arm 1 (the chain carrying it is arm 1); "
                 "empty for both: chains in file order, tool = last joint's child link", "arm1_tool", "String"),
            Port("robot.tool2", None, "URDF link whose frame is the tool frame of arm 2", "arm2_tool", "String"))


def plant3d_object_parameters():
    """The object: mass, centroidal inertia (object frame), box outline, grip frames, approach direction."""
    inertia = _box_inertia(*(SERVICER_OBJECT[k] for k in ("object.mass", "object.size.x", "object.size.y", "object.size.z")))
    p = [Port("object.mass", "kg", "object mass", SERVICER_OBJECT["object.mass"])]
    p += [Port(f"object.inertia.{c}", "kg.m2", f"object inertia tensor about its centroid, object frame, {c}",
               inertia.get(f"object.inertia.{c}", 0.0)) for c in ("xx", "yy", "zz", "xy", "xz", "yz")]
    p += [Port(f"object.size.{c}", "m", f"object box outline, extent along the object frame {c} axis (pictures and "
               "clearance only)", SERVICER_OBJECT[f"object.size.{c}"]) for c in "xyz"]
    for a in ARMS:
        x, y, z, roll, pitch, yaw = SERVICER_GRIPS[a]
        p += [Port(f"object.grip{a}.{c}", "m", f"grip frame {a}: origin {c} in the object frame", v)
              for c, v in zip("xyz", (x, y, z))]
        p += [Port(f"object.grip{a}.{c}", "rad", f"grip frame {a}: attitude in the object frame, URDF rpy ({c})", v)
              for c, v in zip(("roll", "pitch", "yaw"), (roll, pitch, yaw))]
    p += [Port(f"object.approach.{c}", None, f"direction of approach for gripping (Wang's n_O), object frame, {c}", v)
          for c, v in zip("xyz", (-1.0, 0.0, 0.0))]
    return tuple(p)


def _initial_body_3d(prefix, what, position):
    p = [Port(f"{prefix}.{c}0", "m", f"initial {what} {c} in I", v) for c, v in zip("xyz", position)]
    p += [Port(f"{prefix}.q{c}0", None, f"initial {what} attitude quaternion {c} (normalized at initialization)",
               1.0 if c == "w" else 0.0) for c in "wxyz"]
    p += [Port(f"{prefix}.v{c}0", "m/s", f"initial {what} velocity {c} in I") for c in "xyz"]
    p += [Port(f"{prefix}.w{c}0", "rad/s", f"initial {what} angular velocity {c} in I") for c in "xyz"]
    return p


def plant3d_initial_parameters(q0=None, object_position=SERVICER_OBJECT_POSITION):
    q0 = q0 or SERVICER_Q0
    p = _initial_body_3d("base", "base centroid", (0.0, 0.0, 0.0))
    for a in ARMS:
        for k in range(1, MAX_JOINTS_3D + 1):
            p += [Port(f"arm{a}.q{k}_0", "rad", f"initial angle of arm {a}, joint {k} (with solve_ik0: the posture the "
                       "grasp is closest to)", q0[a][k - 1]),
                  Port(f"arm{a}.qd{k}_0", "rad/s", f"initial rate of arm {a}, joint {k}")]
    p += _initial_body_3d("object", "object centroid", object_position)
    p += [Port("grasped0", None, "start with the grasp engaged (closed chain); the state must satisfy it within capture "
               "tolerance", True, "Boolean"),
          Port("solve_ik0", None, "with grasped0: find the joint angles by inverse kinematics (the solution closest to "
               "arm*.q*_0) and make the velocities consistent, keeping the base and object as given", True, "Boolean")]
    return p


def plant3d_parameters():
    """Every parameter of DualArmPlant3D; defaults: the servicer robot holding a 1 m box, at rest, grasped."""
    capture = _named(plant_parameters(), lambda n: n.startswith("capture."))
    # DOPRI5 by default: on the grasped servicer it meets the tolerances in one 7-stage step per 10 ms where
    # DOP853 takes 12 stages (benchmarks/plant3d.py); DOP853 is the better choice for fast free motions.
    integrator = _with_defaults(_named(plant_parameters(), lambda n: n.startswith("integrator.")), {"integrator.method": "DOPRI5"})
    return (plant3d_robot_parameters() + plant3d_object_parameters() + capture
            + tuple(plant3d_initial_parameters()) + integrator)


def plant3d_model_parameters():
    """What a controller needs to build the same Pinocchio model as the plant (same names and defaults)."""
    keep = ("robot.", "object.mass", "object.inertia", "object.grip")
    return _named(plant3d_parameters(), lambda n: n.startswith(keep))


def _zhao_planar_3d():
    """DualArmPlant3D parameters that make it the planar DualArmPlant at its defaults (Zhao et al. sec. 4)."""
    values = {"robot.urdf": PLANAR_ROBOT_URDF, "robot.tool1": "arm1_tool", "robot.tool2": "arm2_tool",
              "object.mass": 10.0, "object.inertia.xx": 15.0, "object.inertia.yy": 15.0, "object.inertia.zz": 15.0,
              "object.size.x": 1.0, "object.size.y": 0.2, "object.size.z": 0.2,
              "object.approach.x": 0.0, "object.approach.y": 1.0, "object.approach.z": 0.0,
              "base.x0": 1.5, "base.y0": 0.0, "base.z0": 0.0, "object.x0": 1.5, "object.y0": 1.0, "object.z0": 0.0}
    for a, (x, yaw) in zip(ARMS, ((-0.5, 0.0), (0.5, pi))):
        values.update({f"object.grip{a}.x": x, f"object.grip{a}.y": 0.0, f"object.grip{a}.z": 0.0,
                       f"object.grip{a}.roll": 0.0, f"object.grip{a}.pitch": 0.0, f"object.grip{a}.yaw": yaw})
        values.update({f"arm{a}.q{k}_0": ZHAO_Q0[a][k - 1] if k <= 3 else 0.0 for k in range(1, MAX_JOINTS_3D + 1)})
    return values


ZHAO_PLANAR_3D = _zhao_planar_3d()


# ============================================================================= 3D coordinated control (issue 14)
# CoordinatedController3D and ObjectTrajectory3D: the same law and trajectory as the planar blocks, on the 3D
# contract's names (INTERFACES.md, "3D: plant, trajectory and controller").
def desired_motion_3d():
    """Desired object motion `xd.*` in 3D: centroid position and attitude quaternion, twist and acceleration in I."""
    ports = [Port(f"xd.{c}", "m", f"desired object centroid {c} position in I") for c in "xyz"]
    ports += [Port(f"xd.q{c}", None, f"desired object attitude quaternion {c} (Hamilton, body to I; unit, "
                   "sign-continuous)", 1.0 if c == "w" else 0.0) for c in "wxyz"]
    ports += [Port(f"xd.v{c}", "m/s", f"desired object centroid velocity {c} in I") for c in "xyz"]
    ports += [Port(f"xd.w{c}", "rad/s", f"desired object angular velocity {c} in I") for c in "xyz"]
    ports += [Port(f"xd.a{c}", "m/s2", f"desired object centroid acceleration {c} in I") for c in "xyz"]
    ports += [Port(f"xd.alpha{c}", "rad/s2", f"desired object angular acceleration {c} in I") for c in "xyz"]
    return tuple(ports)


def plant3d_port(name):
    """The 3D plant's port of that name (a 3D controller reads plant outputs under the same names)."""
    for p in plant3d_outputs() + plant3d_inputs():
        if p.name == name:
            return p
    raise KeyError(name)


def coordinated3d_state_inputs():
    """Plant outputs the 3D law reads as the system's state: base and object pose and twist, joints."""
    names = [f"base.{c}" for c in POSE_3D + TWIST_3D]
    names += [f"arm{a}.{v}{k}" for a in ARMS for v in ("q", "qd") for k in range(1, MAX_JOINTS_3D + 1)]
    names += [f"object.{c}" for c in POSE_3D + TWIST_3D]
    # Attitudes start at the identity (qw = 1): a zero quaternion is no attitude at all.
    return tuple(Port(p.name, p.unit, p.description, 1.0 if p.name.endswith(".qw") else p.start, p.kind)
                 for p in as_inputs(plant3d_port(n) for n in names))


def coordinated3d_wrench_inputs():
    """Measured grip wrenches `wrench{1,2}.*` (6 each, in I about the weld point): only the internal-force integral."""
    return tuple(as_inputs(plant3d_port(f"wrench{a}.{c}") for a in ARMS for c in WRENCH_3D))


def coordinated3d_inputs():
    return coordinated3d_state_inputs() + coordinated3d_wrench_inputs() + as_inputs(desired_motion_3d())


def coordinated3d_outputs():
    """Joint torques (direct feedthrough of the state and desired motion, not of the wrenches) and diagnostics."""
    state = tuple(p.name for p in coordinated3d_state_inputs())
    desired = tuple(p.name for p in desired_motion_3d())
    wrench = tuple(p.name for p in coordinated3d_wrench_inputs())
    obj = tuple(f"object.{c}" for c in POSE_3D + TWIST_3D)
    ports = [_out(f"arm{a}.tau{k}", "N.m", f"joint torque of arm {a}, joint {k}: tau_p + tau_i of Zhao et al. (18) "
                  "(0 beyond the arm's joints)", state + desired) for a in ARMS for k in range(1, MAX_JOINTS_3D + 1)]
    for a in ARMS:
        for c in WRENCH_3D:
            unit, what = ("N", "force") if c[0] == "f" else ("N.m", "moment")
            ports.append(_out(f"internal{a}.{c}", unit, f"internal (null-space, eq. 14) part of the measured wrench "
                              f"of end-effector {a}, {what} {c[1]} in I", wrench + state))
            ports.append(_out(f"internal_cmd{a}.{c}", unit, f"commanded internal wrench of end-effector {a}, {what} "
                              f"{c[1]} in I: null-space projection of F_I^d + Ki z (eq. 20)", state))
    ports += [_out(f"command.{c}", "m/s2", f"commanded object centroid acceleration {c[1]} in I (eq. 19)", obj + desired)
              for c in ACCELERATION_3D[:3]]
    ports += [_out(f"command.{c}", "rad/s2", f"commanded object angular acceleration {c[-1]} in I (eq. 19, attitude "
                   "error on SO(3))", obj + desired) for c in ACCELERATION_3D[3:]]
    ports += [_out("condition.Je", None, "condition number of the generalized Jacobian J_e (12 x n, eq. 11)", state),
              _out("condition.grasp", None, "condition number of the grasp matrix J_ce (12 x 6, eq. 15) at the grip "
                   "frames; a constant of the grips"),
              _out("singular", None, "condition number above condition.max: torques are 0 and the next step fails",
                   state, kind="Boolean", start=False)]
    return tuple(ports)


def model3d_mass_scales():
    """Multipliers of the URDF's masses and inertias in the controller's own model (a model mismatch)."""
    p = [Port("mass_scale.base", None, "multiplies the mass and inertia tensor of the base body (root link and the links "
              "fixed to it) in the controller's model; 1 = the URDF's", 1.0)]
    p += [Port(f"mass_scale.arm{a}.link{k}", None, f"multiplies the mass and inertia tensor of the body that joint {k} "
               f"of arm {a} moves (with the links fixed to it) in the controller's model; 1 = the URDF's", 1.0)
          for a in ARMS for k in range(1, MAX_JOINTS_3D + 1)]
    return tuple(p)


# A squeeze of 5 N along the grip line (the default grips are 0.5 m either side along the object's y axis): in the
# null space of J_ce^T at the default object attitude, as the planar default [5, 0, 0, -5, 0, 0] N is in the plane.
COORDINATED3D_F_I0 = {1: (0.0, -5.0, 0.0, 0.0, 0.0, 0.0), 2: (0.0, 5.0, 0.0, 0.0, 0.0, 0.0)}


def coordinated3d_parameters():
    """The controller's model (the plant's names and defaults), mass scales, gains, internal forces, singularity limit."""
    p = list(plant3d_model_parameters()) + list(model3d_mass_scales())
    p += [Port("gain.kp", None, "position and attitude gain Kp, 1/s2 (Kp E6 of eq. 19)", 100.0),
          Port("gain.kv", "1/s", "velocity gain Kv (Kv E6 of eq. 19)", 6.7),
          Port("gain.ki", "1/s", "internal-force integral gain Ki (Ki E12 of eq. 20)", 1.2)]
    for a in ARMS:
        for c, f0 in zip(WRENCH_3D, COORDINATED3D_F_I0[a]):
            unit, what = ("N", "force") if c[0] == "f" else ("N.m", "moment")
            p.append(Port(f"internal.desired{a}.{c}", unit, f"desired internal wrench F_I^d of end-effector {a}, {what} "
                          f"{c[1]} in I (projected on the null space of J_ce^T)", 0.0))
            p.append(Port(f"internal.initial{a}.{c}", unit, f"initial commanded internal wrench F_I(0) of end-effector "
                          f"{a}, {what} {c[1]} in I: sets z(0) = (F_I(0) - F_I^d) / Ki", f0))
    p.append(Port("condition.max", None, "largest condition number of J_e and J_ce accepted before the step fails "
                  "with SingularConfiguration", 1e4))
    return tuple(p)


# The default desired motion for the servicer: about the default object pose, each axis c + a cos(w t + phi), the
# attitude a rotation by theta(t) = a cos(w t + phi) about a tilted axis; at t = 0 the desired pose is off the
# object's start by the amplitudes (the paper's kind of initial error) and at rest.
TRAJECTORY3D_AXES = (("x", SERVICER_OBJECT_POSITION[0], 0.05, 2.0), ("y", SERVICER_OBJECT_POSITION[1], 0.05, 1.5),
                     ("z", SERVICER_OBJECT_POSITION[2], 0.05, 1.0))
TRAJECTORY3D_ATTITUDE = {"axis": (1.0 / 3, 2.0 / 3, 2.0 / 3), "amplitude": 0.1, "frequency": 2.0}


def trajectory3d_parameters():
    """p_d(t) = centre + amplitude cos(frequency t + phase) per axis; R_d(t) = exp(theta(t) n) R_c."""
    p = []
    for axis, centre, amplitude, frequency in TRAJECTORY3D_AXES:
        p += [Port(f"{axis}.centre", "m", f"centre of the desired object centroid {axis}", centre),
              Port(f"{axis}.amplitude", "m", f"amplitude of the desired object centroid {axis}", amplitude),
              Port(f"{axis}.frequency", "rad/s", f"angular frequency of the desired object centroid {axis}", frequency),
              Port(f"{axis}.phase", "rad", f"phase of the desired object centroid {axis} at t = 0", 0.0)]
    rotation = TRAJECTORY3D_ATTITUDE
    p += [Port(f"attitude.axis.{c}", None, f"axis n of the desired rotation, {c} in I (normalized)", v)
          for c, v in zip("xyz", rotation["axis"])]
    p += [Port("attitude.centre", "rad", "centre of the rotation angle theta(t) about the axis", 0.0),
          Port("attitude.amplitude", "rad", "amplitude of the rotation angle theta(t)", rotation["amplitude"]),
          Port("attitude.frequency", "rad/s", "angular frequency of theta(t)", rotation["frequency"]),
          Port("attitude.phase", "rad", "phase of theta(t) at t = 0", 0.0)]
    p += [Port(f"attitude.q{c}0", None, f"reference attitude R_c (theta = 0), quaternion {c} (normalized)",
               1.0 if c == "w" else 0.0) for c in "wxyz"]
    return tuple(p)


def trajectory3d_outputs():
    """`xd.*` (3D) at the FMU's current time: a function of time only (no inputs, no feedthrough)."""
    return as_outputs(desired_motion_3d())
