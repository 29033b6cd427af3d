"""Assignment specs: one TOML file naming the problems, their options and points.

    title = "Homework 3"
    id = "hw3"                          # optional: the assignment id behind every seed (default: from the title)
    course = "ROB 101"                  # optional
    secret = "..."                      # or secret_file = "...", or secret_env = "KINEGRADE_SECRET"
    [[problems]]
    type = "jacobian-space"
    points = 10
    title = "Space Jacobian"            # optional
    [problems.options]                  # optional, per type
    joints = "RRPR"

Per-student seeds are HMAC-SHA256(secret, assignment id, student, problem index):
without the secret nobody can regenerate another student's variant or the key. Exam
versions have seeds of their own (a separate HMAC message), so no student id can
collide with an exam version. Give the spec an ``id`` so that fixing a typo in the
title does not change anyone's problems.
"""

from __future__ import annotations

import hashlib
import hmac
import os
import re
import tomllib
from dataclasses import dataclass, replace
from pathlib import Path

from .model import Instance
from .registry import generate, problem_type, resolve_options

TOP_KEYS = {"title", "id", "course", "secret", "secret_file", "secret_env", "problems"}
PROBLEM_KEYS = {"type", "points", "title", "options", "id"}


@dataclass(frozen=True)
class ProblemSpec:
    """One problem of an assignment."""

    id: str
    type: str
    points: float
    title: str
    options: dict


@dataclass(frozen=True)
class Spec:
    """A validated assignment spec. The secret is kept out of ``repr``."""

    title: str
    course: str
    problems: tuple
    secret: bytes
    slug: str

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
    >>> s = spec_from_dict({"title": "HW", "secret": "s3cret-key", "problems": [{"type": "poe-fk", "points": 5}]})
    >>> s.problems[0].id, s.total_points
    ('p1-poe-fk', 5.0)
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
        pid = item.get("id", f"p{k + 1}-{type_id}")
        if not isinstance(pid, str) or slugify(pid) != pid:
            raise ValueError(f"spec: {where}.id must be lowercase letters, digits and dashes; got {pid!r}")
        if pid in ids:
            raise ValueError(f"spec: {where}.id {pid!r} is used twice")
        ids.add(pid)
        problems.append(ProblemSpec(pid, type_id, float(points), str(item.get("title", pt.title)), options))
    return Spec(title.strip(), course, tuple(problems), secret, assignment)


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


def student_seed(secret: bytes, assignment: str, student: str, index: int) -> int:
    """The seed of one student's variant of one problem: HMAC-SHA256, 63 bits.

    Examples
    --------
    >>> student_seed(b"course-secret", "hw3", "ada", 0) == student_seed(b"course-secret", "hw3", "ada", 0)
    True
    >>> student_seed(b"course-secret", "hw3", "ada", 0) != student_seed(b"course-secret", "hw3", "bob", 0)
    True
    """
    message = "\x1f".join([assignment, student, str(index)]).encode()
    digest = hmac.new(secret, message, hashlib.sha256).digest()
    return int.from_bytes(digest[:8], "big") >> 1


def exam_seed(secret: bytes, assignment: str, version: int, index: int) -> int:
    """The seed of problem ``index`` of exam version ``version``: an HMAC message of its own kind.

    Examples
    --------
    >>> exam_seed(b"course-secret", "hw3", 1, 0) != student_seed(b"course-secret", "hw3", "version-1", 0)
    True
    """
    message = "\x1f".join(["exam", assignment, str(int(version)), str(index)]).encode()
    digest = hmac.new(secret, message, hashlib.sha256).digest()
    return int.from_bytes(digest[:8], "big") >> 1


def with_points(instance: Instance, points: float) -> Instance:
    """The instance with ``points`` shared equally among its parts."""
    share = points / len(instance.parts)
    return replace(instance, parts=tuple(replace(p, points=share) for p in instance.parts))


def instance_for(spec: Spec, problem_index: int, student: str) -> Instance:
    """The variant of problem ``problem_index`` for ``student``."""
    p = spec.problems[problem_index]
    seed = student_seed(spec.secret, spec.slug, student, problem_index)
    return with_points(generate(p.type, seed, **p.options), p.points)


def instances_for(spec: Spec, student: str) -> list:
    """Every problem of the assignment, as ``student``'s variants."""
    return [instance_for(spec, k, student) for k in range(len(spec.problems))]


def exam_instances(spec: Spec, version: int) -> list:
    """Every problem of the assignment, as exam version ``version`` (1, 2, ...)."""
    out = []
    for k, p in enumerate(spec.problems):
        seed = exam_seed(spec.secret, spec.slug, version, k)
        out.append(with_points(generate(p.type, seed, **p.options), p.points))
    return out


def example_spec_path(name: str) -> Path:
    """The path of a shipped example spec (``demo``, ``screws``, ``poe``, ...)."""
    from importlib.resources import files

    path = Path(str(files("kinegrade.problems").joinpath("specs", f"{name}.toml")))
    if not path.is_file():
        raise ValueError(f"spec: no shipped example {name!r}")
    return path
