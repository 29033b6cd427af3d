"""kinegrade.reference: the trusted kinematics solver behind every answer key.

Pure math, no I/O, radians, numpy arrays, one argument order (screws, home, angles).
Twists and PoE Jacobians are ``[ω; v]`` (Modern Robotics); the geometric DH
Jacobian is ``[v; ω]`` at the tool origin in base axes (RVC ``jacob0``).
"""

from .analytic_ik import ik_planar_2r, ik_planar_3r, ik_spherical_wrist, wrap_angle
from .dh import (
    dh_from_degrees,
    dh_to_poe,
    fk_dh,
    frames_dh,
    geometric_from_space_jacobian,
    jacobian_dh,
    link_transforms,
    transform_from_dh,
)
from .ik import IKIterate, IKResult, ik_body, ik_space, solve_ik
from .poe import (
    body_screws_from_space,
    fk_body,
    fk_jacobian_space_batch,
    fk_space,
    fk_space_batch,
    jacobian_body,
    jacobian_space,
    jacobian_space_batch,
    space_screws_from_body,
)
from .se3 import (
    adjoint,
    exp_rotation,
    exp_twist,
    inverse_transform,
    log_rotation,
    log_transform,
    prismatic_screw,
    revolute_screw,
    screw_from_axis,
    skew,
    so3_to_vec,
    transform_from_rotation_position,
    transform_wrench,
    twist_from_matrix,
    twist_matrix,
)
from .statics import LinkForces, joint_torques, propagate_forces
from .steps import Step
from .velocity import (
    Ellipsoid,
    LinkVelocities,
    SingularityAnalysis,
    is_singular,
    joint_rates,
    manipulability,
    manipulability_ellipsoid,
    max_tip_speed,
    propagate_velocities,
    singularity_analysis,
)

__all__ = [name for name in dir() if not name.startswith("_")]
