"""kinegrade.reference: the trusted kinematics solver behind every answer key.

Pure math, no I/O and no text: numbers in, numbers out; radians; numpy arrays; one argument
order, the robot first and the joint values last (``fk_space(S, M, theta)``, ``fk_dh(chain, q)``).
Twists and PoE Jacobians are ``[ω; v]`` (Modern Robotics); the geometric DH
Jacobian is ``[v; ω]`` at the tool origin in base axes (RVC ``jacob0``).
"""

from .analytic_ik import ik_planar_2r, ik_planar_3r, ik_spherical_wrist
from .dh import (
    DHChain,
    dh_from_degrees,
    dh_to_poe,
    fk_dh,
    frames_dh,
    geometric_from_space_jacobian,
    jacobian_dh,
    link_transforms,
    transform_from_dh,
)
from .ik import IKIterate, IKResult, ik_body, ik_printed, ik_space, solve_ik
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
    project_to_se3,
    revolute_screw,
    rot_x,
    rot_z,
    screw_from_axis,
    skew,
    so3_to_vec,
    transform_from_rotation_position,
    trans_x,
    trans_z,
    transform_wrench,
    twist_from_matrix,
    twist_matrix,
    wrap_angle,
)
from .statics import LinkForces, joint_torques, propagate_forces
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
