"""Domains of Wang sec. 4.1: Sigma_R, co(Sigma_R), Sigma_O, distances, and the swept domain Gamma.

Test robot W (as in test_geometry_admissibility): base 2 x 0.5 about the
centroid, shoulders at the top corners (-1, .25), (1, .25), links 0.8 and 0.4.
"""
from math import hypot, pi

import numpy as np
import pytest
import shapely
from scipy.spatial import cKDTree
from shapely.geometry import Point, box

from components.errors import ConfigurationError
from components.geometry import (ObjectGeometry, RobotGeometry, RobotState, distance, end_effectors, object_polygon,
                                 robot_domain, robot_hull, robot_object_distance, self_contacts, shoulder_interval,
                                 swept_domain)
from components.geometry.domain import sound_buffer
from components.interfaces import plant_parameters

W = RobotGeometry(2.0, 0.5, (0.0, 0.0), ((-1.0, 0.25), (1.0, 0.25)), ((0.8, 0.4), (0.8, 0.4)))
EPS_BAR = 0.05
UP = ((pi / 2, 0.0), (pi / 2, 0.0))


def test_from_parameters_and_signals():
    p = {port.name: port.start for port in plant_parameters()}
    g = RobotGeometry.from_parameters(p, clearance=0.05)
    assert (g.width, g.height, g.clearance, g.lengths[0]) == (3.0, 1.0, 0.05, (1.0, 1.0, 1.0))
    obj = ObjectGeometry.from_parameters(p)
    assert obj.outline == ((-0.5, -0.1), (0.5, -0.1), (0.5, 0.1), (-0.5, 0.1))
    assert obj.grips[1] == (0.5, 0.0, pi) and obj.approach == pi / 2
    s = {"base.x": 1.0, "base.y": 2.0, "base.theta": 0.5, **{f"arm{a}.q{k}": 0.1 * k for a in (1, 2) for k in (1, 2)}}
    st = RobotState.from_signals(s, 2)
    assert st.q == ((0.1, 0.2), (0.1, 0.2)) and (st.x, st.y, st.theta) == (1.0, 2.0, 0.5)


@pytest.mark.parametrize("text", ["0,0;1,0", "0,0;1,0;2,0", "a,b;1,0;0,1", "0,0,1;1,0;0,1"])
def test_bad_outline_names_the_parameter(text):
    p = {port.name: port.start for port in plant_parameters()}
    p["object.outline"] = text
    with pytest.raises(ConfigurationError, match=r"object\.outline"):
        ObjectGeometry.from_parameters(p)


def test_nonconvex_outline_becomes_its_hull():
    # An arrow head:  (0,1)        its hull is the triangle (0,0) (2,0) (0,1)... plus (0,0):
    #                 |\           the notch vertex (0.5, 0.25) lies inside and disappears.
    #            (0,0)+-+(2,0)
    obj = ObjectGeometry(((0, 0), (2, 0), (0.5, 0.25), (0, 1)))
    poly = object_polygon(obj, (0.0, 0.0, 0.0))
    assert poly.area == pytest.approx(1.0, abs=1e-15)  # exact binary fractions: only the last bit and poly.equals(shapely.convex_hull(poly))


def test_pieces_and_end_effectors_in_inertial_frame():
    # Base rotated by pi/2 at (2, 1): body +y points along -x of I, so the 'up' arms point to -x.
    st = RobotState(2.0, 1.0, pi / 2, UP)
    tips = end_effectors(W, st)
    # Tolerances 1e-14 m / 1e-12 m2: cos(pi/2) = 6e-17 and sums of a few metres carry ~1e-16 m each.
    # shoulder 1 at body (-1, .25) -> I (2 - .25, 1 - 1); tip 1.2 further along -x.
    assert tips[0] == pytest.approx([1.75 - 1.2, 0.0], abs=1e-14)
    assert tips[1] == pytest.approx([1.75 - 1.2, 2.0], abs=1e-14)
    assert robot_hull(W, st).area == pytest.approx(2.0 * 1.7, abs=1e-12)  # [0.55, 2.25] x [0, 2]


def test_distance_base_to_object_by_hand():
    # I frame:      base [1.75, 2.25] x [0, 2]   object [2.9, 3.1] x [0.9, 1.1]
    #   arms --<  [####]     [O]                 gap = 2.9 - 2.25 = 0.65, arms point away (-x)
    st = RobotState(2.0, 1.0, pi / 2, UP)
    obj = object_polygon(ObjectGeometry(((-0.1, -0.1), (0.1, -0.1), (0.1, 0.1), (-0.1, 0.1))), (3.0, 1.0, 0.0))
    # shapely's distance is exact on the vertices; they carry ~1e-16 m of trig rounding.
    assert robot_object_distance(W, st, obj) == pytest.approx(0.65, abs=1e-12)
    assert distance(robot_domain(W, st), obj) == pytest.approx(0.65, abs=1e-12)
    layered = RobotGeometry(W.width, W.height, W.rect_center, W.mounts, W.lengths, clearance=0.1)
    # The clearance layer is drawn to contain the exact dilation: it may be thicker by 3.1e-4 of itself.
    d = robot_object_distance(layered, st, obj)
    assert 0.55 - 0.1 * 3.1e-4 <= d <= 0.55


def test_distance_link_tip_to_object_by_hand():
    # Arm 1 straight up, tip at (-1, 1.45); object corner at (-0.7, 1.85): distance hypot(0.3, 0.4) = 0.5.
    st = RobotState(0.0, 0.0, 0.0, UP)
    obj = box(-0.7, 1.85, -0.5, 2.0)
    assert robot_object_distance(W, st, obj) == pytest.approx(0.5, abs=1e-12)
    thick = RobotGeometry(W.width, W.height, W.rect_center, W.mounts, W.lengths, link_half_width=0.05)
    # Flat-capped rectangle [-1.05, -0.95] x [.25, 1.45]: nearest corner (-0.95, 1.45) -> hypot(0.25, 0.4).
    assert robot_object_distance(thick, st, obj) == pytest.approx(hypot(0.25, 0.4), abs=1e-12)


def test_sound_buffer_contains_the_exact_disk():
    disk = sound_buffer(Point(0.0, 0.0), 1.0)
    r = np.hypot(*shapely.get_coordinates(disk.exterior).T)
    # Every chord must stay outside radius 1: the chord midpoint radius is r cos(pi/128) >= 1
    # (1e-15: the rounding of a radius near 1).
    assert np.min(r) * np.cos(np.pi / 128) >= 1.0 - 1e-15


def _admissible_samples(g, n, seed=1):
    rng = np.random.default_rng(seed)
    for _ in range(n):
        q = []
        for a in (1, 2):
            lo, hi = shoulder_interval(g, a, EPS_BAR)
            q.append((rng.uniform(lo, hi), rng.uniform(-(pi - EPS_BAR), pi - EPS_BAR)))
        yield tuple(q)


@pytest.mark.parametrize("half_width, clearance", [(0.0, 0.0), (0.03, 0.02)])
@pytest.mark.parametrize("rotation", [False, True])
def test_gamma_contains_every_sampled_admissible_domain(half_width, clearance, rotation):
    g = RobotGeometry(W.width, W.height, W.rect_center, W.mounts, W.lengths, half_width, clearance)
    rng = np.random.default_rng(7)
    for q in _admissible_samples(g, 150):
        theta = rng.uniform(-pi, pi) if rotation else 0.3
        st = RobotState(0.4, -0.2, theta, q)
        gamma = swept_domain(g, RobotState(0.4, -0.2, 0.3, UP), EPS_BAR, rotation).polygon
        # Gamma is built to contain the true set; 1e-9 m covers only the rounding of the transforms.
        assert gamma.buffer(1e-9).covers(robot_domain(g, st))


def test_gamma_is_tight_within_its_error_bound_plus_sampling():
    """Every vertex of Gamma (joint angles only) lies near a point some admissible configuration reaches."""
    gamma = swept_domain(W, RobotState(0.0, 0.0, 0.0, UP), EPS_BAR, False)
    assert gamma.error < 0.025  # N = 2: r eps_bar = 0.02 (folded wedge) + arc and buffer drawing ~1e-4
    step = np.radians(1.5)
    clouds = [shapely.get_coordinates(box(*W.rect_bounds).exterior.segmentize(0.01))]
    for a in (1, 2):
        lo, hi = shoulder_interval(W, a, EPS_BAR)
        o = np.array(W.mounts[a - 1])
        q1, q2, s = np.meshgrid(np.arange(lo, hi, step), np.arange(-(pi - EPS_BAR), pi - EPS_BAR, step),
                                np.linspace(0.0, 1.0, 11), indexing="ij")
        elbow = o + 0.8 * np.stack((np.cos(q1), np.sin(q1)), -1)
        clouds.append((elbow + 0.4 * s[..., None] * np.stack((np.cos(q1 + q2), np.sin(q1 + q2)), -1)).reshape(-1, 2))
        t1, s1 = np.meshgrid(np.arange(lo, hi, step), np.linspace(0.0, 1.0, 21), indexing="ij")
        clouds.append((o + 0.8 * s1[..., None] * np.stack((np.cos(t1), np.sin(t1)), -1)).reshape(-1, 2))
    d, _ = cKDTree(np.vstack(clouds)).query(shapely.get_coordinates(gamma.polygon))
    # Grid resolution: a true point is reached by a grid configuration within step/2 in q1 (moves it
    # <= (l1 + l2) step/2), step/2 in q2 (<= l2 step/2) and half a point spacing along the link (0.02 m;
    # the base outline is sampled at 0.01 m).
    resolution = (1.2 + 0.4) * step / 2 + 0.02
    assert np.max(d) <= gamma.error + resolution


def test_gamma_with_base_rotation_is_the_disk_of_largest_reach():
    st = RobotState(3.0, -1.0, 0.7, UP)
    gamma = swept_domain(W, st, EPS_BAR, True)
    # Farthest point: shoulder direction (165.96 deg from the centroid) is inside arm 1's arc [30+, 245-]
    # deg, so R = |O| + l1 + l2.
    radius = hypot(1.0, 0.25) + 1.2
    r = np.hypot(*(shapely.get_coordinates(gamma.polygon) - [3.0, -1.0]).T)
    # 1e-12 m: rounding of coordinates moved by ~3 m and turned by 0.7 rad.
    assert np.min(r) * np.cos(pi / 128) >= radius - 1e-12
    assert np.max(r) <= radius + gamma.error + 1e-12


def test_self_contacts_names_the_members():
    # The two second links cross like an X above the base (a true crossing, not a collinear overlap):
    #   arm1: q1 = 0.6 -> elbow (-0.34, .70); q2 = -0.4 -> link 2 at +0.2 rad up to (0.05, .78)
    #   arm2: q1 = pi - 0.6 -> elbow (0.34, .70); q2 = 0.4 -> link 2 at pi - 0.2 to (-0.05, .78)
    #   they meet at (0, .77).
    st = RobotState(0.0, 0.0, 0.0, ((0.6, -0.4), (pi - 0.6, 0.4)))
    assert self_contacts(W, st) == (("arm1.link2", "arm2.link2"),)
    assert self_contacts(W, RobotState(0.0, 0.0, 0.0, UP)) == ()


@pytest.mark.parametrize("field, value, culprit", [("lengths", ((0.8, -0.4), (0.8, 0.4)), "arm1.link2.length"),
                                                   ("width", 0.0, "base.width"),
                                                   ("height", float("nan"), "base.height")])
def test_bad_robot_geometry_names_the_parameter(field, value, culprit):
    kwargs = dict(width=2.0, height=0.5, rect_center=(0, 0), mounts=W.mounts, lengths=W.lengths)
    kwargs[field] = value
    with pytest.raises(ConfigurationError, match=culprit.replace(".", r"\.")):
        RobotGeometry(**kwargs)


def test_clearance_of_gamma_by_hand():
    # Gamma with base rotation is the disk of radius R about the centroid; object 3 m to the right.
    from components.geometry import clearance
    radius = hypot(1.0, 0.25) + 1.2
    obj = box(3.0, -0.1, 3.2, 0.1)
    gamma = swept_domain(W, RobotState(0.0, 0.0, 0.0, UP), EPS_BAR, True)
    c = clearance(W, RobotState(0.0, 0.0, 0.0, UP), obj, EPS_BAR)
    assert 3.0 - radius - gamma.error <= c <= 3.0 - radius  # a lower bound, short by at most the error


def test_gamma_covers_an_inadmissible_robot_with_its_reach_disk():
    # Plant defaults (Zhao): three 1 m links violate (C1), so no q1 is admissible; Gamma falls back to
    # the whole reach disk and still contains the robot in any configuration.
    p = {port.name: port.start for port in plant_parameters()}
    g = RobotGeometry.from_parameters(p)
    gamma = swept_domain(g, RobotState(0.0, 0.0, 0.0, ((0,) * 3,) * 2), EPS_BAR, False).polygon
    rng = np.random.default_rng(3)
    for _ in range(50):
        q = tuple(tuple(rng.uniform(-pi, pi, 3)) for _ in range(2))
        assert gamma.buffer(1e-9).covers(robot_domain(g, RobotState(0.0, 0.0, 0.0, q)))
