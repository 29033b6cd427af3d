"""Robots for problems: the one :class:`Robot` model (:mod:`.model`), exact geometry and poses
(:mod:`.exact`), random robots (:mod:`.random`) and the course's named robots (:mod:`.named`)."""

from .exact import (AXES, AXIS_ALIGNED_ROTATIONS, EXACT_DIRECTIONS, exact_angles, exact_point, nice_axis, nice_degrees,
                    nice_link_lengths, nice_rotation, nice_theta, transform)
from .model import Joint, Robot, robot_from_dh
from .named import (ALIASES, NAMED, lecture_ik_6r, lecture_prpr, lecture_rrp, named_robot, planar_2r, planar_3r,
                    puma_560, scara, stanford_arm, ur5)
from .random import general_robot, hand_robot, random_dh_robot

__all__ = ["Joint", "Robot", "robot_from_dh", "AXES", "AXIS_ALIGNED_ROTATIONS", "EXACT_DIRECTIONS", "exact_angles",
           "exact_point", "nice_axis", "nice_degrees", "nice_link_lengths", "nice_rotation", "nice_theta", "transform",
           "ALIASES", "NAMED", "lecture_ik_6r", "lecture_prpr", "lecture_rrp", "named_robot", "planar_2r", "planar_3r",
           "puma_560", "scara", "stanford_arm", "ur5", "general_robot", "hand_robot", "random_dh_robot"]
