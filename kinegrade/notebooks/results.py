"""One student's result in a notebook batch: a typed status, the graded parts, and what to say about them.

Every product of the batch reads a :class:`StudentResult`: ``grades.csv`` and the report
(:mod:`.gradebook`), the LMS CSVs (:mod:`.lms`), Gradescope's ``results.json``
(:mod:`.gradescope`) and the feedback page (:mod:`.feedback`). What they decide (an empty LMS
cell or a 0, a row graded again on resume, a notebook shown or not) is decided on
:class:`Status`, never on the wording of a message. Text that came from a student or a kernel
(notes, details, the grader's feedback, which may quote an answer) is cleaned once, here,
where it enters the result; ``results.jsonl`` holds one :meth:`StudentResult.to_json` line per
finished student.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field, replace
from enum import StrEnum

from ..grader import Grade
from .untrusted import clean_text

#: The version of a results.jsonl line; a line of another version is graded again.
FORMAT = 2


class Status(StrEnum):
    """How grading one student ended."""

    OK = "ok"
    NOT_ATTEMPTED = "not attempted"  # the workbook ran, every answer variable still None
    MISSING = "missing submission"  # nothing was handed in
    REJECTED_FILE = "rejected file"  # not a notebook we can run (a link, empty, not JSON, ...): 0
    OTHER_STUDENT = "another student's"  # the workbook made for someone else: 0
    OTHER_KEY = "another key"  # made from another key (the instructor's mix-up): no grade
    KERNEL_FAILED = "kernel failed"  # the kernel died or ran out of time; what was answered before counts
    GRADER_ERROR = "grader error"  # ours: no grade, graded again on the next run

    @property
    def has_grade(self) -> bool:
        """Whether the result is a grade for the LMS (a grader error or another key's workbook is not)."""
        return self not in (Status.GRADER_ERROR, Status.OTHER_KEY)

    @property
    def shows_notebook(self) -> bool:
        """Whether the feedback shows the notebook (not someone else's, nor another version's)."""
        return self not in (Status.OTHER_STUDENT, Status.OTHER_KEY)


@dataclass(frozen=True)
class PartResult:
    """One answer variable's grade: its problem (0-based) and part, points earned and possible."""

    variable: str
    problem: int
    part: str
    points: float
    max: float
    grade: Grade

    @classmethod
    def of(cls, variable: str, problem: int, part: str, points: float, max_points: float, grade: Grade) -> "PartResult":
        """A part's result with the grader's text cleaned (format errors may quote what was typed)."""
        kept = Grade(float(grade.score), clean_text(grade.feedback, 2000), grade.diagnosis,
                     clean_text(grade.format_error, 300) if grade.format_error else None,
                     {"missing": True} if grade.details.get("missing") else {})
        return cls(variable, int(problem), part, float(points), float(max_points), kept)

    def to_dict(self) -> dict:
        g = self.grade
        return {"problem": self.problem, "part": self.part, "points": self.points, "max": self.max, "score": g.score,
                "diagnosis": g.diagnosis, "feedback": g.feedback, "format_error": g.format_error,
                "missing": bool(g.details.get("missing"))}

    @classmethod
    def from_dict(cls, variable: str, d: dict) -> "PartResult":
        grade = Grade(float(d["score"]), str(d["feedback"]), d.get("diagnosis"), d.get("format_error"),
                      {"missing": True} if d.get("missing") else {})
        return cls.of(variable, int(d["problem"]), str(d["part"]), float(d["points"]), float(d["max"]), grade)


@dataclass(frozen=True)
class StudentResult:
    """One roster student's result.

    Attributes
    ----------
    student : str
    status : Status
    detail : str
        What happened, in words, where the status alone does not say it ("total time limit (180 s) in cell 5").
    notes : tuple of str
        Remarks for the instructor and the student (which file was graded, cells that failed, ...).
    parts : dict
        Answer variable (``p1_J_s``) → :class:`PartResult`, in the workbook's order.
    max : float
        The assignment's points.
    sandbox, key, kernel : str
        The sandbox kind, the digest of the key graded against, how the kernel started ("forked", "started").
    policy : str
        The digest of the grading policy the key was made under (credit, tolerances, part points).
    digest : str
        The content hash of the file graded ("" when none was, or it could not be read).
    """

    student: str
    status: Status
    detail: str = ""
    notes: tuple = ()
    parts: dict = field(default_factory=dict)
    max: float = 0.0
    sandbox: str = ""
    key: str = ""
    kernel: str = ""
    seconds: float = 0.0
    policy: str = ""
    digest: str = ""  # the graded file's content hash (:func:`.submissions.file_digest`)
    total_override: float | None = None  # an instructor's total (:mod:`.overrides`; never stored in results.jsonl)
    graded_total: float | None = None  # the total as graded, where an override or a late penalty changed it
    days_late: int | None = None  # days late under the spec's [late] policy (None: on time or not known)

    def __post_init__(self):
        object.__setattr__(self, "status", Status(self.status))
        object.__setattr__(self, "detail", clean_text(self.detail, 300))
        object.__setattr__(self, "notes", tuple(clean_text(n, 300) for n in self.notes)[:50])

    @property
    def total(self) -> float:
        if self.total_override is not None:
            return float(self.total_override)
        return round(sum(p.points for p in self.parts.values()), 10)

    @property
    def text(self) -> str:
        """The status as the gradebook prints it."""
        if self.status == Status.GRADER_ERROR:
            return f"{self.status.value}: {self.detail}" if self.detail else self.status.value
        return self.detail or self.status.value

    def with_notes(self, *notes) -> "StudentResult":
        return replace(self, notes=self.notes + tuple(notes))

    def to_json(self) -> str:
        """One line of results.jsonl."""
        body = {"format": FORMAT, "student": self.student, "status": self.status.value, "detail": self.detail,
                "notes": list(self.notes), "parts": {v: p.to_dict() for v, p in self.parts.items()}, "total": self.total,
                "max": self.max, "sandbox": self.sandbox, "key": self.key, "kernel": self.kernel, "seconds": self.seconds,
                "policy": self.policy, "file_digest": self.digest}
        return json.dumps(body, sort_keys=True, allow_nan=False)

    @classmethod
    def from_json(cls, line: str) -> "StudentResult | None":
        """A line of results.jsonl, or None if it is not one this version wrote (half written, foreign, older)."""
        try:
            d = json.loads(line)
            if not isinstance(d, dict) or d.get("format") != FORMAT or not isinstance(d.get("student"), str):
                return None
            parts = {v: PartResult.from_dict(v, p) for v, p in d["parts"].items()}
            return cls(d["student"], Status(d["status"]), str(d["detail"]), tuple(str(n) for n in d["notes"]), parts,
                       float(d["max"]), str(d["sandbox"]), str(d["key"]), str(d["kernel"]), float(d["seconds"]),
                       str(d.get("policy", "")), str(d.get("file_digest", "")))
        except (ValueError, KeyError, TypeError, AttributeError, RecursionError):
            return None
