"""kinegrade.problems: well-posed, reproducible problem variants built on the reference solver.

>>> from kinegrade import problems
>>> "jacobian-space" in problems.types()
True
>>> inst = problems.generate("jacobian-space", seed=7, joints="RRPR")
>>> inst.part("J_s").answer.shape
(6, 4)
>>> "J_s" in inst.student_view().to_dict()["given"]
False
"""

from . import catalogue  # noqa: F401  (registers the problem types)
from .instance import Instance, KeyView, Slot, StudentView
from .model import KINDS, MISTAKE_CODES, Choice, Figure, Frame, IKCheck, Kind, Mistake, Part, Step
from .tolerance import Tolerance, ToleranceMode
from .registry import IllPosed, generate, problem_type, resolve_options, types
from .robots import Joint, Robot, named_robot

__all__ = [
    "Instance", "Part", "Mistake", "Tolerance", "ToleranceMode", "Step", "Kind", "Frame", "Choice", "IKCheck", "Figure", "Slot",
    "StudentView", "KeyView", "KINDS", "MISTAKE_CODES",
    "generate", "types", "problem_type", "resolve_options", "IllPosed", "Robot", "Joint", "named_robot",
]
