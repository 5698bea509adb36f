"""Closed loop of the built plant, trajectory and controller FMUs, stepped here in the master's order.

At each communication point t_k: read the plant outputs (the state at t_k),
set them and X_d(t_k) on the controller, read its torques (direct
feedthrough: computed from the measurement at t_k, no extra delay), set them
on the plant; then doStep every FMU over [t_k, t_k+1). At t0 plant and
controller are still in initialization mode, so the plant's wrenches at t0
already follow the first torques, as a master's initialization gives.

Reference: with an exact model the object error obeys e'' + Kv e' + Kp e = 0
(Zhao et al. eq. 22) and the internal force |F_I(0)| exp(-Ki t) (eq. 23); the
torque is held over each sample, so both deviate by first-order terms in h
(NOTES.md, "The tracking analysis under sampling").
"""
import numpy as np
import pytest

from components.interfaces import coordinated_inputs, desired_motion

KP, KV, KI = 100.0, 6.7, 1.2
F_I0 = np.sqrt(50.0)    # |[5, 0, 0, -5, 0, 0]| N
MEASURED = [p.name for p in coordinated_inputs() if not p.name.startswith("xd.")]
XD = [p.name for p in desired_motion()]
TAU = [f"arm{a}.tau{k}" for a in (1, 2) for k in range(1, 7)]
RECORD = ["object.x", "object.y", "object.theta", "momentum.px", "momentum.py", "momentum.L", "base.x", "base.y",
          "base.theta", "constraint.residual"]
INTERNAL = [f"internal{a}.{c}" for a in (1, 2) for c in ("fx", "fy", "mz")]
MASSES_INERTIAS = (["base.mass", "base.inertia", "object.mass", "object.inertia"]
                   + [f"arm{a}.link{k}.{q}" for a in (1, 2) for k in (1, 2, 3) for q in ("mass", "inertia")])


@pytest.fixture(scope="module")
def fmus(built_fmu):
    return {name: built_fmu(name) for name in ("DualArmPlant", "ObjectTrajectory", "CoordinatedController")}


def _refs(harness, names):
    return [harness.variables[n].valueReference for n in names]


def closed_loop(open_fmu, fmus, h, stop, controller_parameters=None, delay=False):
    """Run the loop; rows of time, RECORD (plant) and INTERNAL (controller: P_N of the measured wrenches).

    delay : feed the controller the previous sample's measurement (a one-step delay, the wrong ordering).
    """
    plant = open_fmu(fmus["DualArmPlant"], instance_name="plant", initialize=False)
    trajectory = open_fmu(fmus["ObjectTrajectory"], instance_name="trajectory")
    ctrl = open_fmu(fmus["CoordinatedController"], instance_name="controller", parameters=controller_parameters or {},
                    initialize=False)
    p_meas, c_meas, t_xd, c_xd = _refs(plant, MEASURED), _refs(ctrl, MEASURED), _refs(trajectory, XD), _refs(ctrl, XD)
    c_tau, p_tau, p_rec, c_int = _refs(ctrl, TAU), _refs(plant, TAU), _refs(plant, RECORD), _refs(ctrl, INTERNAL)
    n = int(round(stop / h))
    rows = np.empty((n + 1, 1 + len(RECORD) + len(INTERNAL)))
    previous = None
    for k in range(n + 1):
        t = k * h
        measured = plant.fmu.getReal(p_meas)
        ctrl.fmu.setReal(c_meas, previous if delay and previous is not None else measured)
        previous = measured
        ctrl.fmu.setReal(c_xd, trajectory.fmu.getReal(t_xd))
        plant.fmu.setReal(p_tau, ctrl.fmu.getReal(c_tau))
        if k == 0:    # initialization mode: the plant's wrenches at t0 follow the torques just set
            ctrl.fmu.setReal(c_meas, plant.fmu.getReal(p_meas))
            plant.initialize()
            ctrl.initialize()
        rows[k] = [t, *plant.fmu.getReal(p_rec), *ctrl.fmu.getReal(c_int)]
        if k < n:
            for fmu in (ctrl, trajectory, plant):
                fmu.fmu.doStep(currentCommunicationPoint=t, communicationStepSize=h)
    return rows


def analytic_error(t):
    """Solution of e'' + Kv e' + Kp e = 0 with e(0) = 1, e'(0) = 0 (underdamped: Kv^2 < 4 Kp)."""
    sigma, wd = KV / 2, np.sqrt(KP - (KV / 2) ** 2)
    return np.exp(-sigma * t) * (np.cos(wd * t) + sigma / wd * np.sin(wd * t))


def desired(t):
    c = np.cos(2 * t)
    return np.column_stack((1.5 + 0.2 * c, 1.0 + 0.2 * c, 0.05 * c))


def deviations(rows):
    """(largest object-error deviation from the analysis, % of e0 per axis; internal-force one, % of |F_I(0)|)."""
    t = rows[:, 0]
    e = desired(t) - rows[:, 1:4]
    e0 = e[0]   # (0.2, 0.2, 0.05); e'(0) = 0: the object and X_d start at rest
    object_dev = np.abs(e - np.outer(analytic_error(t), e0)) / np.abs(e0)
    internal = np.linalg.norm(rows[:, -6:], axis=1)
    force_dev = np.abs(internal - F_I0 * np.exp(-KI * t)) / F_I0
    return 100 * object_dev.max(), 100 * force_dev.max()


def test_tracking_follows_the_analysis_at_10_ms(open_fmu, fmus):
    """The paper's 10 ms step: object error within 5 % of e0 of the analysis at every sample; free-floating."""
    rows = closed_loop(open_fmu, fmus, 0.01, 10.0)
    object_dev, force_dev = deviations(rows)
    assert object_dev < 5.0                       # NOTES.md: 3.9 %, the zero-order hold
    assert 50.0 < force_dev < 70.0                # NOTES.md: 61 %
    assert np.abs(rows[:, 4:7]).max() < 1e-9      # total momentum stays zero (it starts at zero)
    assert rows[:, 10].max() < 1e-9               # the grasp closure holds
    final_error = np.abs(desired(rows[-100:, 0]) - rows[-100:, 1:4]).max(axis=0)
    assert np.all(final_error < [1e-3, 1e-3, 1e-4])


def test_convergence_to_the_analysis_is_first_order(open_fmu, fmus):
    """10, 5, 2.5 ms: each halving divides both deviations by 1.5 to 2.5 (NOTES.md: 3.9/1.9/0.95 %, 61/37/19 %).

    Both deviations peak before 0.3 s (measured: 0.23 s and 0.05 s), so 2 s runs give the 10 s maxima.
    """
    table = [deviations(closed_loop(open_fmu, fmus, h, 2.0)) for h in (0.01, 0.005, 0.0025)]
    for coarse, fine in zip(table, table[1:]):
        for a, b in zip(coarse, fine):
            assert 1.5 < a / b < 2.5, table


def test_a_one_step_delay_would_break_the_analysis(open_fmu, fmus):
    """The ordering matters: fed the previous sample, the error leaves the analysis by about 12 % of e0 (NOTES.md)."""
    object_dev, _ = deviations(closed_loop(open_fmu, fmus, 0.01, 2.0, delay=True))
    assert 10.0 < object_dev < 14.0


@pytest.mark.slow
def test_1_ms_is_within_1_percent(open_fmu, fmus):
    """At 1 ms: object error within 1 % of e0, internal force within 10 % of |F_I(0)| (NOTES.md: 0.4 %, 7.4 %)."""
    object_dev, force_dev = deviations(closed_loop(open_fmu, fmus, 0.001, 10.0))
    assert object_dev < 1.0 and force_dev < 10.0


@pytest.mark.parametrize("scale", [1.1, 0.9])
def test_model_mismatch_of_10_percent_still_converges(open_fmu, fmus, scale):
    """Controller masses and inertias all 10 % off the plant's: the loop converges to a small steady error."""
    from components.interfaces import coordinated_parameters
    defaults = {p.name: p.start for p in coordinated_parameters()}
    rows = closed_loop(open_fmu, fmus, 0.01, 10.0, {n: scale * defaults[n] for n in MASSES_INERTIAS})
    steady = rows[rows[:, 0] >= 7.0]
    error = np.abs(desired(steady[:, 0]) - steady[:, 1:4]).max(axis=0)
    internal = np.linalg.norm(steady[:, -6:], axis=1).max()
    assert np.all(error < [0.01, 0.01, 0.002]), error     # below 5 % of e0 per axis
    assert internal < 1.0, internal                        # from 7.07 N at t = 0 (measured: 0.3 N)
    assert np.abs(rows[:, 4:7]).max() < 1e-9
