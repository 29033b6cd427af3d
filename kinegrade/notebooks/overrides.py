"""An instructor's overrides: a part's points or a student's total, set by hand with a reason, after grading.

    kinegrade notebooks grade SUBMISSIONS --key K --out OUT --overrides overrides.csv

``overrides.csv`` has the columns ``student``, ``part`` (an answer variable such as ``p2_J_s``, or
``total``), ``score`` (points) and ``reason``. It is copied to ``OUT/overrides.csv`` and applied after
every grading from then on (a rerun regrades, then applies it again); a new file replaces it, and one
with its header only removes every override. An override never enters ``results.jsonl``: grades.csv,
the LMS CSVs and each feedback page's header show the adjusted score beside the graded one, with
"adjusted by the instructor: <reason>".
"""

from __future__ import annotations

import csv
import math
from dataclasses import dataclass, replace
from pathlib import Path

from ..files import atomic_write, student_key
from ..grader import Grade
from .untrusted import clean_text

COLUMNS = ("student", "part", "score", "reason")
STORED = "overrides.csv"


@dataclass(frozen=True)
class Override:
    """One line of overrides.csv: ``target`` is an answer variable or ``"total"``."""

    student: str
    target: str
    score: float
    reason: str


def read_overrides(path, key: dict) -> list:
    """The overrides in ``path``, checked against the key (roster, variables, points); every problem reported at once."""
    roster = {student_key(s): s for s in key["roster"]}
    variables = {v: k for v, k, _ in key["students"][key["roster"][0]]["variables"]} if key["roster"] else {}
    tops = [float(p["points"]) for p in key["problems"]]
    out, problems = [], []
    try:
        with open(path, newline="", encoding="utf-8-sig") as fh:
            reader = csv.DictReader(fh)
            fields = [f.strip() for f in reader.fieldnames or []]
            if any(c not in fields for c in COLUMNS):
                raise ValueError(f"--overrides: {str(path)!r} needs the columns {', '.join(COLUMNS)}; got {fields}")
            for row in reader:
                k = reader.line_num
                row = {(a or "").strip(): (b or "").strip() for a, b in row.items() if a is not None}
                sid = roster.get(student_key(row["student"]))
                target = row["part"]
                try:
                    score = float(row["score"])
                except ValueError:
                    score = math.nan
                why = []
                if sid is None:
                    why.append(f"student {row['student']!r} is not on this key's roster")
                if target != "total" and target not in variables:
                    why.append(f"part {target!r} is not an answer variable (one of {', '.join(list(variables)[:6])}, ...) or 'total'")
                if not math.isfinite(score):
                    why.append(f"score {row['score']!r} is not a number")
                elif target in variables and not 0 <= score <= _part_max(key, sid, target, tops):
                    why.append(f"score {score:g} is outside 0..{_part_max(key, sid, target, tops):g}, the part's points")
                elif target == "total" and not 0 <= score <= sum(tops):
                    why.append(f"score {score:g} is outside 0..{sum(tops):g}, the assignment's points")
                if not row["reason"]:
                    why.append("no reason (students see it beside the adjusted score)")
                if why:
                    problems.append(f"line {k}: " + "; ".join(why))
                else:
                    out.append(Override(sid, target, score, clean_text(row["reason"], 300)))
    except FileNotFoundError:
        raise ValueError(f"--overrides: no such file {str(path)!r}") from None
    except UnicodeDecodeError:
        raise ValueError(f"--overrides: {str(path)!r} is not UTF-8 text") from None
    if problems:
        raise ValueError(f"--overrides: {len(problems)} problem{'s' if len(problems) > 1 else ''}:\n  " + "\n  ".join(problems))
    return out


def _part_max(key, sid, variable, tops) -> float:
    """A part's points for this student (from the key's instance), else its problem's."""
    k, name = next((k, n) for v, k, n in key["students"][key["roster"][0]]["variables"] if v == variable)
    parts = (key["students"].get(sid or "", {}).get("instances") or [{}] * len(tops))[k].get("parts", [])
    return next((float(p["points"]) for p in parts if p.get("name") == name), tops[k])


def stored_overrides(out: Path, given, key: dict) -> list:
    """The overrides in force: ``given`` (then kept as ``OUT/overrides.csv``), else the ones kept from an earlier run."""
    kept = Path(out) / STORED
    if given is not None:
        overrides = read_overrides(given, key)  # checked before it replaces anything
        atomic_write(kept, Path(given).read_text(encoding="utf-8-sig"), 0o600)
        return overrides
    return read_overrides(kept, key) if kept.is_file() else []


def apply_overrides(rows: dict, overrides) -> dict:
    """``rows`` with each override applied (copies; the graded rows are not changed)."""
    out = dict(rows)
    for o in overrides:
        r = out[o.student]
        said = f"adjusted by the instructor: {o.target} set to {o.score:g} ({o.reason})"
        if o.target == "total":
            r = replace(r, total_override=o.score, graded_total=r.graded_total if r.graded_total is not None else r.total)
        elif o.target in r.parts:
            p = r.parts[o.target]
            g = Grade(p.max and o.score / p.max, f"{p.grade.feedback} Adjusted by the instructor: {o.reason}.".strip(),
                      p.grade.diagnosis, p.grade.format_error, dict(p.grade.details))
            graded = r.graded_total if r.graded_total is not None else r.total
            r = replace(r, parts=r.parts | {o.target: replace(p, points=o.score, grade=g)}, graded_total=graded)
        else:
            continue  # a part this row has no result for (a missing submission): only the total can be set
        out[o.student] = r.with_notes(said)
    return out
