"""Assignment specs: one TOML file naming the problems, their options and points.

    title = "Homework 3"
    id = "hw3"                          # optional: the assignment id behind every seed (default: from the title)
    course = "ROB 101"                  # optional
    secret = "..."                      # or secret_file = "...", or secret_env = "KINEGRADE_SECRET"
    [[problems]]
    type = "jacobian-space"
    points = 10
    id = "space-jacobian"               # optional: the problem's stable id (default: its type)
    title = "Space Jacobian"            # optional
    [problems.options]                  # optional, per type
    joints = "RRPR"
    [problems.grading]                  # optional: the course's policy for this problem (over a top [grading])
    credit = { transposed = 0.5 }       # the share of a part's points a named mistake earns
    tolerance = { sigfig = 3 }          # or { rtol, atol }, { decdig }, per part { J_s = { sigfig = 3 } }
    parts = { J_s = 10 }                # points per part (they add up to the problem's points)
    [prairielearn]                      # optional: how the assessment appears in PrairieLearn
    type = "Homework"                   # or "Exam"
    set = "Homework"                    # the assessment set (default: the type)
    number = "3"                        # the assessment's number in its set (default: "1")
    course_instance = "Fall2026"        # the course instance folder (default: "Kinegrade")
    release = "2026-09-01T00:00:01"     # optional release date (default: the day of the export), and due date
    due = "2026-09-15T23:59:59"
    timezone = "America/Chicago"        # the course instance's time zone (default: UTC)
    self_enrollment = false             # students enroll themselves (default: no, the staff adds them)
    attempts = 3                        # attempts per question in an Exam (default: 1)
    workbook = "variables"              # workspace questions graded by the workbook's answer variables in
                                        # PrairieLearn's external grader (default "boxes": the answer boxes)

Per-student seeds are HMAC-SHA256(secret, assignment id, student, problem id):
without the secret nobody can regenerate another student's variant or the key. Exam
versions have seeds of their own (a separate HMAC message), so no student id can
collide with an exam version. Give the spec an ``id`` so that fixing a typo in the
title does not change anyone's problems; reordering the problems does not change them
either (each problem's seed follows its id, not its position).
"""

from __future__ import annotations

import hashlib
import hmac
import os
import re
import tomllib
from dataclasses import dataclass, field
from pathlib import Path

from .instance import Instance
from .deadlines import late_policy
from .policy import GradingPolicy, policy_from_table
from .registry import generate, problem_type, resolve_options

TOP_KEYS = {"title", "id", "course", "secret", "secret_file", "secret_env", "problems", "prairielearn", "paper", "grading",
            "late"}
PAPER_KEYS = {"page_break", "working_space"}
#: Paper defaults: problems flow (a midterm), working space sized by each part's answer.
PAPER_DEFAULTS = {"page_break": "none", "working_space": "auto"}
PL_KEYS = {"type", "set", "number", "course_instance", "release", "due", "timezone", "self_enrollment", "attempts",
           "workbook"}
_DATE = re.compile(r"\d{4}-\d\d-\d\dT\d\d:\d\d:\d\d\Z")
PROBLEM_KEYS = {"type", "points", "title", "options", "id", "working_space", "workspace", "grading"}


@dataclass(frozen=True)
class ProblemSpec:
    """One problem of an assignment."""

    id: str
    type: str
    points: float
    title: str
    options: dict
    working_space: float | None = None  # cm of room for working before each answer box on paper (None: the spec's)
    workspace: bool = False  # PrairieLearn: a Jupyter workspace question
    grading: GradingPolicy = field(default_factory=GradingPolicy)  # the course's credit, tolerances and part points

    def instance(self, seed: int) -> Instance:
        """The variant drawn from ``seed``, worth this problem's points, under its grading policy (as every output takes it)."""
        return self.grading.apply(generate(self.type, seed, **self.options), self.points)


@dataclass(frozen=True)
class Spec:
    """A validated assignment spec. The secret is kept out of ``repr``."""

    title: str
    course: str
    problems: tuple
    secret: bytes
    slug: str
    explicit_id: bool = False
    prairielearn: dict = field(default_factory=lambda: _prairielearn({}))  # its defaults when the spec has no table
    paper: dict = field(default_factory=lambda: dict(PAPER_DEFAULTS))
    late: dict | None = None  # {"due": ISO time with its offset, "penalty_per_day": share, "max_days": int}

    def __repr__(self):
        return f"Spec(title={self.title!r}, course={self.course!r}, problems={len(self.problems)}, secret=<hidden>)"

    @property
    def total_points(self) -> float:
        return float(sum(p.points for p in self.problems))


def slugify(text: str) -> str:
    """A safe folder name: lowercase letters, digits and dashes."""
    slug = re.sub(r"[^a-z0-9]+", "-", text.lower()).strip("-")
    return slug or "assignment"


def _secret(data: dict, base: Path) -> bytes:
    given = [k for k in ("secret", "secret_file", "secret_env") if k in data]
    if len(given) != 1:
        raise ValueError("spec: give exactly one of 'secret', 'secret_file' or 'secret_env' "
                         f"(the course secret that derives per-student seeds); got {given or 'none'}")
    key = given[0]
    value = data[key]
    if not isinstance(value, str) or not value:
        raise ValueError(f"spec: '{key}' must be a non-empty string; got {value!r}")
    if key == "secret":
        secret = value
    elif key == "secret_file":
        path = (base / value).expanduser()
        try:
            secret = path.read_text().strip()
        except OSError as exc:
            raise ValueError(f"spec: secret_file {value!r} cannot be read ({exc.strerror})") from None
    else:
        secret = os.environ.get(value, "")
        if not secret:
            raise ValueError(f"spec: secret_env names {value!r}, but that environment variable is not set")
    if len(secret) < 8:
        raise ValueError("spec: the secret must be at least 8 characters long")
    return secret.encode()


def spec_from_dict(data: dict, base_dir=".") -> Spec:
    """A :class:`Spec` from parsed TOML, with errors naming the bad key or value.

    Examples
    --------
    >>> s = spec_from_dict({"title": "HW", "secret": "s3cret-key", "problems": [{"type": "poe-fk", "points": 5},
    ...                    {"type": "poe-fk", "options": {"form": "body"}}]})
    >>> [p.id for p in s.problems], s.total_points
    (['poe-fk', 'poe-fk-7c3978'], 6.0)
    """
    if not isinstance(data, dict):
        raise ValueError("spec: expected a TOML table at the top level")
    unknown = sorted(set(data) - TOP_KEYS)
    if unknown:
        raise ValueError(f"spec: unknown key {unknown[0]!r}; expected some of {sorted(TOP_KEYS)}")
    title = data.get("title")
    if not isinstance(title, str) or not title.strip():
        raise ValueError("spec: 'title' is required (a non-empty string)")
    course = data.get("course", "")
    if not isinstance(course, str):
        raise ValueError(f"spec: 'course' must be a string; got {course!r}")
    secret = _secret(data, Path(base_dir))
    assignment = data.get("id", slugify(title))
    if not isinstance(assignment, str) or slugify(assignment) != assignment:
        raise ValueError(f"spec: 'id' must be lowercase letters, digits and dashes (it seeds every variant); got {assignment!r}")
    items = data.get("problems")
    if not isinstance(items, list) or not items:
        raise ValueError("spec: 'problems' must be a non-empty list of [[problems]] tables")
    top_policy = policy_from_table("spec: grading", data.get("grading", {}))
    problems, ids = [], set()
    for k, item in enumerate(items):
        where = f"problems[{k}]"
        if not isinstance(item, dict):
            raise ValueError(f"spec: {where} must be a table")
        bad = sorted(set(item) - PROBLEM_KEYS)
        if bad:
            raise ValueError(f"spec: {where}: unknown key {bad[0]!r}; expected some of {sorted(PROBLEM_KEYS)}")
        type_id = item.get("type")
        if not isinstance(type_id, str):
            raise ValueError(f"spec: {where}.type is required (a problem type id; `kinegrade list` shows them)")
        try:
            pt = problem_type(type_id)
        except ValueError as exc:
            raise ValueError(f"spec: {where}.{exc}") from None
        points = item.get("points", 1)
        if isinstance(points, bool) or not isinstance(points, (int, float)) or not points > 0:
            raise ValueError(f"spec: {where}.points must be a positive number; got {points!r}")
        options = item.get("options", {})
        if not isinstance(options, dict):
            raise ValueError(f"spec: {where}.options must be a table")
        try:
            options = resolve_options(type_id, options)
        except ValueError as exc:
            raise ValueError(f"spec: {where}.options: {exc}") from None
        pid = item.get("id")
        if pid is None:  # stable under reordering: from the type, and the options when the type repeats
            pid = type_id
            if pid in ids or any(isinstance(o, dict) and o.get("id") == pid for o in items):
                digest = hashlib.sha256(repr(sorted(options.items())).encode()).hexdigest()[:6]
                pid = f"{type_id}-{digest}"
            if pid in ids:
                raise ValueError(f"spec: {where}: two {type_id} problems with the same options need their own 'id' "
                                 "(each problem's id seeds its variants)")
        if not isinstance(pid, str) or slugify(pid) != pid:
            raise ValueError(f"spec: {where}.id must be lowercase letters, digits and dashes; got {pid!r}")
        if pid in ids:
            raise ValueError(f"spec: {where}.id {pid!r} is used twice")
        ids.add(pid)
        space = item.get("working_space")
        if space is not None:
            _check_working_space(f"{where}.working_space", space)
        workspace = item.get("workspace", False)
        if not isinstance(workspace, bool):
            raise ValueError(f"spec: {where}.workspace must be true or false (a PrairieLearn Jupyter workspace question); "
                             f"got {workspace!r}")
        policy = top_policy.over(policy_from_table(f"spec: {where}.grading", item.get("grading", {})))
        if set(policy.tolerance) - {"*"} or policy.parts:  # part names: the type's, as a variant has them
            names = [q.name for q in generate(type_id, 0, **options).parts]
            policy.check_parts(f"spec: {where}.grading", names, float(points))
        problems.append(ProblemSpec(pid, type_id, float(points), str(item.get("title", pt.title)), options,
                                    None if space is None else float(space), workspace, policy))
    return Spec(title.strip(), course, tuple(problems), secret, assignment, "id" in data, _prairielearn(data.get("prairielearn", {})),
                _paper(data.get("paper", {})), late_policy(data["late"]) if "late" in data else None)


def _paper(table) -> dict:
    """The spec's [paper] table (exams and handouts), validated, with defaults."""
    _check_table("paper", table, PAPER_KEYS)
    out = dict(PAPER_DEFAULTS) | table
    if out["page_break"] not in ("none", "problem"):
        raise ValueError(f"spec: paper.page_break must be 'none' (problems flow) or 'problem' (each on a new page); "
                         f"got {out['page_break']!r}")
    if out["working_space"] != "auto":
        _check_working_space("paper.working_space", out["working_space"], "'auto' (sized by each answer) or ")
    return out


def _check_table(name, table, keys):
    if not isinstance(table, dict):
        raise ValueError(f"spec: {name!r} must be a table")
    bad = sorted(set(table) - keys)
    if bad:
        raise ValueError(f"spec: {name}: unknown key {bad[0]!r}; expected some of {sorted(keys)}")


def _check_working_space(where, value, alternatives=""):
    """Room for working before each answer box, in cm: a number from 0 to 20."""
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not 0 <= value <= 20:
        raise ValueError(f"spec: {where} is the room for working before each answer box: {alternatives}a number of cm "
                         f"from 0 to 20; got {value!r}")


def _is_date(text: str) -> bool:
    """Whether ``text`` (already of the form 2026-09-01T00:00:01) names a real day and time (not 30 February)."""
    import datetime

    try:
        datetime.datetime.fromisoformat(text)
    except ValueError:
        return False
    return True


def _is_time_zone(name) -> bool:
    """Whether ``name`` is an IANA time zone; by its form alone when this machine has no time-zone data."""
    import zoneinfo

    if not isinstance(name, str) or not re.fullmatch(r"[A-Za-z][A-Za-z0-9_+\-]*(/[A-Za-z0-9_+\-]+)*", name):
        return False
    known = zoneinfo.available_timezones()
    return name in known or name == "UTC" or not known


def _prairielearn(table) -> dict:
    """The spec's [prairielearn] table, validated, with defaults."""
    _check_table("prairielearn", table, PL_KEYS)
    kind = table.get("type", "Homework")
    if kind not in ("Homework", "Exam"):
        raise ValueError(f"spec: prairielearn.type must be 'Homework' or 'Exam'; got {kind!r}")
    dates = {k: table[k].isoformat(timespec="seconds") if hasattr(table.get(k), "isoformat") else table.get(k)
             for k in ("release", "due")}  # a TOML date-time, or a string
    out = {"type": kind, "set": table.get("set", kind), "number": table.get("number", "1"),
           "course_instance": table.get("course_instance", "Kinegrade"), **dates,
           "timezone": table.get("timezone", "UTC"), "self_enrollment": table.get("self_enrollment", False),
           "attempts": table.get("attempts", 1), "workbook": table.get("workbook", "boxes")}
    if out["workbook"] not in ("boxes", "variables"):
        raise ValueError(f"spec: prairielearn.workbook must be 'boxes' (the answer boxes are graded) or 'variables' "
                         f"(the workbook's answer variables, in PrairieLearn's external grader); got {out['workbook']!r}")
    if not _is_time_zone(out["timezone"]):
        raise ValueError(f"spec: prairielearn.timezone must be an IANA time zone such as 'America/Chicago' or 'UTC'; "
                         f"got {out['timezone']!r}")
    if not isinstance(out["self_enrollment"], bool):
        raise ValueError(f"spec: prairielearn.self_enrollment must be true or false (default false: students are added "
                         f"by the staff); got {out['self_enrollment']!r}")
    n = out["attempts"]
    if isinstance(n, bool) or not isinstance(n, int) or not 1 <= n <= 20:
        raise ValueError(f"spec: prairielearn.attempts must be a whole number from 1 to 20 (attempts per question in "
                         f"an Exam); got {n!r}")
    for key in ("set", "number", "course_instance"):
        if not isinstance(out[key], str) or not out[key].strip():
            raise ValueError(f"spec: prairielearn.{key} must be a non-empty string; got {out[key]!r}")
    if not re.fullmatch(r"[A-Za-z0-9_-]+", out["course_instance"]):
        raise ValueError(f"spec: prairielearn.course_instance is a folder name (letters, digits, '_', '-'); got {out['course_instance']!r}")
    for key in ("release", "due"):
        if out[key] is not None and (not isinstance(out[key], str) or not _DATE.match(out[key]) or not _is_date(out[key])):
            raise ValueError(f"spec: prairielearn.{key} must be a date like '2026-09-01T00:00:01'; got {out[key]!r}")
    return out


def load_spec(path) -> Spec:
    """Read and validate a TOML spec file."""
    path = Path(path)
    try:
        text = path.read_text()
    except FileNotFoundError:
        raise ValueError(f"SPEC: no such file {str(path)!r}") from None
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ValueError(f"SPEC: {str(path)!r} is not valid TOML ({exc})") from None
    return spec_from_dict(data, path.parent)


def student_seed(secret: bytes, assignment: str, student: str, problem: str) -> int:
    """The seed of one student's variant of one problem (by the problem's id): HMAC-SHA256, 63 bits.

    Examples
    --------
    >>> student_seed(b"course-secret", "hw3", "ada", "poe-fk") == student_seed(b"course-secret", "hw3", "ada", "poe-fk")
    True
    >>> student_seed(b"course-secret", "hw3", "ada", "poe-fk") != student_seed(b"course-secret", "hw3", "bob", "poe-fk")
    True
    """
    message = "\x1f".join([assignment, student, str(problem)]).encode()
    digest = hmac.new(secret, message, hashlib.sha256).digest()
    return int.from_bytes(digest[:8], "big") >> 1


def exam_seed(secret: bytes, assignment: str, version: int, problem: str) -> int:
    """The seed of a problem of exam version ``version``: an HMAC message of its own kind.

    Examples
    --------
    >>> exam_seed(b"course-secret", "hw3", 1, "poe-fk") != student_seed(b"course-secret", "hw3", "version-1", "poe-fk")
    True
    """
    message = "\x1f".join(["exam", assignment, str(int(version)), str(problem)]).encode()
    digest = hmac.new(secret, message, hashlib.sha256).digest()
    return int.from_bytes(digest[:8], "big") >> 1


def quiz_seed(secret: bytes, assignment: str, variant: int, problem: str) -> int:
    """The seed of variant ``variant`` of a problem in an LMS quiz bank (Moodle): a message of its own kind.

    Examples
    --------
    >>> quiz_seed(b"course-secret", "hw3", 1, "poe-fk") != exam_seed(b"course-secret", "hw3", 1, "poe-fk")
    True
    """
    message = "\x1f".join(["quiz", assignment, str(int(variant)), str(problem)]).encode()
    digest = hmac.new(secret, message, hashlib.sha256).digest()
    return int.from_bytes(digest[:8], "big") >> 1


def instance_for(spec: Spec, problem_index: int, student: str) -> Instance:
    """The variant of problem ``problem_index`` for ``student``."""
    p = spec.problems[problem_index]
    return p.instance(student_seed(spec.secret, spec.slug, student, p.id))


def instances_for(spec: Spec, student: str) -> list:
    """Every problem of the assignment, as ``student``'s variants."""
    return [instance_for(spec, k, student) for k in range(len(spec.problems))]


def exam_instances(spec: Spec, version: int) -> list:
    """Every problem of the assignment, as exam version ``version`` (1, 2, ...)."""
    return [p.instance(exam_seed(spec.secret, spec.slug, version, p.id)) for p in spec.problems]


def quiz_instance(spec: Spec, problem_index: int, variant: int) -> Instance:
    """Variant ``variant`` (1, 2, ...) of problem ``problem_index`` in a quiz bank."""
    p = spec.problems[problem_index]
    return p.instance(quiz_seed(spec.secret, spec.slug, variant, p.id))


def example_spec_path(name: str) -> Path:
    """The path of a shipped example spec (``demo``, ``screws``, ``poe``, ...)."""
    from importlib.resources import files

    path = Path(str(files("kinegrade.problems").joinpath("specs", f"{name}.toml")))
    if not path.is_file():
        raise ValueError(f"spec: no shipped example {name!r}")
    return path
