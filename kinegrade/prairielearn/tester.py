"""``kinegrade pl-test COURSE_DIR``: run PrairieLearn questions locally, the way PrairieLearn does.

Each question runs in a fresh process (:mod:`kinegrade.prairielearn.worker`) with
``serverFilesCourse`` on ``sys.path`` and its folder as working directory; for N
variants it checks generate/prepare/parse/grade/test, the ``data`` keys each
phase may change, JSON safety, the scores of correct, wrong, sign-flipped,
shape-mistaken and malformed answers, that typed markup never comes back unescaped,
and that ``test()`` predicts exactly what grading writes (PrairieLearn's comparison). ``info.json`` is
checked against PrairieLearn's strict schema (required and allowed keys, a
valid, unique ``uuid``). Works on questions not written with kinegrade.
"""

from __future__ import annotations

import json
import subprocess
import sys
import uuid as uuidmod
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from pathlib import Path

from .export import INFO_KEYS

REQUIRED = {"uuid", "type", "title", "topic"}


@dataclass(frozen=True)
class QuestionResult:
    qid: str
    variants: int
    checks: int
    failures: tuple

    @property
    def ok(self) -> bool:
        return not self.failures


def find_questions(course: Path) -> list:
    """QIDs: paths under questions/ that hold an info.json (nested folders allowed)."""
    qroot = course / "questions"
    return sorted(str(p.parent.relative_to(qroot)) for p in qroot.rglob("info.json"))


def check_info(course: Path, qids) -> dict:
    """qid → list of info.json problems (strict schema, duplicate uuids)."""
    problems, seen = {}, {}
    for qid in qids:
        errs = []
        path = course / "questions" / qid / "info.json"
        try:
            info = json.loads(path.read_text())
        except json.JSONDecodeError as exc:
            problems[qid] = [f"info.json is not valid JSON ({exc.msg})"]
            continue
        if not isinstance(info, dict):
            problems[qid] = ["info.json is not an object"]
            continue
        missing = REQUIRED - set(info)
        if missing:
            errs.append(f"info.json lacks required {sorted(missing)}")
        unknown = set(info) - INFO_KEYS
        if unknown:
            errs.append(f"info.json has keys PrairieLearn's strict schema rejects: {sorted(unknown)}")
        if info.get("type") not in (None, "v3", "Freeform", "Calculation", "MultipleChoice", "Checkbox", "File", "MultipleTrueFalse"):
            errs.append(f"info.json type {info.get('type')!r} is not a question type")
        try:
            u = str(uuidmod.UUID(str(info.get("uuid"))))
            if u in seen:
                errs.append(f"uuid {u} is also used by {seen[u]}")
                problems[seen[u]].append(f"uuid {u} is also used by {qid}")
            else:
                seen[u] = qid
        except ValueError:
            errs.append(f"uuid {info.get('uuid')!r} is not a UUID")
        for key in ("title", "topic"):
            if key in info and not isinstance(info[key], str):
                errs.append(f"info.json {key} must be a string")
        if "tags" in info and not (isinstance(info["tags"], list) and all(isinstance(t, str) for t in info["tags"])):
            errs.append("info.json tags must be a list of strings")
        problems[qid] = errs
    return problems


def run_question(course: Path, qid: str, variants: int, seed: int, timeout: float) -> QuestionResult:
    cmd = [sys.executable, "-m", "kinegrade.prairielearn.worker", str(course), qid, str(variants), str(seed)]
    try:
        proc = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout, cwd=str(course))
    except subprocess.TimeoutExpired:
        return QuestionResult(qid, 0, 0, (f"timed out after {timeout:g} s",))
    try:
        report = json.loads(proc.stdout.strip().splitlines()[-1])
    except (json.JSONDecodeError, IndexError):
        return QuestionResult(qid, 0, 0, (f"worker crashed (exit {proc.returncode}): {proc.stderr.strip()[-500:]}",))
    return QuestionResult(qid, report["variants"], report["checks"], tuple(report["failures"]))


def check_course(course_dir, variants=20, question=None, seed=1, jobs=2, timeout=None) -> list:
    """Results for every question (or the one named), info.json problems included as failures."""
    course = Path(course_dir).resolve()
    if not (course / "questions").is_dir():
        raise ValueError(f"COURSE_DIR: {str(course_dir)!r} has no questions/ folder")
    qids = find_questions(course)
    if question is not None:
        if question not in qids:
            raise ValueError(f"--question: no question {question!r} in {str(course_dir)!r}")
        qids = [question]
    if not qids:
        raise ValueError(f"COURSE_DIR: no questions (info.json files) under {str(course / 'questions')!r}")
    info = check_info(course, qids)
    timeout = timeout or 60 + 3 * variants
    with ThreadPoolExecutor(max_workers=max(1, jobs)) as pool:
        results = list(pool.map(lambda q: run_question(course, q, variants, seed, timeout), qids))
    return [QuestionResult(r.qid, r.variants, r.checks + 1, tuple(info[r.qid]) + r.failures) for r in results]


def format_table(results) -> str:
    width = max(len(r.qid) for r in results)
    lines = [f"{'question':<{width}}  {'variants':>8}  {'checks':>6}  result"]
    for r in results:
        first = r.failures[0].splitlines()[0] if r.failures else ""
        lines.append(f"{r.qid:<{width}}  {r.variants:>8}  {r.checks:>6}  {'ok' if r.ok else 'FAIL: ' + first}")
    bad = sum(not r.ok for r in results)
    lines.append(f"{len(results) - bad} passed, {bad} failed")
    return "\n".join(lines)
