"""Straight-line retreat of Wang sec. 4.1, cases 1-4, on hand-made configurations with known answers.

Test robot W: base [-1, 1] x [-.25, .25], shoulders at the top corners, links 0.8 and 0.4.
Two arm settings are used (base at the origin, theta = 0):

  UP   (q = (pi/2, 0) both):            HOOK (q1 = pi/2, q2 = -pi/2 | +pi/2):
     (-1,1.45) o. . . . . . .o (1,1.45)       (-1,1.05) o====o . . . o====o (1,1.05)
               |   exit edge  |                         |  (-.6)   (.6)  |
               |              |                         |   exit edge    |
     (-1,.25)  +--------------+ (1,.25)       (-1,.25)  +----------------+
               |     base     |                         |      base      |
               +--------------+                         +----------------+
  co(Sigma_R) = [-1,1] x [-.25,1.45]        co(Sigma_R) = [-1,1] x [-.25,1.05]; the top edge is
  whose top edge is an exit edge.           covered by the link-2 hooks except the gap (-.6, .6).
"""
from dataclasses import replace
from math import atan, degrees, hypot, pi

import numpy as np
import pytest
import shapely
from shapely import affinity
from shapely.geometry import Polygon, box

from components.geometry import (RetreatSettings, RobotGeometry, RobotState, check_joint_angles, classify,
                                 end_effectors, find_direction, free_domain, plan_retreat, reconfigure, retreat_distance,
                                 robot_hull, robot_pieces, swept_domain, verify_direction)
from components.geometry.retreat import projection_margin

W = RobotGeometry(2.0, 0.5, (0.0, 0.0), ((-1.0, 0.25), (1.0, 0.25)), ((0.8, 0.4), (0.8, 0.4)))
UP = RobotState(0.0, 0.0, 0.0, ((pi / 2, 0.0), (pi / 2, 0.0)))
HOOK = RobotState(0.0, 0.0, 0.0, ((pi / 2, -pi / 2), (pi / 2, pi / 2)))
S = RetreatSettings(eps_A=0.2, eps_bar=0.05, joint_step=pi / 36, max_joint_moves=200)
R_MAX = hypot(1.0, 0.25) + 1.2   # radius of Gamma with base rotation (see test_geometry_domain)
# Directions are sampled every pi / (n_directions + 1) = 1 deg; a best direction is found to within that.
ANGLE_STEP = pi / (S.n_directions + 1)
DOWN = np.array([0.0, -1.0])


def _angle(u, v):
    return float(np.arccos(np.clip(np.dot(u, v) / np.linalg.norm(u) / np.linalg.norm(v), -1, 1)))


def _no_translation_escapes(state, obj, n=720):
    """Independent check over 0.5-degree directions: every straight retreat sweeps into the object."""
    pieces = [p.geom for p in robot_pieces(W, state)]
    for a in np.linspace(0, 2 * pi, n, endpoint=False):
        eta = 10.0 * np.array([np.cos(a), np.sin(a)])  # 10 m > any extent here: sweeps past the object
        hulls = [shapely.convex_hull(shapely.GeometryCollection([g, affinity.translate(g, *eta)])) for g in pieces]
        if not np.any(shapely.intersects(np.array(hulls), obj)):
            return False
    return True


# ----------------------------------------------------------------------------- case 1
def test_case1_object_above_moves_robot_straight_down():
    #        [O] (-.1..1, 2.9..3.1)
    #  o. . . .o    hull top y = 1.45: separating line y in (1.45, 2.9), normal toward the robot = -y
    obj = box(-0.1, 2.9, 0.1, 3.1)
    plan = plan_retreat(W, UP, obj, replace(S, eps_A=1.0))
    assert plan.case == 1 and plan.found and plan.exit_edge is None
    assert plan.direction == pytest.approx(DOWN, abs=1e-12)  # exact edge normal, rounding only
    # Exact robot-object distance: tip (+-1, 1.45) to corner (+-.1, 2.9).
    assert plan.margin == pytest.approx(hypot(0.9, 1.45), abs=1e-12)
    # Eq. (5) with Gamma = disk of radius R_MAX about the centroid: 2.9 + alpha - R_MAX = eps_A.
    exact = R_MAX + 1.0 - 2.9
    error = swept_domain(W, UP, S.eps_bar, True).error
    assert exact - 1e-7 <= plan.distance <= exact + error + 1e-6  # sound side: never short of exact
    assert plan.target(UP) == pytest.approx((0.0, -plan.distance), abs=1e-12)


def test_case1_separating_normal_from_the_closest_points():
    #                 [O] centred (2, 2.45), side .2: corner (1.9, 2.35)
    #  o. . . .o (1, 1.45)    closest hull point: corner (1, 1.45) -> eta = (-1, -1)/sqrt 2
    obj = box(1.9, 2.35, 2.1, 2.55)
    plan = find_direction(W, UP, obj, S)
    assert plan.case == 1
    assert plan.direction == pytest.approx(np.array([-1.0, -1.0]) / np.sqrt(2), abs=1e-12)


def test_case1_point_contact_is_left_in_the_normal_direction():
    # Object resting on the tip of arm 1 (point contact, Wang sec. 3 (a) allows it at zero speed):
    #   [==O==]  bottom y = 1.45, x in (-1.2, -.8)
    #      o       tip (-1, 1.45)
    tip_y = end_effectors(W, UP)[0, 1]  # 1.45 up to rounding: touch it exactly
    obj = box(-1.2, tip_y, -0.8, 1.65)
    plan = find_direction(W, UP, obj, S)
    assert plan.case == 1 and plan.found
    assert plan.direction == pytest.approx(DOWN, abs=1e-12)
    assert 0 < plan.margin <= 1e-5  # verified from alpha = 1 um on: the gap there is 1 um


def test_already_intersecting_is_case_0():
    plan = plan_retreat(W, UP, box(-1.1, 1.0, -0.9, 1.2), S)  # straddles link 2 of arm 1
    assert plan.case == 0 and not plan.found and "intersects" in plan.reason


# ----------------------------------------------------------------------------- case 2
def test_case2_object_through_the_exit_edge():
    #        +--+  object [-.2,.2] x [1.2,1.6] pokes through the top exit edge (y = 1.45)
    #  o. . .|. |. .o     (6): its part inside the hull projects along v = +y onto (-.2, .2),
    #  |     +--+   |     .8 m inside both ends of E = (-1, 1): the largest margin -> eta = -v = -y
    obj = box(-0.2, 1.2, 0.2, 1.6)
    plan = plan_retreat(W, UP, obj, S)
    assert plan.case == 2 and plan.found
    assert np.array(plan.exit_edge) == pytest.approx(np.array([(-1.0, 1.45), (1.0, 1.45)]), abs=1e-8)  # TOL trim
    assert _angle(plan.direction, DOWN) <= ANGLE_STEP
    inside = shapely.get_coordinates(shapely.intersection(obj, robot_hull(W, UP)))
    margin, _, _ = projection_margin(inside, -np.array([plan.direction]), *plan.exit_edge)
    assert margin[0] > 0.79  # eq. (6) with 0.8 m at the exact vertical, minus 1 deg of tilt x 0.25 m
    # Eq. (5): nearest object point (0, 1.2); centroid moves down: 1.2 + alpha - R_MAX = eps_A.
    exact = R_MAX + S.eps_A - 1.2
    error = swept_domain(W, UP, S.eps_bar, True).error
    assert exact - 1e-7 <= plan.distance <= exact + error + 1e-6


def test_case2_caught_under_both_hooks_has_no_direction():
    #            (-.2,1.3)+--+(.2,1.3)        a trapezoid poking out through the gap (-.6,.6),
    #  o=====o . . . /. .\ . . . o=====o      its base corners (-+.8, .8) under the hooks:
    #  |            /      \           |      every projection onto y = 1.05 is >= 1.6 m wide,
    #  |  (-.8,.8) +--------+ (.8,.8)  |      the gap 1.2 m: no v meets (6), and no translation
    #  +-------------------------------+      escapes at all (checked over 720 directions)
    obj = Polygon([(-0.8, 0.8), (0.8, 0.8), (0.2, 1.3), (-0.2, 1.3)])
    plan = plan_retreat(W, HOOK, obj, S)
    assert plan.case == 2 and not plan.found and plan.distance is None
    assert "eq. (6)" in plan.reason
    assert _no_translation_escapes(HOOK, obj)


# ----------------------------------------------------------------------------- case 3
def test_case3_object_inside_leaves_through_the_top():
    #  o. . . . . .o   object [-.2,.2] x [.6,1.0] inside the hull; (7) and (8) hold for v = +y.
    #  |   +---+   |   The cone of v meeting (7) and (8): the lower corners (+-.2, .6) must reach
    #  |   +---+   |   y = 1.45 before x = +-1, tan(angle) < .8 / .85 -> within 43.3 deg of +y.
    #  +-----------+   Best by the margins (worst, then total): v = +y.
    obj = box(-0.2, 0.6, 0.2, 1.0)
    plan = plan_retreat(W, UP, obj, S)
    assert plan.case == 3 and plan.found
    assert np.array(plan.exit_edge) == pytest.approx(np.array([(-1.0, 1.45), (1.0, 1.45)]), abs=1e-8)
    assert _angle(plan.direction, DOWN) <= ANGLE_STEP
    assert plan.margin == pytest.approx(0.35, abs=1e-9)  # the object's distance to the base top, kept
    exact = R_MAX + S.eps_A - 0.6                        # eq. (5), nearest point (0, .6)
    error = swept_domain(W, UP, S.eps_bar, True).error
    assert exact - 1e-7 <= plan.distance <= exact + error + 1e-6


def test_case3_verified_directions_form_the_hand_computed_cone():
    obj = box(-0.2, 0.6, 0.2, 1.0)
    cone = atan(0.8 / 0.85)
    for a in np.linspace(-pi / 2, pi / 2, 91)[1:-1]:  # every 2 deg
        eta = -np.array([np.sin(a), np.cos(a)])  # v at angle a from +y
        ok = verify_direction(robot_pieces(W, UP), obj, eta) > 0
        # On the cone edge (43.26 deg) the corner path grazes the arm tip, a tie decided by round-off:
        # skip 0.1 deg about it (no 2-degree sample falls there; the nearest passes the tip by ~1 cm).
        if abs(abs(a) - cone) > np.radians(0.1):
            assert ok == (abs(a) < cone), degrees(a)


def test_case3_blocked_by_the_hooks_becomes_case4():
    #  o=====o . . . . o=====o   object [-.75,.75] x [.6,.9] is inside the hull, 1.5 m wide;
    #  |  +-------------+    |   the gap between the hooks is 1.2 m: (7) fails for every v.
    #  +---------------------+
    obj = box(-0.75, 0.6, 0.75, 0.9)
    assert classify(robot_hull(W, HOOK), obj) == 3
    plan = find_direction(W, HOOK, obj, S)
    assert plan.case == 4 and not plan.found and "(7) and (8)" in plan.reason
    assert _no_translation_escapes(HOOK, obj)


# ----------------------------------------------------------------------------- case 4
def test_case4_opens_the_arms_with_nested_domains():
    obj = box(-0.75, 0.6, 0.75, 0.9)
    plan = plan_retreat(W, HOOK, obj, S)
    assert plan.case == 4 and plan.found and plan.joint_setpoints
    states = [HOOK] + [HOOK.with_q(q) for q in plan.joint_setpoints]
    domains = [free_domain(W, st, obj) for st in states]
    for st, d_old, d_new in zip(states[1:], domains, domains[1:]):
        assert check_joint_angles(W, st.q, S.eps_bar).ok
        assert (st.x, st.y, st.theta) == (HOOK.x, HOOK.y, HOOK.theta)  # base fixed
        assert d_new.buffer(1e-6).covers(d_old)  # D_i c D_(i+1); 1e-6 m: D is cut with a 1e-9 m dilation
    final = states[-1]
    assert verify_direction(robot_pieces(W, final), obj, np.array(plan.direction)) > 0
    assert not _no_translation_escapes(final, obj)
    alpha, f = retreat_distance(W, final, obj, plan.direction, S)
    assert alpha == pytest.approx(plan.distance) and f >= S.eps_A


def test_case4_budget_too_small_reports_none():
    # No single 5-degree move suffices: the object must pass both hooks (see the module drawing), so
    # with the 8 single moves of the start only, no sequence is found.
    obj = box(-0.75, 0.6, 0.75, 0.9)
    plan = reconfigure(W, HOOK, obj, replace(S, max_joint_moves=8))
    assert plan.case == 4 and not plan.found and "budget" in plan.reason


def test_case4_needs_the_object_inside_the_hull():
    plan = reconfigure(W, UP, box(-0.1, 2.9, 0.1, 3.1), S)
    assert not plan.found and "inside" in plan.reason


# ----------------------------------------------------------------------------- verification and eq. (5)
def test_verification_rejects_approach_and_sliding():
    pieces = robot_pieces(W, UP)
    assert verify_direction(pieces, box(-0.1, 2.9, 0.1, 3.1), np.array([0.0, 1.0])) <= 0   # toward it
    # Object touching link 1 of arm 1 from outside: sliding along the link keeps the contact.
    side = box(-1.3, 0.5, -1.0, 0.8)
    assert verify_direction(pieces, side, np.array([0.0, -1.0])) <= 0
    assert verify_direction(pieces, side, np.array([1.0, 0.0])) > 0  # leaving it


def test_retreat_distance_with_joint_only_gamma_by_hand():
    # Gamma without base rotation: near the top it is the disk of radius 1.2 about shoulder (-1, .25)
    # (q1 = pi/2 is admissible), top point (-1, 1.45). Object [-1.1,-.9] x [2, 2.2] straight above:
    # moving down by alpha: dist = 2 + alpha - .25 - 1.2 -> alpha* = eps_A - .55.
    settings = replace(S, eps_A=1.0, include_base_rotation=False)
    obj = box(-1.1, 2.0, -0.9, 2.2)
    alpha, f = retreat_distance(W, UP, obj, DOWN, settings)
    error = swept_domain(W, UP, S.eps_bar, False).error
    assert 0.45 - 1e-7 <= alpha <= 0.45 + error + 1e-6
    gamma = swept_domain(W, UP, S.eps_bar, False).polygon
    for a in np.linspace(alpha, alpha + 3.0, 61):  # eq. (5) holds all the way beyond alpha*
        assert shapely.distance(gamma, affinity.translate(obj, 0.0, a)) >= 1.0 - 1e-7  # = sphere-tracing tol


@pytest.mark.parametrize("state, obj", [(UP, box(-0.2, 1.2, 0.2, 1.6)), (UP, box(-0.2, 0.6, 0.2, 1.0)),
                                        (HOOK, box(-0.75, 0.6, 0.75, 0.9))], ids=["case2", "case3", "case4"])
def test_plan_is_invariant_under_a_rigid_motion_of_the_scene(state, obj):
    # Move base and object together by X = (x 1.5, y -0.7, theta pi/3): the plan must move with them.
    x, y, th = 1.5, -0.7, pi / 3
    moved_obj = affinity.translate(affinity.rotate(obj, th, origin=(0, 0), use_radians=True), x, y)
    moved = RobotState(x, y, th, state.q)
    a, b = plan_retreat(W, state, obj, S), plan_retreat(W, moved, moved_obj, S)
    c, s = np.cos(th), np.sin(th)
    assert (b.case, len(b.joint_setpoints)) == (a.case, len(a.joint_setpoints))
    # Rotated coordinates carry ~1e-15 m of rounding; near-ties between sampled directions could then
    # flip, so directions agree to one sampling step and distances to the Gamma drawing error.
    assert _angle(b.direction, np.array([[c, -s], [s, c]]) @ a.direction) <= ANGLE_STEP + 1e-9
    assert b.distance == pytest.approx(a.distance, abs=swept_domain(W, UP, S.eps_bar, True).error + 1e-6)


def test_joint_move_check_resolves_a_close_object():
    # Object 3 mm right of arm 1's links (x = -1 + .003): turning arm 1 left (q1 up, CCW) moves away
    # and must be accepted although the gap is below the 1 cm sub-step; turning it right must not.
    #   o|[O]   .   o
    #   ||[O]       |
    from components.geometry.planning import move_is_safe
    obj = box(-0.997, 0.5, -0.8, 1.4)
    away = ((pi / 2 + 0.1, 0.0), (pi / 2, 0.0))
    toward = ((pi / 2 - 0.1, 0.0), (pi / 2, 0.0))
    assert move_is_safe(W, UP, away, 1, 1, obj)
    assert not move_is_safe(W, UP, toward, 1, 1, obj)
    assert not move_is_safe(W, UP, ((pi / 2, -0.1), (pi / 2, 0.0)), 1, 2, obj)  # link 2 tips into it
