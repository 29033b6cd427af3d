"""Grading results: one part's :class:`Grade`, one instance's :class:`InstanceGrade`, serialised per target."""

from __future__ import annotations

from dataclasses import dataclass, field


@dataclass(frozen=True)
class Grade:
    """The grade of one part.

    Attributes
    ----------
    score : float in [0, 1]
    feedback : str
        One or two sentences for the student.
    diagnosis : str or None
        A mistake code (see ``kinegrade.problems.model.MISTAKE_CODES``) or None.
    format_error : str or None
        Why the input could not be read; such a submission is invalid, not wrong.
    details : dict
        Per entry / column / solution results.
    """

    score: float
    feedback: str
    diagnosis: str | None = None
    format_error: str | None = None
    details: dict = field(default_factory=dict)

    @property
    def valid(self) -> bool:
        return self.format_error is None

    def to_dict(self) -> dict:
        return {"score": self.score, "feedback": self.feedback, "diagnosis": self.diagnosis,
                "format_error": self.format_error, "details": self.details}


def shape_text(a):
    return "×".join(str(x) for x in a.shape)


def fmt_cols(cols):
    cols = [c + 1 for c in cols]
    return ("column " if len(cols) == 1 else "columns ") + ", ".join(map(str, cols[:-1])) + (" and " if len(cols) > 1 else "") + str(cols[-1])


def with_note(text, note):
    return f"{text} {note}" if note else text


def mistake_grade(code: str, feedback: str, credit: dict, own: float | None = None, note=None, details=None) -> "Grade":
    """The grade of an answer diagnosed as ``code``: the share :func:`credited` gives, the feedback, what the
    course said of the share, then ``note``."""
    share, said = credited(code, credit, own)
    return Grade(share, with_note(with_note(feedback, said), note), code, None, details)


def credited(code: str, credit: dict, own: float | None = None) -> tuple:
    """(share, the sentence that says where it came from) for the diagnosis ``code``.

    ``credit`` is the course's (a part's policy, and any credit the caller passed); ``own`` is
    what a named mistake itself carries (else the diagnosis's default). Only a share the course set is said ("transposed: 50% of the
    part's points, as the course set."), so a student sees why a named mistake still earned points.

    Examples
    --------
    >>> credited("transposed", {"transposed": 0.5})
    (0.5, "(transposed: 50% of the part's points, as the course set.)")
    >>> credited("other-ik-branch", {})
    (1.0, '')
    """
    from ..problems.diagnoses import DEFAULT_CREDIT

    if code in credit:
        share = float(credit[code])
        return share, f"({code}: {share * 100:g}% of the part's points, as the course set.)" if share > 0 else ""
    return (float(own), "") if own is not None else (DEFAULT_CREDIT.get(code, 0.0), "")


#: The one wording of a part left blank, in every product.
NO_ANSWER = "No answer was given."


@dataclass(frozen=True)
class InstanceGrade:
    """All parts of one instance: per-part grades and points, and the total.

    One results object, serialised per target: :meth:`to_dict` (JSON) and :meth:`rows`
    (one row per part, for CSV gradebooks); each product writes its own platform's form from
    it (PrairieLearn's ``partial_scores`` in its runtime). :attr:`fraction` is the score every
    output gives: the points earned over the points possible.
    """

    type: str
    seed: int
    grades: dict
    points: dict
    max_points: dict

    @property
    def total(self) -> float:
        return round(sum(self.points.values()), 10)

    @property
    def max_total(self) -> float:
        return float(sum(self.max_points.values()))

    @property
    def fraction(self) -> float:
        """The points earned over the points possible (0 when nothing can be earned)."""
        return self.total / self.max_total if self.max_total else 0.0

    def to_dict(self) -> dict:
        return {"type": self.type, "seed": self.seed, "total": self.total, "max_points": self.max_total,
                "parts": {k: g.to_dict() | {"points": self.points[k], "max_points": self.max_points[k]}
                          for k, g in self.grades.items()}}

    def rows(self) -> list:
        """One plain row per part: part, score, points, max, diagnosis, format error, feedback."""
        return [{"part": name, "score": round(g.score, 4), "points": self.points[name], "max": self.max_points[name],
                 "diagnosis": g.diagnosis or "", "format_error": g.format_error or "", "feedback": g.feedback}
                for name, g in self.grades.items()]
