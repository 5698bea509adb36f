"""(C1) and (C2) of Wang sec. 4.1, eqs. (1)-(4): closed forms against hand values and brute force.

Test robot W (Wang's Fig. 3 with numbers), body frame, y up:

        O=(-1,.25) +-------------------+ O'=(1,.25)      shoulders at the top corners
                   |    base  2 x 0.5  |                 l1 = 0.8, l2 = 0.4 both arms
                   +-------------------+                 w = |O O'| = 2
"""
from math import acos, asin, pi, sqrt

import numpy as np
import pytest
import shapely
from shapely.geometry import LineString, box

from components.errors import ConfigurationError
from components.geometry import RobotGeometry, check_admissibility, check_joint_angles, check_link_lengths
from components.geometry.admissibility import (edge_clearance_angle, heron_s_gamma, shoulder_interval, theta_check,
                                               theta_hat)
from components.interfaces import plant_parameters

W = RobotGeometry(2.0, 0.5, (0.0, 0.0), ((-1.0, 0.25), (1.0, 0.25)), ((0.8, 0.4), (0.8, 0.4)))
EPS_BAR = 0.05
# Angle of the triangle (l1=0.8, h=0.5, l2=0.4) at the shoulder, law of cosines, by hand:
# cos = (0.64 + 0.25 - 0.16) / (2 * 0.8 * 0.5) = 0.9125.
CHECK_W = acos(0.9125)


def test_c1_holds_for_wang_robot():
    report = check_link_lengths(W)
    assert report.ok and report.message == "all constraints hold"
    assert len(report.inequalities) == 3


def test_c1_reports_each_violated_inequality_by_name():
    short = RobotGeometry(2.0, 0.5, (0, 0), ((-1, 0.25), (1, 0.25)), ((0.4, 0.5), (1.1, 0.4)))
    bad = check_link_lengths(short).violated
    # arm 1: l1 = 0.4 > l2 = 0.5 fails; l1 + l1' = 1.5 < w = 2 holds; arm 2: 1.1 > 0.4 holds.
    assert [i.text for i in bad] == ["arm1.link1.length > arm1.link2.length"]
    assert (bad[0].lhs, bad[0].op, bad[0].rhs) == (0.4, ">", 0.5)
    wide = RobotGeometry(2.0, 0.5, (0, 0), ((-1, 0.25), (1, 0.25)), ((1.0, 0.4), (1.1, 0.4)))
    bad = check_link_lengths(wide).violated  # l1 + l1' = 2.1 > w = 2: links 1 and 1' can meet
    assert [i.text for i in bad] == ["arm1.link1.length + arm2.link1.length < w (shoulder distance)"]
    assert "VIOLATED" in check_link_lengths(wide).message


def test_c1_on_plant_defaults_three_equal_links_fails():
    p = {port.name: port.start for port in plant_parameters()}
    g = RobotGeometry.from_parameters(p)
    assert g.n_links == 3 and g.mounts == ((-1.5, 0.0), (1.5, 0.0))
    # 1 > 1 + 1 fails for both arms; 1 + 1 < w = 3 holds.
    assert [i.text for i in check_link_lengths(g).violated] == [
        "arm1.link1.length > arm1.link2.length + arm1.link3.length",
        "arm2.link1.length > arm2.link2.length + arm2.link3.length"]


def test_eq1_eq2_against_law_of_cosines_and_arcsin():
    s, gamma = heron_s_gamma(0.8, 0.4, 0.5)
    assert s == pytest.approx(0.85, abs=1e-15)
    # gamma is the inradius: area / s, area by Heron = sqrt(s (s-a)(s-b)(s-c)).
    assert gamma == pytest.approx(sqrt(0.85 * 0.05 * 0.45 * 0.35) / 0.85, rel=1e-14)
    assert theta_check(0.8, 0.4, 0.5) == pytest.approx(CHECK_W, abs=1e-14)  # double rounding only
    assert theta_hat(0.8, 0.4) == pytest.approx(pi / 2 - asin(0.5), abs=1e-15)


def test_edge_clearance_angle_branches_meet():
    l1, r = 0.8, 0.4
    a_star = sqrt(l1 ** 2 - r ** 2)  # where the nearest edge point leaves the corner
    # continuity at both branch points (the functions are smooth there; 1e-6 from a step of 1e-9 m)
    assert edge_clearance_angle(l1, r, a_star - 1e-9) == pytest.approx(asin(r / l1), abs=1e-6)
    assert edge_clearance_angle(l1, r, l1 - r + 1e-9) == pytest.approx(0.0, abs=1e-3)  # sqrt-type onset
    assert edge_clearance_angle(l1, r, 0.5) == pytest.approx(CHECK_W, abs=1e-14)
    assert edge_clearance_angle(l1, r, 5.0) == asin(0.5)


def test_eq3_interval_for_corner_shoulders_by_hand():
    lo, hi = shoulder_interval(W, 1, EPS_BAR)
    # arm 1 at the top-left corner: outward directions run CCW from +x (top edge) to -y (left edge);
    # top edge long: pi/2 - theta_hat = pi/6; left edge h = 0.5 < sqrt(0.48): the triangle angle.
    assert lo == pytest.approx(pi / 6 + EPS_BAR, abs=1e-14)
    assert hi == pytest.approx(3 * pi / 2 - CHECK_W - EPS_BAR, abs=1e-14)
    lo2, hi2 = shoulder_interval(W, 2, EPS_BAR)  # mirror image: from -y (right edge) to -x (top edge)
    assert lo2 == pytest.approx(-pi / 2 + CHECK_W + EPS_BAR, abs=1e-14)
    assert hi2 == pytest.approx(pi - pi / 6 - EPS_BAR, abs=1e-14)


def _arm_hits_base(g, arm, q1):
    """Brute force: does any link of `arm` meet the base for some q2 on a 0.1-degree grid?"""
    base = box(*g.rect_bounds)
    o = np.array(g.mounts[arm - 1])
    l1, l2 = g.lengths[arm - 1]
    elbow = o + l1 * np.array([np.cos(q1), np.sin(q1)])
    if LineString([o + 1e-12 * (elbow - o), elbow]).intersects(base):
        return True
    phi = q1 + np.radians(np.arange(-1799, 1800) / 10)
    tips = elbow + l2 * np.column_stack((np.cos(phi), np.sin(phi)))
    return bool(np.any(shapely.intersects(shapely.linestrings([[elbow, t] for t in tips]), base)))


@pytest.mark.parametrize("arm", [1, 2])
def test_eq3_bounds_are_where_link2_starts_to_reach_the_base(arm):
    lo, hi = shoulder_interval(W, arm, 0.0)
    # 1e-3 rad inside a bound the reach circle clears the base by >= ~3e-4 m (its distance changes at
    # >= 0.4 m/rad there); the 0.1-degree q2 grid misses the worst direction by <= l2 (1 - cos 0.05 deg)
    # ~ 2e-7 m. So both sides are decided with a wide margin.
    for bound, inward in ((lo, 1), (hi, -1)):
        assert not _arm_hits_base(W, arm, bound + inward * 1e-3)
        assert _arm_hits_base(W, arm, bound - inward * 1e-3)


def test_c2_reports_violated_inequalities():
    ok = check_joint_angles(W, ((pi / 2, 0.3), (pi / 2, -0.3)), EPS_BAR)
    assert ok.ok and len(ok.inequalities) == 6
    bad = check_joint_angles(W, ((0.2, 0.0), (pi / 2, pi - EPS_BAR / 2)), EPS_BAR).violated
    # arm 1: q1 = 0.2 < pi/6 + eps_bar (link 2 could touch the top edge); arm 2: q2 folds back (eq. 4).
    assert [(i.source, i.text) for i in bad] == [("eq. (3)", "arm1.q1 > lower bound"),
                                               ("eq. (4)", "|arm2.q2| < pi - eps_bar")]
    assert bad[0].lhs == pytest.approx(0.2) and bad[0].rhs == pytest.approx(pi / 6 + EPS_BAR)
    # q1 is compared modulo 2 pi: 0.2 + 2 pi is the same violation.
    again = check_joint_angles(W, ((0.2 + 2 * pi, 0.0), (pi / 2, 0.0)), EPS_BAR).violated
    assert [i.text for i in again] == ["arm1.q1 > lower bound"]
    upper = check_admissibility(W, ((pi / 2, 0.0), (pi - pi / 6, 0.0)), EPS_BAR).violated
    assert [i.text for i in upper] == ["arm2.q1 < upper bound"]


def test_c2_needs_the_shoulder_on_the_base_outline():
    off = RobotGeometry(2.0, 0.5, (0, 0), ((-1.2, 0.25), (1, 0.25)), ((0.8, 0.4), (0.8, 0.4)))
    with pytest.raises(ConfigurationError, match=r"base\.mount1"):
        check_joint_angles(off, ((pi / 2, 0), (pi / 2, 0)), EPS_BAR)


def test_edge_mounted_shoulder_of_plant_defaults():
    g = RobotGeometry(3.0, 1.0, (0, 0), ((-1.5, 0.0), (1.5, 0.0)), ((1.0, 0.5), (1.0, 0.5)))
    lo, hi = shoulder_interval(g, 2, 0.0)
    # Right edge, shoulder at its middle: edge parts of a = 0.5 each way, l1 - r = 0.5 = a: psi = 0,
    # so the whole outer half plane -pi/2 < q1 < pi/2 is admissible.
    assert (lo, hi) == (pytest.approx(-pi / 2, abs=1e-12), pytest.approx(pi / 2, abs=1e-12))
