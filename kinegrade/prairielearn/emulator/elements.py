"""PrairieLearn's input elements as its documentation describes them, one class each, PrairieLearn's own shape.

``pl-matrix-input``, ``pl-number-input``, ``pl-integer-input`` and ``pl-multiple-choice``, each with
``prepare``, ``parse``, ``grade`` and ``test`` on a question's ``data``. Written from PrairieLearn's
documented rules and apart from kinegrade's grader on purpose: the tester checks questions against
PrairieLearn's behaviour, not against kinegrade itself.

Examples
--------
>>> [type(e).__name__ for e in elements('<pl-number-input answers-name="x" weight="2"></pl-number-input>')]
['NumberInput']
>>> pl_string_to_2darray("[1 2; 3 4]")[0].tolist(), pl_string_to_2darray("[0.1, 0.2]")[0].shape
([[1.0, 2.0], [3.0, 4.0]], (1, 2))
"""

from __future__ import annotations

import html as htmlmod
import math
import re

import numpy as np

INPUTS = ("pl-matrix-input", "pl-number-input", "pl-integer-input", "pl-matrix-component-input", "pl-string-input",
          "pl-multiple-choice")


class ElementError(Exception):
    """The question's elements are inconsistent (what PrairieLearn refuses to render)."""


def pl_string_to_2darray(s):
    """(array, None) or (None, error) as pl-matrix-input reads a string."""
    s = s.replace("\u2212", "-").strip()
    if not s:
        return None, "Invalid format (the answer is blank)."
    if "[" not in s and "]" not in s:
        try:
            v = float(s)
        except ValueError:
            return None, "Invalid format (not a real number)."
        return (np.array([[v]]), None) if math.isfinite(v) else (None, "Invalid format (not finite).")
    if not (s.startswith("[") and s.endswith("]")):
        return None, "Invalid format (text outside the brackets)."
    inner = s[1:-1]
    if "[" not in inner:
        rows = [r for r in inner.split(";")]
        if len(rows) > 1 and not rows[-1].strip():
            rows = rows[:-1]
        values = []
        for r in rows:
            entries = [e for e in re.split(r"[\s,]+", r.strip()) if e]
            try:
                values.append([float(e) for e in entries])
            except ValueError:
                return None, "Invalid format (an entry is not a number)."
    else:
        if ";" in s:
            return None, "Invalid format (semicolons in Python format)."
        rows = re.findall(r"\[([^\[\]]*)\]", inner)
        if re.sub(r"\[[^\[\]]*\]", "", inner).replace(",", "").strip():
            return None, "Invalid format (unbalanced brackets or text between rows)."
        values = []
        for r in rows:
            entries = [e.strip() for e in r.split(",")]
            try:
                values.append([float(e) for e in entries if e != ""] if r.strip() else [])
            except ValueError:
                return None, "Invalid format (an entry is not a number)."
    if not values or not values[0]:
        return None, "Invalid format (empty matrix)."
    if any(len(v) != len(values[0]) for v in values):
        return None, "Rows of the matrix have different numbers of columns."
    a = np.array(values, dtype=float)
    if not np.isfinite(a).all():
        return None, "Invalid format (entries must be finite)."
    return a, None


def to_json(a):
    return {"_type": "ndarray", "_value": [[float(x) for x in row] for row in np.asarray(a, float)], "_dtype": "float64"}


def from_json(v):
    if isinstance(v, dict) and v.get("_type") == "ndarray":
        return np.atleast_2d(np.array(v["_value"], dtype=float))
    return np.array([[float(v)]])


def typed(a):
    """What a student types for ``a``: a number, or Python's nested lists."""
    a = np.asarray(a, dtype=float)
    if a.size == 0:
        return "none"  # an empty solution set
    if a.shape == (1, 1):
        v = float(a[0, 0])
        return str(int(v)) if v.is_integer() and abs(v) < 1e15 else repr(v)
    return "[" + ", ".join("[" + ", ".join(repr(float(x)) for x in row) + "]" for row in a) + "]"


class Element:
    """One input element: its attributes (``answers-name``, ``weight``, ...) and inner HTML."""

    tag = ""

    def __init__(self, attrs: dict, inner: str = ""):
        self.attrs, self.inner = attrs, inner
        self.name = attrs["answers-name"]
        self.weight = int(attrs.get("weight", 1))

    def prepare(self, data) -> None:
        """Before any submission (after server.py's generate)."""

    def parse(self, data) -> None:
        raw = data["raw_submitted_answers"].get(self.name)
        if raw is None:
            data["format_errors"][self.name] = "No submitted answer."
            return
        value, error = self.read(str(raw))
        if error:
            data["format_errors"][self.name] = error
            data["submitted_answers"][self.name] = None
        else:
            data["submitted_answers"][self.name] = value

    def read(self, raw: str):
        """(value as stored in submitted_answers, None) or (None, the format error)."""
        return raw, None

    def grade(self, data) -> None:
        true, sub = data["correct_answers"].get(self.name), data["submitted_answers"].get(self.name)
        score = 0.0
        if true is not None and sub is not None:
            a, b = from_json(sub), from_json(true)
            if a.shape == b.shape:
                score = float(self.matches(a, b).all())
        data["partial_scores"][self.name] = {"score": score, "weight": self.weight}

    def matches(self, sub, true):
        """Which entries of the submission are right."""
        mode = self.attrs.get("comparison", "relabs")
        if mode == "relabs":
            return np.abs(sub - true) <= float(self.attrs.get("atol", 1e-8)) + float(self.attrs.get("rtol", 1e-2)) * np.abs(true)
        digits = int(self.attrs.get("digits", 2))
        if mode == "sigfig":
            mag = np.where(true == 0, 0.0, np.floor(np.log10(np.abs(np.where(true == 0, 1.0, true)))))
            return np.abs(sub - true) < 0.51 * 10.0 ** (-(digits - 1 - mag))
        return np.abs(sub - true) < 0.51 * 10.0 ** (-digits)

    invalid = "one and a half"

    def wrong(self, a):
        return a + 1000.0 + np.abs(a)

    def test(self, data) -> None:
        """The element's own test(): a correct, incorrect or invalid raw answer and its expected score."""
        true = data["correct_answers"].get(self.name)
        if true is None:
            return
        a, kind = from_json(true), data["test_type"]
        if kind == "correct":
            data["raw_submitted_answers"][self.name] = typed(a)
            data["partial_scores"][self.name] = {"score": 1.0, "weight": self.weight}
        elif kind == "incorrect":
            data["raw_submitted_answers"][self.name] = typed(self.wrong(a))
            data["partial_scores"][self.name] = {"score": 0.0, "weight": self.weight}
        else:
            data["raw_submitted_answers"][self.name] = self.invalid
            data["format_errors"][self.name] = "invalid"


class MatrixInput(Element):
    tag = "pl-matrix-input"
    invalid = "[1, 2"

    def read(self, raw):
        a, err = pl_string_to_2darray(raw)
        return (None, err) if err else (to_json(a), None)


class NumberInput(Element):
    tag = "pl-number-input"

    def read(self, raw):
        text = raw.replace("\u2212", "-").strip()
        try:
            if "/" in text and self.attrs.get("allow-fractions", "true") == "true":
                num, den = text.split("/", 1)
                v = float(num) / float(den)
            else:
                v = float(text)
            if not math.isfinite(v):
                raise ValueError
            return v, None
        except (ValueError, ZeroDivisionError):
            return None, "Invalid format (not a number)."


class IntegerInput(Element):
    tag = "pl-integer-input"

    def read(self, raw):
        text = raw.strip()
        return (int(text), None) if re.fullmatch(r"[+-]?\d+", text) else (None, "Invalid format (not an integer).")

    def matches(self, sub, true):
        return sub == true

    def wrong(self, a):
        return np.round(a + 1000.0 + np.abs(a))


class MultipleChoice(Element):
    """Fixed order: the options keyed a, b, c, ... in document order."""

    tag = "pl-multiple-choice"

    def options(self):
        """(correct, html) of each ``pl-answer``, in document order."""
        return [(attrs.strip().find('correct="true"') >= 0, html.strip())
                for attrs, html in re.findall(r"<pl-answer([^>]*)>(.*?)</pl-answer>", self.inner, re.S)]

    def prepare(self, data):
        """Keyed options in params, the correct one in correct_answers."""
        if self.name in data["correct_answers"]:
            raise ElementError(f"pl-multiple-choice {self.name!r}: duplicate correct_answers variable name (set by server.py)")
        options = self.options()
        if sum(c for c, _ in options) != 1:
            raise ElementError(f"pl-multiple-choice {self.name!r}: expected exactly one correct pl-answer; "
                               f"got {sum(c for c, _ in options)}")
        keyed = [{"key": chr(ord("a") + k), "html": h} for k, (_, h) in enumerate(options)]
        data["params"][self.name] = keyed
        data["correct_answers"][self.name] = next(o for o, (c, _) in zip(keyed, options) if c)

    def keys(self, data):
        return [o["key"] for o in data["params"].get(self.name, [])]

    def parse(self, data):
        raw = data["raw_submitted_answers"].get(self.name)
        if not raw:
            data["format_errors"][self.name] = "No answer was submitted."
        elif raw not in set(self.keys(data)):
            data["format_errors"][self.name] = f"Invalid choice: {htmlmod.escape(str(raw))}"

    def grade(self, data):
        true, sub = data["correct_answers"].get(self.name), data["submitted_answers"].get(self.name)
        data["partial_scores"][self.name] = {"score": float(isinstance(true, dict) and sub == true.get("key")),
                                             "weight": self.weight}

    def test(self, data):
        true, kind = data["correct_answers"].get(self.name), data["test_type"]
        keys = self.keys(data)
        right = true["key"] if isinstance(true, dict) else None
        if kind == "correct" and right:
            data["raw_submitted_answers"][self.name] = right
            data["partial_scores"][self.name] = {"score": 1.0, "weight": self.weight}
        elif kind == "incorrect" and len(keys) > 1:
            data["raw_submitted_answers"][self.name] = next(k for k in keys if k != right)
            data["partial_scores"][self.name] = {"score": 0.0, "weight": self.weight}
        else:
            data["raw_submitted_answers"][self.name] = "0"
            data["format_errors"][self.name] = "INVALID choice"


class OtherInput(Element):
    """An input this emulation does not grade (``pl-string-input``, ``pl-matrix-component-input``): kept as typed, scored 0."""

    def grade(self, data):
        data["partial_scores"][self.name] = {"score": 0.0, "weight": self.weight}

    def test(self, data):
        return None


class Workspace:
    """``pl-workspace``: a submission must carry every required file (``params["_workspace_required_file_names"]``,
    the workspace's graded files that are not globs, set by PrairieLearn before ``prepare``)."""

    tag = "pl-workspace"
    name = "_files"

    def prepare(self, data) -> None:
        pass

    def parse(self, data) -> None:
        required = data["params"].get("_workspace_required_file_names", [])
        submitted = [f.get("name", "") for f in data["submitted_answers"].get("_files", []) if isinstance(f, dict)]
        missing = [r for r in required if r not in submitted]
        if missing:
            data["format_errors"].setdefault("_files", []).append(
                f"The following required files were missing: {', '.join(missing)}")

    def grade(self, data) -> None:
        pass

    def test(self, data) -> None:
        pass


def is_glob(pattern: str) -> bool:
    """Whether a graded-file name is a pattern (fast-glob's dynamic patterns), so PrairieLearn treats it as optional."""
    return any(c in pattern for c in "*?[]{}()!")


ELEMENTS = {cls.tag: cls for cls in (MatrixInput, NumberInput, IntegerInput, MultipleChoice)}


def elements(rendered: str) -> list:
    """The input elements of a rendered question, in document order."""
    out = []
    for m in re.finditer(r"<(pl-[\w-]+)([^>]*)>", rendered):
        tag, attrs = m.group(1), dict(re.findall(r'([\w-]+)\s*=\s*"([^"]*)"', m.group(2)))
        if tag in INPUTS and "answers-name" in attrs:
            inner = ""
            if tag == "pl-multiple-choice":
                end = rendered.find("</pl-multiple-choice>", m.end())
                inner = rendered[m.end():end if end >= 0 else len(rendered)]
            element = ELEMENTS.get(tag, OtherInput)(attrs, inner)
            element.tag = tag
            out.append(element)
        elif tag == "pl-workspace":
            out.append(Workspace())
    return out


def weighted_score(data):
    """The score PrairieLearn gives ``partial_scores``: their weighted mean."""
    ps = data["partial_scores"]
    total = sum(v.get("weight", 1) for v in ps.values())
    return sum(v["score"] * v.get("weight", 1) for v in ps.values()) / total if total else 0.0
