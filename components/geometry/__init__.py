"""Geometry of Wang's collision-free strategy (sec. 4.1): domains, admissibility, straight-line retreat.

Plain Python on shapely 2; no FMI. The supervisor builds `RobotGeometry` and
`ObjectGeometry` from FMU parameters once, then per step reads a `RobotState`
and the object pose and calls the functions below.
"""
from components.geometry.admissibility import (AdmissibilityReport, Inequality, check_admissibility,
                                               check_joint_angles, check_link_lengths, shoulder_interval)
from components.geometry.domain import (SweptDomain, approach_direction, distance, end_effectors, grip_points,
                                        object_polygon, robot_domain, robot_hull, robot_object_distance,
                                        robot_pieces, self_contacts, swept_domain)
from components.geometry.model import ObjectGeometry, RobotGeometry, RobotState, parse_outline
from components.geometry.planning import free_domain, plan_retreat, reconfigure
from components.geometry.retreat import (RetreatPlan, RetreatSettings, classify, exit_edges, find_direction,
                                         retreat_distance, verify_direction)


def clearance(geometry, state, object_geom, settings):
    """dist(Gamma(r_co), Sigma_O), the left side of eq. (5), at the base pose of `state` (m)."""
    gamma = swept_domain(geometry, state, settings.eps_bar, settings.include_base_rotation)
    return distance(gamma.polygon, object_geom)


__all__ = [name for name in dir() if not name.startswith("_")]
