"""kinegrade.problems: well-posed, reproducible problem variants built on the reference solver.

>>> from kinegrade import problems
>>> "jacobian-space" in problems.types()
True
>>> inst = problems.generate("jacobian-space", seed=7, joints="RRPR")
>>> inst.part("J_s").answer.shape
(6, 4)
"""

from . import screws, poe, jacobians, dh, velocity, statics, ik  # noqa: F401  (registration, in catalogue order)
from .model import KINDS, MISTAKE_CODES, Instance, Mistake, Part, Tolerance, WorkStep
from .registry import IllPosed, generate, problem_type, resolve_options, types
from .robots import Joint, Robot, named_robot

__all__ = [
    "Instance", "Part", "Mistake", "Tolerance", "WorkStep", "KINDS", "MISTAKE_CODES",
    "generate", "types", "problem_type", "resolve_options", "IllPosed", "Robot", "Joint", "named_robot",
]
