"""kinegrade.grader: read what students type, compare like PrairieLearn, and name the mistake.

>>> from kinegrade.grader import grade
>>> from kinegrade.problems import generate
>>> inst = generate("jacobian-space", 1)
>>> grade(inst.part("J_s"), inst.part("J_s").answer.tolist()).score
1.0
"""

from .analytics import summarize
from .compare import all_ok, entries_ok
from .grading import Grade, InstanceGrade, Key, grade, grade_instance, prepare
from .parse import FormatError, Parsed, evaluate, parse_matrix

__all__ = ["grade", "grade_instance", "prepare", "Grade", "InstanceGrade", "Key", "summarize",
           "parse_matrix", "evaluate", "FormatError", "Parsed", "entries_ok", "all_ok"]
