"""``kinegrade pl-test COURSE_DIR``: run PrairieLearn questions locally, the way PrairieLearn does.

Each question runs in a fresh process (:mod:`kinegrade.prairielearn.emulator.worker`) with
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

#: The keys PrairieLearn's strict question schema (``schemas/infoQuestion.ts``) allows, written down here apart
#: from the exporter's own list, so the tester checks what PrairieLearn accepts, not what kinegrade writes.
INFO_KEYS = {"uuid", "type", "title", "topic", "tags", "clientFiles", "clientTemplates", "template", "gradingMethod",
             "singleVariant", "showCorrectAnswer", "partialCredit", "options", "externalGradingOptions",
             "workspaceOptions", "dependencies", "sharingSets", "sharePublicly", "shareSourcePublicly", "preferences"}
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
        if "workspaceOptions" in info:
            errs += workspace_options_problems(info["workspaceOptions"])
        if "singleVariant" in info and not isinstance(info["singleVariant"], bool):
            errs.append("info.json singleVariant must be true or false")
        problems[qid] = errs
    return problems


WORKSPACE_KEYS = {"comment", "image", "port", "home", "args", "rewriteUrl", "gradedFiles", "enableNetworking", "environment",
                  "syncIgnore"}


def workspace_options_problems(ws) -> list:
    """What PrairieLearn's schema rejects in ``workspaceOptions`` (image required; port 1..65535; lists of strings)."""
    if not isinstance(ws, dict):
        return ["info.json workspaceOptions must be an object"]
    errs = []
    if set(ws) - WORKSPACE_KEYS:
        errs.append(f"workspaceOptions has keys PrairieLearn's schema rejects: {sorted(set(ws) - WORKSPACE_KEYS)}")
    if not isinstance(ws.get("image"), str) or not ws.get("image"):
        errs.append("workspaceOptions.image (a Docker Hub image) is required")
    port = ws.get("port")
    if port is not None and not (isinstance(port, int) and not isinstance(port, bool) and 1 <= port <= 65535):
        errs.append(f"workspaceOptions.port must be an integer from 1 to 65535; got {port!r}")
    for key in ("home",):
        if key in ws and not isinstance(ws[key], str):
            errs.append(f"workspaceOptions.{key} must be a string")
    graded = ws.get("gradedFiles", [])
    if not (isinstance(graded, list) and all(isinstance(g, str) and g and not g.startswith("/") and ".." not in g.split("/")
                                             for g in graded)):
        errs.append("workspaceOptions.gradedFiles must be a list of relative paths in the home directory")
    return errs


def run_question(course: Path, qid: str, variants: int, seed: int, timeout: float) -> QuestionResult:
    cmd = [sys.executable, "-m", "kinegrade.prairielearn.emulator.worker", str(course), qid, str(variants), str(seed)]
    try:
        proc = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout, cwd=str(course))
    except subprocess.TimeoutExpired:
        return QuestionResult(qid, 0, 0, (f"timed out after {timeout:g} s",))
    try:
        report = json.loads(proc.stdout.strip().splitlines()[-1])
    except (json.JSONDecodeError, IndexError):
        return QuestionResult(qid, 0, 0, (f"worker crashed (exit {proc.returncode}): {proc.stderr.strip()[-500:]}",))
    return QuestionResult(qid, report["variants"], report["checks"], tuple(report["failures"]))


CI_KEYS = {"comment", "uuid", "longName", "shortName", "timezone", "allowIssueReporting", "selfEnrollment", "hideInEnrollPage",
           "userRoles", "publishing", "allowAccess", "groupAssessmentsBy", "shareSourcePublicly", "studentLabels"}
ASSESSMENT_REQUIRED = {"uuid", "type", "title", "set", "number"}


def check_assessments(course: Path, qids) -> list:
    """QuestionResults for every course instance and assessment: required keys, types, question ids that exist."""
    results, seen = [], {}
    for info in sorted((course / "courseInstances").glob("*/infoCourseInstance.json")):
        rel = str(info.relative_to(course))
        errs = []
        try:
            ci = json.loads(info.read_text())
            if not isinstance(ci, dict):
                raise ValueError("not an object")
        except (ValueError, json.JSONDecodeError) as exc:
            results.append(QuestionResult(rel, 0, 1, (f"not a JSON object ({exc})",)))
            continue
        for key in ("uuid", "longName"):
            if not isinstance(ci.get(key), str):
                errs.append(f"{rel}: '{key}' is required (a string)")
        if set(ci) - CI_KEYS:
            errs.append(f"{rel}: keys PrairieLearn's strict schema rejects: {sorted(set(ci) - CI_KEYS)}")
        results.append(QuestionResult(rel, 0, 1, tuple(errs)))
        for a in sorted(info.parent.glob("assessments/**/infoAssessment.json")):
            arel = str(a.relative_to(course))
            errs = []
            try:
                data = json.loads(a.read_text())
            except json.JSONDecodeError as exc:
                results.append(QuestionResult(arel, 0, 1, (f"not valid JSON ({exc.msg})",)))
                continue
            missing = ASSESSMENT_REQUIRED - set(data)
            if missing:
                errs.append(f"lacks required {sorted(missing)}")
            if data.get("type") not in ("Homework", "Exam"):
                errs.append(f"type {data.get('type')!r} is not Homework or Exam")
            for key in ("title", "set", "number"):
                if key in data and not isinstance(data[key], str):
                    errs.append(f"'{key}' must be a string")
            u = str(data.get("uuid"))
            if u in seen:
                errs.append(f"uuid {u} is also used by {seen[u]}")
            seen[u] = arel
            if "allowAccess" in data and "accessControl" in data:
                errs.append('cannot use both "allowAccess" and "accessControl"')
            for z, zone in enumerate(data.get("zones", [])):
                for q in zone.get("questions", []):
                    ids = [q.get("id")] if "id" in q else [alt.get("id") for alt in q.get("alternatives", [])]
                    for qid in ids:
                        if qid not in qids:
                            errs.append(f"zone {z + 1}: question {qid!r} does not exist under questions/")
                    for pk in ("points", "autoPoints", "maxPoints", "maxAutoPoints"):
                        v = q.get(pk)
                        if v is not None and not (isinstance(v, (int, float)) and v >= 0 or isinstance(v, list)):
                            errs.append(f"zone {z + 1}: {pk} {v!r} is not a non-negative number")
            results.append(QuestionResult(arel, 0, 1, tuple(errs)))
    return results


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
    out = [QuestionResult(r.qid, r.variants, r.checks + 1, tuple(info[r.qid]) + r.failures) for r in results]
    return out + (check_assessments(course, set(find_questions(course))) if question is None else [])


def format_table(results) -> str:
    width = max(len(r.qid) for r in results)
    lines = [f"{'question':<{width}}  {'variants':>8}  {'checks':>6}  result"]
    for r in results:
        first = r.failures[0].splitlines()[0] if r.failures else ""
        lines.append(f"{r.qid:<{width}}  {r.variants:>8}  {r.checks:>6}  {'ok' if r.ok else 'FAIL: ' + first}")
    bad = sum(not r.ok for r in results)
    lines.append(f"{len(results) - bad} passed, {bad} failed")
    return "\n".join(lines)
