"""kinegrade.grader: read what students type, compare like PrairieLearn, and name the mistake.

>>> from kinegrade.grader import grade
>>> from kinegrade.problems import generate
>>> inst = generate("jacobian-space", 1)
>>> grade(inst.part("J_s"), inst.part("J_s").answer.tolist()).score
1.0
"""

from .analytics import summarize
from .answers import grade_answers
from .compare import entries_ok
from .grading import Key, grade, grade_instance, prepare
from .ik import is_empty_set
from .parse import FormatError, Parsed, evaluate, parse_matrix
from .results import NO_ANSWER, Grade, InstanceGrade

__all__ = ["grade", "grade_instance", "grade_answers", "prepare", "Grade", "InstanceGrade", "Key", "NO_ANSWER", "summarize",
           "parse_matrix", "is_empty_set", "evaluate", "FormatError", "Parsed", "entries_ok"]
