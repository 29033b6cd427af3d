"""The problem-type registry, the reject-and-redraw loop and generic well-posedness checks.

A problem type is a function ``make(rng, **options) -> Draft`` registered under
its public id. It raises :class:`IllPosed` to ask for a redraw; the registry
then draws again from the same generator, so the same (type, options, seed)
always yields the same instance. Every finished draft also passes generic
checks: finite answers, none trivially zero or the identity, no two parts with
the same (or transposed) answer, no given data equal to an answer (or its
transpose), and no named mistake indistinguishable from the right answer. For data that cannot vary (a named robot's fixed M), such a
mistake is dropped after ``FALLBACK_AFTER`` draws instead.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np

from .mistakes import implicit_mistakes
from .instance import Instance
from .model import Figure, Kind, Part

MAX_DRAWS = 1000


class IllPosed(Exception):
    """Raised by a generator when the variant it drew must not be served."""


class GivenLeaksAnswer(IllPosed):
    """The given data holds an asked part (or its transpose): never served."""


class IndistinguishableMistake(IllPosed):
    """A named mistake gives the right answer: redraw, or (fixed data) drop the mistake."""


#: Draws after which a variant whose only flaw is an indistinguishable mistake is
#: served with that mistake removed (named robots and fixed tables cannot change).
FALLBACK_AFTER = 20


@dataclass(frozen=True)
class Option:
    """A problem option: its default, the allowed values (or a check), and what it means."""

    default: object
    choices: tuple | None = None
    kind: type | None = None
    help: str = ""
    aliases: dict = field(default_factory=dict)

    def validate(self, type_id, name, value):
        if isinstance(value, str) and value in self.aliases:
            value = self.aliases[value]
        if self.kind is not None and not isinstance(value, self.kind):
            try:
                value = self.kind(value)
            except (TypeError, ValueError):
                raise ValueError(
                    f"option {name!r} of {type_id}: expected {self.kind.__name__}; got {value!r}"
                ) from None
        if self.choices is not None and value not in self.choices:
            raise ValueError(
                f"option {name!r} of {type_id}: expected one of {list(self.choices)}; got {value!r}"
            )
        return value


@dataclass(frozen=True)
class Draft:
    """What a generator returns: everything of an Instance but its identity.

    ``given`` is the given data exactly as a student receives it.
    """

    given: dict
    statement: str
    parts: list
    steps: list = field(default_factory=list)
    figure: Figure | None = None


@dataclass(frozen=True)
class ProblemType:
    id: str
    title: str
    topic: str
    make: object
    options: dict
    description: str = ""


_REGISTRY: dict[str, ProblemType] = {}


def register(type_id, title, topic, options=None, description=""):
    """Decorator: register ``make(rng, **options) -> Draft`` under ``type_id``."""

    def wrap(make):
        if type_id in _REGISTRY:
            raise RuntimeError(f"problem type {type_id!r} registered twice")
        _REGISTRY[type_id] = ProblemType(type_id, title, topic, make, dict(options or {}), description or (make.__doc__ or "").strip().split("\n")[0])
        return make

    return wrap


def problem_type(type_id: str) -> ProblemType:
    if type_id not in _REGISTRY:
        raise ValueError(f"type: unknown problem type {type_id!r}; `kinegrade list` shows the {len(_REGISTRY)} types")
    return _REGISTRY[type_id]


def types() -> list:
    """The public ids of all problem types, in catalogue order."""
    return list(_REGISTRY)


def resolve_options(type_id: str, options: dict) -> dict:
    """Options with defaults filled in; unknown or bad options raise a ValueError naming them."""
    pt = problem_type(type_id)
    unknown = sorted(set(options) - set(pt.options))
    if unknown:
        known = ", ".join(sorted(pt.options)) or "none"
        raise ValueError(f"option {unknown[0]!r}: not an option of {type_id} (its options: {known})")
    return {name: opt.validate(type_id, name, options.get(name, opt.default)) for name, opt in pt.options.items()}


def _as_seed(seed) -> int:
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise ValueError(f"seed: expected a non-negative integer; got {seed!r}")
    return int(seed)


def generate(type_id: str, seed: int, **options) -> Instance:
    """A well-posed instance of ``type_id`` drawn from ``numpy.random.default_rng(seed)``.

    Examples
    --------
    >>> inst = generate("poe-fk", 3)
    >>> inst.type, [p.name for p in inst.parts]
    ('poe-fk', ['T_sb'])
    >>> generate("poe-fk", 3).to_json() == inst.to_json()
    True
    """
    return generate_with_reasons(type_id, seed, **options)[0]


def generate_with_reasons(type_id: str, seed: int, **options) -> tuple:
    """(instance, reasons): :func:`generate`, and why each rejected draw before it was redrawn.

    Examples
    --------
    >>> inst, reasons = generate_with_reasons("ik-planar-2r", 0)
    >>> inst.type, all(isinstance(r, str) for r in reasons)
    ('ik-planar-2r', True)
    """
    pt = problem_type(type_id)
    seed = _as_seed(seed)
    opts = resolve_options(type_id, options)
    rng = np.random.default_rng(seed)
    reasons = []
    fallback = None
    for attempt in range(MAX_DRAWS):
        try:
            draft = pt.make(rng, **opts)
            check_draft(draft)
        except IllPosed as exc:
            reasons.append(str(exc))
            if fallback is None and isinstance(exc, IndistinguishableMistake):
                fallback = draft
            if fallback is not None and attempt + 1 >= FALLBACK_AFTER:
                draft = prune_indistinguishable(fallback)
                try:
                    check_draft(draft)
                except IllPosed:
                    fallback = None
                    continue
                return _instance(pt, type_id, seed, opts, draft), reasons
            continue
        return _instance(pt, type_id, seed, opts, draft), reasons
    common = max(set(reasons), key=reasons.count)
    raise ValueError(f"{type_id}: no well-posed variant in {MAX_DRAWS} draws with options {opts} (most often: {common})")


def _instance(pt, type_id, seed, opts, draft):
    return Instance(type_id, seed, opts, dict(draft.given), draft.statement, tuple(draft.parts), tuple(draft.steps),
                    draft.figure, pt.title, pt.topic)


def prune_indistinguishable(draft: Draft) -> Draft:
    """The draft without the mistakes that give the right answer, or the answer of another code's
    mistake (fixed data: nothing to redraw, so the diagnosis that cannot be told apart goes)."""
    parts = []
    for p in draft.parts:
        kept = []
        for m in p.mistakes:
            implied = implicit_mistakes(p.kind, p.answer, ())
            if _close(m.answer, p.answer, p) or any(o.code != m.code and _close(m.answer, o.answer, p) for o in kept + implied):
                continue
            kept.append(m)
        parts.append(replace(p, mistakes=tuple(kept)))
    return Draft(draft.given, draft.statement, parts, draft.steps, draft.figure)


def _close(a, b, part: Part) -> bool:
    if a.shape != b.shape:
        return False
    tol = part.tolerance
    return bool(np.all(np.abs(a - b) <= tol.atol + max(tol.rtol, 1e-3) * np.abs(b)))


def check_draft(draft: Draft) -> None:
    """Generic well-posedness; raises IllPosed."""
    parts = draft.parts
    if not parts:
        raise IllPosed("no parts")
    for p in parts:
        a = p.answer
        if not np.isfinite(a).all():
            raise IllPosed(f"{p.name}: non-finite answer")
        if p.kind.is_number or p.kind == Kind.JOINT_ANGLE_SET:
            continue
        if np.abs(a).max() < 1e-9:
            raise IllPosed(f"{p.name}: answer is zero")
        if a.shape[0] == a.shape[1] and a.shape[0] > 1 and np.abs(a - np.eye(a.shape[0])).max() < 1e-9:
            raise IllPosed(f"{p.name}: answer is the identity")
        for m in p.mistakes:
            if _close(m.answer, a, p):
                raise IndistinguishableMistake(f"{p.name}: mistake {m.code} gives the right answer")
        every = list(p.mistakes) + implicit_mistakes(p.kind, a)
        for k, m in enumerate(every):
            for other in every[:k]:
                if m.code != other.code and _close(m.answer, other.answer, p):
                    raise IndistinguishableMistake(f"{p.name}: mistakes {other.code} and {m.code} give the same answer")
    for i, p in enumerate(parts):
        for q in parts[:i]:
            if p.kind == Kind.CHOICE or q.kind == Kind.CHOICE:
                continue
            if _close(p.answer, q.answer, p) or _close(q.answer, p.answer, q):
                raise IllPosed(f"parts {q.name} and {p.name} have the same answer")
            if p.answer.shape == q.answer.shape[::-1] and _close(p.answer.T, q.answer, q):
                raise IllPosed(f"parts {q.name} and {p.name} are each other's transpose")
            if p.kind == q.kind == Kind.TRANSFORM and _close(np.linalg.inv(p.answer), q.answer, q):
                raise IllPosed(f"parts {q.name} and {p.name} are each other's inverse")
    check_given(draft)


def _numbers(value):
    """The given value as a flat float array, or None when it is not numeric data."""
    if isinstance(value, (str, bool)) or value is None:
        return None
    try:
        a = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        return None
    return a.ravel() if a.size else None


def check_given(draft: Draft) -> None:
    """No given value may equal an asked part or its transpose (``p1_S = S`` must not earn marks)."""
    for name, value in draft.given.items():
        values = [value] if not isinstance(value, dict) else list(value.values())
        for v in values:
            g = _numbers(v)
            if g is None or g.size < 2:
                continue
            for p in draft.parts:
                a = p.answer
                if p.kind.is_number or a.size != g.size:
                    continue
                for cand in (a.ravel(), a.T.ravel()):
                    if np.all(np.abs(cand - g) <= 1e-9 + 1e-9 * np.abs(cand)):
                        raise GivenLeaksAnswer(f"given {name!r} equals the answer of part {p.name}")
