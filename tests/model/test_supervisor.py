"""Wang's phase supervisor on the plain model code: the planning functions, then the state machine.

The machine is driven here by an ideal robot (each maneuver lands exactly on its
set-points; the held object moves rigidly with the base): that checks the sequence of
phases and maneuvers, and that each maneuver moves at most two variables, without
dynamics. The closed loop with the plant is tested in tests/system/test_capture.py.
"""
from math import pi

import numpy as np
import pytest

from components import interfaces as I
from components.errors import ConfigurationError
from components.geometry import (ObjectGeometry, RetreatSettings, RobotGeometry, RobotState, check_admissibility,
                                 end_effectors, grip_points, object_polygon, robot_object_distance, self_contacts)
from components.geometry.model import rotation
from components.supervisor.machine import ABORTED, DONE, HEADING, JOINTS, REST, TRANSLATION, PhaseSupervisorModel
from components.supervisor.plan import (GoalUnreachable, alignment_path, carry_base_pose, circle_intersections,
                                        grasp_configuration, heading_deviation, heading_offset, plan_grasp,
                                        segment_clearance)

SETTINGS = RetreatSettings()
POSE = (0.4, 2.0, 0.3)


def params(**overrides):
    p = {port.name: port.start for port in I.supervisor_parameters()}
    p.update(overrides)
    return p


@pytest.fixture(scope="module")
def geometry():
    return RobotGeometry.from_parameters(params())


@pytest.fixture(scope="module")
def obj():
    return ObjectGeometry.from_parameters(params())


def test_heading_is_the_normal_of_the_shoulder_line(geometry):
    assert heading_offset(geometry) == pytest.approx(pi / 2)
    assert heading_deviation(0.3, pi / 2, 0.3, pi / 2) == pytest.approx(0.0)
    assert heading_deviation(0.0, pi / 2, pi, pi / 2) == pytest.approx(2.0)   # opposite unit vectors


def test_circle_intersections():
    pts = circle_intersections((0, 0), (1, 0), 1.0)
    assert np.allclose(np.linalg.norm(pts, axis=1), 1) and np.allclose(np.linalg.norm(pts - (1, 0), axis=1), 1)
    assert len(circle_intersections((0, 0), (3, 0), 1.0)) == 0


def test_grasp_configuration_puts_both_hands_on_their_grips(geometry, obj):
    base, q = grasp_configuration(geometry, obj, POSE, SETTINGS)
    state = RobotState(*base, q)
    assert np.allclose(end_effectors(geometry, state), grip_points(obj, POSE), atol=1e-12)
    for a in (1, 2):   # gripping attitude, object frame
        assert base[2] + sum(q[a - 1]) - POSE[2] == pytest.approx(obj.grips[a - 1][2])
    assert check_admissibility(geometry, q, SETTINGS.eps_bar).ok and not self_contacts(geometry, state)
    assert robot_object_distance(geometry, state, object_polygon(obj, POSE)) < 1e-9   # the hands touch


def test_grips_out_of_reach_are_unreachable(geometry):
    far = ObjectGeometry.from_parameters(params(**{"object.grip1.x": -3.0}))
    with pytest.raises(GoalUnreachable, match="out of reach"):
        grasp_configuration(geometry, far, POSE, SETTINGS)


def test_inadmissible_grasp_names_the_inequality(geometry):
    """Grip points 1.9 m apart put the elbows 0.35 m outside the shoulders: q1 = 0.80 rad < 0.977 rad, eq. (3)."""
    odd = ObjectGeometry.from_parameters(params(**{"object.grip1.x": -0.95, "object.grip2.x": 0.95}))
    with pytest.raises(GoalUnreachable, match=r"inadmissible.*eq\. \((3|4)\)"):
        grasp_configuration(geometry, odd, POSE, SETTINGS)


def test_standoff_and_alignment_path_keep_gamma_clear(geometry, obj):
    grasp = plan_grasp(geometry, obj, POSE, SETTINGS)
    polygon = object_polygon(obj, POSE)
    n = np.array(grasp.approach)
    start = np.array(POSE[:2]) + rotation(POSE[2]) @ (2.6, -1.5)
    path = alignment_path(geometry, start, grasp, polygon, SETTINGS)
    points = [start] + [np.array(p) for p in path]
    for a, b in zip(points[:-1], points[1:]):
        d = (b - a) / np.linalg.norm(b - a)
        assert min(abs(d @ n), abs(d @ np.array([-n[1], n[0]]))) < 1e-9   # along n_O or the grip line
        assert segment_clearance(geometry, grasp.base[2], a, b, polygon, SETTINGS) >= SETTINGS.eps_A - 1e-3
    assert np.dot(points[-1] - np.array(grasp.standoff), n) <= 1e-9   # ends at or behind the standoff


def test_carry_pose_moves_the_object_to_its_destination():
    base, obj_pose, dest = (1.0, -0.5, 0.2), (1.3, 1.1, 0.9), (-2.0, 3.0, -0.4)
    nb = carry_base_pose(base, obj_pose, dest)
    rel = rotation(base[2]).T @ (np.subtract(obj_pose[:2], base[:2]))
    assert np.allclose(np.array(nb[:2]) + rotation(nb[2]) @ rel, dest[:2])
    assert nb[2] + obj_pose[2] - base[2] == pytest.approx(dest[2])


# ----------------------------------------------------------------------------- the machine on an ideal robot
def measurements(state, obj_pose, grasped):
    s = {"base.x": state.x, "base.y": state.y, "base.theta": state.theta, "base.vx": 0.0, "base.vy": 0.0,
         "base.omega": 0.0, "object.x": obj_pose[0], "object.y": obj_pose[1], "object.theta": obj_pose[2],
         "grasped": grasped}
    for a in (1, 2):
        for k in (1, 2):
            s[f"arm{a}.q{k}"], s[f"arm{a}.qd{k}"] = state.q[a - 1][k - 1], 0.0
    return s


def ideal_run(machine, state, obj_pose, geometry, obj, steps=200, can_grasp=True):
    """Each step the robot lands on the set-points; the object follows the base rigidly while grasped."""
    grasped, log = False, []
    for k in range(steps):
        out = machine.step(measurements(state, obj_pose, grasped), 0.01 * k, 0.01)
        log.append(dict(out))
        sp = out
        new = RobotState(sp["setpoint.base.x"], sp["setpoint.base.y"], sp["setpoint.base.theta"],
                         tuple(tuple(sp[f"setpoint.arm{a}.q{k}"] for k in (1, 2)) for a in (1, 2)))
        if grasped:
            obj_pose = carry_base_pose((state.x, state.y, state.theta), obj_pose, (0, 0, 0))
            obj_pose = carry_base_pose((0, 0, 0), obj_pose, (new.x, new.y, new.theta))
        state = new
        touching = np.max(np.linalg.norm(end_effectors(geometry, state) - grip_points(obj, obj_pose), axis=1)) < 1e-6
        grasped = bool(out["grasp"]) and (grasped or touching) and can_grasp
        if out["phase"] in (DONE, ABORTED):
            break
    return log, obj_pose


MOVES = {HEADING: {2}, TRANSLATION: {0, 1}, JOINTS: {3, 4, 5, 6}, REST: set()}


def test_ideal_run_goes_through_the_phases_moving_two_variables_at_most(geometry, obj):
    dest = (2.0, 3.5, 0.6)
    machine = PhaseSupervisorModel.from_parameters(params(**dict(zip(("dest.x", "dest.y", "dest.theta"), dest))))
    start = RobotState(0.0, 0.0, 0.3, ((1.65, -0.1), (1.45, 0.1)))
    obj_pose = (-0.5, 1.75, 0.0)
    log, final = ideal_run(machine, start, obj_pose, geometry, obj)
    phases = [row["phase"] for row in log]
    assert phases[-1] == DONE and [p for i, p in enumerate(phases) if i == 0 or p != phases[i - 1]] == [1, 2, 3, 4]
    names = ["setpoint.base.x", "setpoint.base.y", "setpoint.base.theta"] + \
            [f"setpoint.arm{a}.q{k}" for a in (1, 2) for k in (1, 2)]
    for before, after in zip(log[:-1], log[1:]):
        changed = {i for i, n in enumerate(names) if abs(after[n] - before[n]) > 1e-12}
        assert changed <= MOVES[after["maneuver"]] and len(changed) <= 2
    assert np.allclose(final, dest, atol=1e-9)
    assert log[0]["retreat.case"] == 1


def test_a_grasp_that_does_not_engage_aborts(geometry, obj):
    """Hands on the grips but the plant never closes (e.g. its capture tolerances refuse): abort, at rest."""
    machine = PhaseSupervisorModel.from_parameters(params())
    start = RobotState(0.0, 0.0, 0.3, ((1.65, -0.1), (1.45, 0.1)))
    log, _ = ideal_run(machine, start, (-0.5, 1.75, 0.0), geometry, obj, can_grasp=False)
    assert log[-1]["phase"] == ABORTED and log[-1]["maneuver"] == REST and not log[-1]["grasp"]
    assert any(level == "warning" and "did not engage" in text for level, text in machine.take_messages())


def test_unreachable_goal_aborts_and_says_why():
    machine = PhaseSupervisorModel.from_parameters(params(**{"object.grip1.x": -3.0}))
    out = machine.step(measurements(RobotState(0, 0, 0, ((1.6, 0.0), (1.5, 0.0))), (0.0, 4.0, 0.0), False), 0.0, 0.01)
    assert out["phase"] == ABORTED and out["maneuver"] == REST and not out["grasp"]
    (level, text), = machine.take_messages()
    assert level == "warning" and "out of reach" in text


def test_not_started_before_start_time():
    machine = PhaseSupervisorModel.from_parameters(params(start_time=1.0))
    out = machine.step(measurements(RobotState(0, 0, 0, ((1.6, 0.0), (1.5, 0.0))), (0.0, 4.0, 0.0), False), 0.0, 0.01)
    assert out["phase"] == 0 and out["maneuver"] == REST


def test_bad_setting_names_the_parameter():
    with pytest.raises(ConfigurationError, match="clearance.eps_A"):
        PhaseSupervisorModel.from_parameters(params(**{"clearance.eps_A": -0.1}))


def test_state_round_trip(geometry, obj):
    machine = PhaseSupervisorModel.from_parameters(params())
    machine.step(measurements(RobotState(0, -1.5, 0, ((1.6, 0.0), (1.5, 0.0))), (0.0, 1.0, 0.0), False), 0.0, 0.01)
    saved = machine.get_state()
    other = PhaseSupervisorModel.from_parameters(params())
    other.set_state(saved)
    assert other.outputs({}) == machine.outputs({})
