"""One question under test, in its own process: ``python -m kinegrade.prairielearn.worker COURSE QID VARIANTS SEED``.

Runs a question's ``server.py`` the way PrairieLearn does: ``serverFilesCourse`` on
``sys.path``, the question folder as working directory, ``random`` and
``numpy.random`` seeded from the variant seed before each phase. For each
variant it runs ``generate``, renders ``question.html``'s mustache, finds the input
elements, runs their ``prepare`` and the question's, then submits correct, wrong,
sign-flipped, shape-mistaken, malformed and markup-carrying answers through the elements'
parsing, ``parse``, the elements' grading and ``grade``, and finally replays ``test()``
for each test type and compares, as PrairieLearn's "Test" button does, *all* of the
expected ``partial_scores``, the ``score`` and the set of ``format_errors`` keys with
what grading produced. Every phase is checked for the ``data`` keys it may change and
for JSON safety, and every message a question writes must be escaped HTML (typed
markup never comes back as markup).

The element emulation (``pl-matrix-input``, ``pl-number-input``, ``pl-integer-input``,
``pl-multiple-choice``) follows PrairieLearn's documented rules and is written apart from
kinegrade's own grader on purpose: it checks our questions against PrairieLearn's
behaviour, not against themselves. Only the standard library and numpy are used, so
questions not written with kinegrade can be tested too.
"""

from __future__ import annotations

import base64
import copy
import html as htmlmod
import importlib.util
import json
import math
import os
import random
import re
import shutil
import subprocess
import sys
import tempfile
import traceback

import numpy as np

ALLOWED = {
    "generate": {"params", "correct_answers"},
    "prepare": {"params", "correct_answers"},
    "parse": {"params", "correct_answers", "submitted_answers", "format_errors", "feedback"},
    "grade": {"params", "correct_answers", "submitted_answers", "format_errors", "feedback", "partial_scores", "score"},
    "test": {"raw_submitted_answers", "partial_scores", "score", "format_errors", "feedback"},
}
INPUTS = ("pl-matrix-input", "pl-number-input", "pl-integer-input", "pl-matrix-component-input", "pl-string-input",
          "pl-multiple-choice")


# --- JSON safety -------------------------------------------------------------------------

def json_problems(x, where="data"):
    """Why ``x`` is not plain JSON (NaN, inf, numpy scalars, tuples, non-string keys), or []."""
    out = []
    if isinstance(x, dict):
        for k, v in x.items():
            if not isinstance(k, str):
                out.append(f"{where}: key {k!r} is not a string")
            out += json_problems(v, f"{where}.{k}")
    elif isinstance(x, list):
        for i, v in enumerate(x):
            out += json_problems(v, f"{where}[{i}]")
    elif type(x) is float:
        if not math.isfinite(x):
            out.append(f"{where}: {x!r} is not allowed in JSON")
    elif x is None or type(x) in (bool, int, str):
        pass
    else:
        out.append(f"{where}: {type(x).__module__}.{type(x).__name__} is not plain JSON")
    return out[:5]


# --- mustache (the subset PrairieLearn questions use) -----------------------------------

def _lookup(stack, name):
    if name == ".":
        return stack[-1]
    for ctx in reversed(stack):
        value, ok = ctx, True
        for part in name.split("."):
            if isinstance(value, dict) and part in value:
                value = value[part]
            else:
                ok = False
                break
        if ok:
            return value
    return None


_SECTION = re.compile(r"\{\{([#^])\s*([\w.]+)\s*\}\}(.*?)\{\{/\s*\2\s*\}\}", re.S)


def render_mustache(template, stack):
    def section(m):
        kind, name, body = m.group(1), m.group(2), m.group(3)
        value = _lookup(stack, name)
        if kind == "^":
            return render_mustache(body, stack) if not value else ""
        if not value:
            return ""
        if isinstance(value, list):
            return "".join(render_mustache(body, stack + [v]) for v in value)
        return render_mustache(body, stack + ([value] if isinstance(value, dict) else []))

    text = _SECTION.sub(section, template)
    text = re.sub(r"\{\{\{\s*([\w.]+)\s*\}\}\}", lambda m: str(_lookup(stack, m.group(1)) or ""), text)
    return re.sub(r"\{\{\s*([\w.]+)\s*\}\}", lambda m: htmlmod.escape(str(v)) if (v := _lookup(stack, m.group(1))) is not None else "", text)


def elements(rendered):
    """The input elements of a rendered question: (tag, attributes, inner HTML)."""
    out = []
    for m in re.finditer(r"<(pl-[\w-]+)([^>]*)>", rendered):
        tag, attrs = m.group(1), dict(re.findall(r'([\w-]+)\s*=\s*"([^"]*)"', m.group(2)))
        if tag in INPUTS and "answers-name" in attrs:
            inner = ""
            if tag == "pl-multiple-choice":
                end = rendered.find("</pl-multiple-choice>", m.end())
                inner = rendered[m.end():end if end >= 0 else len(rendered)]
            out.append((tag, attrs, inner))
    return out


# --- the elements' parsing and grading (PrairieLearn's documented rules) -------------------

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


def _options(inner):
    """pl-multiple-choice's options in document order: (correct, html)."""
    return [(attrs.strip().find('correct="true"') >= 0, html.strip())
            for attrs, html in re.findall(r"<pl-answer([^>]*)>(.*?)</pl-answer>", inner, re.S)]


def element_prepare(data, tag, attrs, inner):
    """pl-multiple-choice's prepare (fixed order): keyed options in params, the correct one in correct_answers."""
    if tag != "pl-multiple-choice":
        return
    name = attrs["answers-name"]
    if name in data["correct_answers"]:
        raise Failure(f"pl-multiple-choice {name!r}: duplicate correct_answers variable name (set by server.py)")
    options = _options(inner)
    if sum(c for c, _ in options) != 1:
        raise Failure(f"pl-multiple-choice {name!r}: expected exactly one correct pl-answer; got {sum(c for c, _ in options)}")
    keyed = [{"key": chr(ord("a") + k), "html": h} for k, (_, h) in enumerate(options)]
    data["params"][name] = keyed
    data["correct_answers"][name] = next(o for o, (c, _) in zip(keyed, options) if c)


def element_parse(data, tag, attrs):
    name = attrs["answers-name"]
    raw = data["raw_submitted_answers"].get(name)
    if tag == "pl-multiple-choice":
        keys = {o["key"] for o in data["params"].get(name, [])}
        if not raw:
            data["format_errors"][name] = "No answer was submitted."
        elif raw not in keys:
            data["format_errors"][name] = f"Invalid choice: {htmlmod.escape(str(raw))}"
        return
    if raw is None:
        data["format_errors"][name] = "No submitted answer."
        return
    if tag == "pl-matrix-input":
        a, err = pl_string_to_2darray(str(raw))
        if err:
            data["format_errors"][name] = err
            data["submitted_answers"][name] = None
        else:
            data["submitted_answers"][name] = to_json(a)
    elif tag == "pl-integer-input":
        text = str(raw).strip()
        if re.fullmatch(r"[+-]?\d+", text):
            data["submitted_answers"][name] = int(text)
        else:
            data["format_errors"][name] = "Invalid format (not an integer)."
            data["submitted_answers"][name] = None
    elif tag == "pl-number-input":
        text = str(raw).replace("\u2212", "-").strip()
        try:
            if "/" in text and attrs.get("allow-fractions", "true") == "true":
                num, den = text.split("/", 1)
                v = float(num) / float(den)
            else:
                v = float(text)
            if not math.isfinite(v):
                raise ValueError
            data["submitted_answers"][name] = v
        except (ValueError, ZeroDivisionError):
            data["format_errors"][name] = "Invalid format (not a number)."
            data["submitted_answers"][name] = None


def element_grade(data, tag, attrs):
    name = attrs["answers-name"]
    weight = int(attrs.get("weight", 1))
    true, sub = data["correct_answers"].get(name), data["submitted_answers"].get(name)
    score = 0.0
    if tag == "pl-multiple-choice":
        score = float(isinstance(true, dict) and sub == true.get("key"))
    elif true is not None and sub is not None and tag in ("pl-matrix-input", "pl-number-input", "pl-integer-input"):
        a, b = from_json(sub), from_json(true)
        if a.shape == b.shape:
            mode = attrs.get("comparison", "relabs")
            if tag == "pl-integer-input":
                ok = a == b
            elif mode == "relabs":
                ok = np.abs(a - b) <= float(attrs.get("atol", 1e-8)) + float(attrs.get("rtol", 1e-2)) * np.abs(b)
            else:
                digits = int(attrs.get("digits", 2))
                if mode == "sigfig":
                    mag = np.where(b == 0, 0.0, np.floor(np.log10(np.abs(np.where(b == 0, 1.0, b)))))
                    ok = np.abs(a - b) < 0.51 * 10.0 ** (-(digits - 1 - mag))
                else:
                    ok = np.abs(a - b) < 0.51 * 10.0 ** (-digits)
            score = float(ok.all())
    data["partial_scores"][name] = {"score": score, "weight": weight}


def element_test(data, tag, attrs):
    """The element's own test(): a correct, incorrect or invalid raw answer and its expected score."""
    name = attrs["answers-name"]
    kind = data["test_type"]
    weight = int(attrs.get("weight", 1))
    true = data["correct_answers"].get(name)
    if tag == "pl-multiple-choice":
        keys = [o["key"] for o in data["params"].get(name, [])]
        right = true["key"] if isinstance(true, dict) else None
        if kind == "correct" and right:
            data["raw_submitted_answers"][name] = right
            data["partial_scores"][name] = {"score": 1.0, "weight": weight}
        elif kind == "incorrect" and len(keys) > 1:
            data["raw_submitted_answers"][name] = next(k for k in keys if k != right)
            data["partial_scores"][name] = {"score": 0.0, "weight": weight}
        else:
            data["raw_submitted_answers"][name] = "0"
            data["format_errors"][name] = "INVALID choice"
        return
    if true is None:
        return
    a = from_json(true)
    if kind == "correct":
        data["raw_submitted_answers"][name] = typed(a)
        data["partial_scores"][name] = {"score": 1.0, "weight": weight}
    elif kind == "incorrect":
        data["raw_submitted_answers"][name] = typed(np.round(a + 1000.0 + np.abs(a)) if tag == "pl-integer-input" else a + 1000.0 + np.abs(a))
        data["partial_scores"][name] = {"score": 0.0, "weight": weight}
    else:
        data["raw_submitted_answers"][name] = "[1, 2" if tag == "pl-matrix-input" else "one and a half"
        data["format_errors"][name] = "invalid"


def weighted_score(data):
    ps = data["partial_scores"]
    total = sum(v.get("weight", 1) for v in ps.values())
    return sum(v["score"] * v.get("weight", 1) for v in ps.values()) / total if total else 0.0


# --- running phases ------------------------------------------------------------------------

class Failure(Exception):
    pass


def run_phase(server, phase, data, seed):
    func = getattr(server, phase, None)
    if func is None:
        return None
    before = copy.deepcopy({k: v for k, v in data.items()})
    random.seed(seed)
    np.random.seed(seed % (2 ** 32))
    result = func(data)
    changed = {k for k in set(before) | set(data) if before.get(k) != data.get(k)}
    bad = changed - ALLOWED[phase]
    if bad:
        raise Failure(f"{phase}: changed {sorted(bad)}, which {phase}() may not change")
    if "variant_seed" in changed or "options" in changed:
        raise Failure(f"{phase}: changed the read-only variant_seed or options")
    problems = json_problems(data)
    if problems:
        raise Failure(f"{phase}: data is not JSON-safe: {problems[0]}")
    return result


def submit(server, base, els, raw, seed):
    data = copy.deepcopy(base)
    data.update({"raw_submitted_answers": dict(raw), "submitted_answers": dict(raw), "format_errors": {},
                 "partial_scores": {}, "score": 0.0, "feedback": {}})
    for tag, attrs, _ in els:
        element_parse(data, tag, attrs)
    run_phase(server, "parse", data, seed)
    if data["format_errors"]:
        return data
    for tag, attrs, _ in els:
        element_grade(data, tag, attrs)
    data["score"] = weighted_score(data)
    run_phase(server, "grade", data, seed)
    if not 0.0 <= data["score"] <= 1.0:
        raise Failure(f"grade: score {data['score']} outside [0, 1]")
    if abs(data["score"] - weighted_score(data)) > 1e-9:
        raise Failure(f"grade: score {data['score']:.6g} is not the weighted total of partial_scores ({weighted_score(data):.6g})")
    data["score"] = weighted_score(data)  # as PrairieLearn does after grade()
    return data


def typed(a):
    a = np.asarray(a, dtype=float)
    if a.shape == (1, 1):
        v = float(a[0, 0])
        return str(int(v)) if v.is_integer() and abs(v) < 1e15 else repr(v)
    return "[" + ", ".join("[" + ", ".join(repr(float(x)) for x in row) + "]" for row in a) + "]"


MARKUP = "<svg/onload=alert(1)><b>x</b>"


def submissions(base, els):
    """The answer sets to try: name → raw answer, with the expected outcome."""
    correct, wrong, flipped, shape, malformed, markup = {}, {}, {}, {}, {}, {}
    for tag, attrs, _ in els:
        name = attrs["answers-name"]
        true = base["correct_answers"].get(name)
        if true is None:
            continue
        if tag == "pl-multiple-choice":
            keys = [o["key"] for o in base["params"][name]]
            correct[name] = shape[name] = true["key"]
            wrong[name] = flipped[name] = next((k for k in keys if k != true["key"]), true["key"])
            malformed[name] = markup[name] = "zz"
            continue
        a = from_json(true)
        correct[name] = typed(a)
        wrong[name] = typed(np.round(a + 1000.0 + np.abs(a)))
        flipped[name] = typed(-a - 1.0)
        shape[name] = typed(a.T) if a.shape[1] == 1 and a.shape[0] > 1 else typed(a)
        malformed[name] = "[1, 2" if tag == "pl-matrix-input" else "one and a half"
        markup[name] = f"[{MARKUP}]" if tag == "pl-matrix-input" else MARKUP
    rows_as_columns = bool(base["params"].get("reads_rows_as_columns")) if isinstance(base["params"], dict) else False
    return [("correct", correct, "score == 1"), ("wrong", wrong, "score < 1"), ("sign-flipped", flipped, "score < 1"),
            ("shape", shape, "score == 1" if rows_as_columns else "graded"), ("malformed", malformed, "format error"),
            ("markup", markup, "format error")]


def unescaped_markup(data):
    """Where a message the question wrote would render the student's markup as markup, or None."""
    for where in ("format_errors", "feedback"):
        for name, text in (data.get(where) or {}).items():
            if isinstance(text, str) and ("<svg" in text.lower() or "<b>x</b>" in text):
                return f"{where}[{name!r}]"
    for name, ps in (data.get("partial_scores") or {}).items():
        fb = ps.get("feedback") if isinstance(ps, dict) else None
        if isinstance(fb, str) and ("<svg" in fb.lower() or "<b>x</b>" in fb):
            return f"partial_scores[{name!r}]['feedback']"
    return None


def check_variant(server, question_html, seed, report, workspace=None):
    base = {"params": {}, "correct_answers": {}, "variant_seed": seed, "options": {}}
    run_phase(server, "generate", base, seed)
    rendered = render_mustache(question_html, [base])
    els = elements(rendered)
    if not els:
        raise Failure("question.html has no input elements after rendering")
    for tag, attrs, inner in els:
        element_prepare(base, tag, attrs, inner)
    run_phase(server, "prepare", base, seed)
    if workspace is not None:
        check_workspace(base, *workspace, report)
    for tag, attrs, _ in els:
        if attrs["answers-name"] not in base["correct_answers"] and tag != "pl-string-input":
            raise Failure(f"{tag} {attrs['answers-name']!r} has no correct_answers entry")
        if tag == "pl-matrix-input":
            c = base["correct_answers"][attrs["answers-name"]]
            if not (isinstance(c, dict) and c.get("_type") == "ndarray" and len(np.shape(c["_value"])) == 2):
                raise Failure(f"correct_answers[{attrs['answers-name']!r}] is not a 2-D ndarray encoding")
    for label, raw, expect in submissions(base, els):
        if not raw:
            continue
        data = submit(server, base, els, raw, seed)
        ok = {"score == 1": lambda d: not d["format_errors"] and abs(d["score"] - 1) < 1e-9,
              "score < 1": lambda d: not d["format_errors"] and d["score"] < 1 - 1e-9,
              "format error": lambda d: bool(d["format_errors"]) and set(d["format_errors"]) == set(raw),
              "graded": lambda d: True}[expect](data)
        report["checks"] += 1
        if not ok:
            got = f"format errors {data['format_errors']}" if data["format_errors"] else f"score {data['score']:.3g}"
            raise Failure(f"{label} answers: expected {expect}, got {got}")
        where = unescaped_markup(data)
        if where:
            raise Failure(f"{label} answers: {where} holds the typed markup unescaped (PrairieLearn shows it as HTML)")
    if hasattr(server, "test"):
        for test_type in ("correct", "incorrect", "invalid"):
            t = copy.deepcopy(base)
            t.update({"raw_submitted_answers": {}, "partial_scores": {}, "score": 0.0, "format_errors": {}, "feedback": {},
                      "test_type": test_type})
            for tag, attrs, _ in els:
                element_test(t, tag, attrs)
            before_keys = set(t)
            run_phase_test(server, t, seed)
            if set(t) != before_keys:
                raise Failure("test: added or removed top-level keys")
            t["score"] = weighted_score(t)  # PrairieLearn recomputes the expected score from partial_scores
            data = submit(server, base, els, t["raw_submitted_answers"], seed)
            report["checks"] += 1
            if set(data["format_errors"]) != set(t["format_errors"]):
                raise Failure(f"test({test_type}): expected format errors on {sorted(t['format_errors'])}, "
                              f"got {sorted(data['format_errors'])}")
            if test_type == "invalid":
                continue
            if data["partial_scores"] != t["partial_scores"]:
                diff = sorted(k for k in set(data["partial_scores"]) | set(t["partial_scores"])
                              if data["partial_scores"].get(k) != t["partial_scores"].get(k))
                name = diff[0]
                raise Failure(f"test({test_type}): partial_scores[{name!r}] expected {t['partial_scores'].get(name)}, "
                              f"graded {data['partial_scores'].get(name)} (PrairieLearn compares them exactly)")
            if data["score"] != t["score"]:
                raise Failure(f"test({test_type}): expected score {t['score']}, graded {data['score']}")


# --- Jupyter workspace files ------------------------------------------------------------

#: A variant's dynamic workspace files are stored with its params: keep them small.
WORKSPACE_MAX_BYTES = 1_000_000
_RUN_PARAMETERS = r"""
import json, sys
import numpy as np
code = sys.stdin.read()
ns = {}
exec(compile(code, "parameters cell", "exec"), ns)
out = {}
for k, v in ns.items():
    if k.startswith("_") or callable(v) or type(v).__name__ == "module":
        continue
    try:
        a = np.asarray(v, dtype=float)
        out[k] = a.tolist()
    except (TypeError, ValueError):
        out[k] = repr(v)
print(json.dumps(out))
"""
_NUMBER = re.compile(r"-?\d+(?:\.\d+)?(?:e-?\d+)?")


def _answer_arrays(data):
    out = {}
    for name, c in data["correct_answers"].items():
        if isinstance(c, dict) and c.get("_type") == "ndarray":
            a = np.asarray(c["_value"], dtype=float)
            if a.size >= 2:
                out[name] = a
    return out


def _holds(seq, entries):
    n = len(entries)
    return any(seq[i:i + n] == entries for i in range(len(seq) - n + 1))


def check_workspace(data, course, qdir, expected, report):
    """A workspace question's ``_workspace_files``: well-formed as PrairieLearn reads them, small, valid notebooks
    whose parameters cell runs (beside the other files), and no answer anywhere in them."""
    files = data["params"].get("_workspace_files")
    if files is None:
        if expected:
            raise Failure("a workspace question (workspaceOptions in info.json) sets no params['_workspace_files']")
        return
    if not isinstance(files, list):
        raise Failure("params['_workspace_files'] must be a list")
    home = tempfile.mkdtemp(prefix="pl-workspace-")
    try:
        stored, notebooks = 0, []
        for i, f in enumerate(files):
            name = f.get("name") if isinstance(f, dict) else None
            if not isinstance(name, str) or not name:
                raise Failure(f"_workspace_files[{i}] has no name")
            parts = name.replace("\\", "/").split("/")
            if name.startswith("/") or ".." in parts:
                raise Failure(f"_workspace_files[{i}] {name!r} leaves the home directory")
            sources = [k for k in ("contents", "questionFile", "serverFilesCourseFile") if k in f]
            if len(sources) != 1:
                raise Failure(f"_workspace_files {name!r}: give exactly one of contents, questionFile, serverFilesCourseFile")
            if f.get("encoding") not in (None, "utf-8", "base64", "hex") or f.get("mode") not in (None, 0o644, 0o755):
                raise Failure(f"_workspace_files {name!r}: encoding or mode PrairieLearn ignores the file for")
            if sources[0] == "contents":
                text = f["contents"] or ""
                if not isinstance(text, str):
                    raise Failure(f"_workspace_files {name!r}: contents must be a string")
                raw = (bytes.fromhex(text) if f.get("encoding") == "hex" else
                       base64.b64decode(text) if f.get("encoding") == "base64" else text.encode("utf-8"))
                stored += len(text.encode("utf-8"))
            else:
                base = os.path.abspath(qdir if sources[0] == "questionFile" else os.path.join(course, "serverFilesCourse"))
                path = os.path.abspath(os.path.join(base, f[sources[0]]))
                if not path.startswith(base + os.sep) or not os.path.isfile(path):
                    raise Failure(f"_workspace_files {name!r}: {sources[0]} {f[sources[0]]!r} is not a file of the course")
                with open(path, "rb") as fh:
                    raw = fh.read()
            target = os.path.join(home, *parts)
            os.makedirs(os.path.dirname(target), exist_ok=True)
            with open(target, "wb") as fh:
                fh.write(raw)
            if name.endswith(".ipynb"):
                notebooks.append((name, raw))
        if stored > WORKSPACE_MAX_BYTES:
            raise Failure(f"_workspace_files hold {stored} bytes; keep a variant's params under {WORKSPACE_MAX_BYTES}")
        answers = _answer_arrays(data)
        for name, raw in notebooks:
            try:
                nb = json.loads(raw.decode("utf-8"))
            except (UnicodeDecodeError, json.JSONDecodeError) as exc:
                raise Failure(f"workspace {name} is not a JSON notebook ({exc})") from None
            try:
                import nbformat
            except ImportError:  # pragma: no cover - kinegrade installs it
                nbformat = None
            if nbformat is not None:
                try:
                    nbformat.validate(nbformat.from_dict(nb))
                except nbformat.ValidationError as exc:
                    raise Failure(f"workspace {name} fails nbformat.validate: {str(exc).splitlines()[0]}") from None
            code = [c for c in nb.get("cells", []) if c.get("cell_type") == "code"]
            tagged = [k for k, c in enumerate(code) if "parameters" in c.get("metadata", {}).get("tags", [])]
            if not tagged:
                raise Failure(f"workspace {name} has no code cell tagged 'parameters' (the variant's given data)")
            # the cells a student runs first: from the top down to the parameters cell (its imports included)
            source = "\n".join("".join(c["source"]) if isinstance(c["source"], list) else c["source"]
                                for c in code[:tagged[0] + 1])
            run = subprocess.run([sys.executable, "-c", _RUN_PARAMETERS], input=source, capture_output=True, text=True,
                                 cwd=home, timeout=120)
            if run.returncode != 0:
                raise Failure(f"workspace {name}: the parameters cell fails: {run.stderr.strip().splitlines()[-1:]}")
            defined = json.loads(run.stdout)
            if not defined:
                raise Failure(f"workspace {name}: the parameters cell defines no data")
            text = raw.decode("utf-8")
            numbers = [round(float(x), 3) for x in _NUMBER.findall(text)]
            for part, a in answers.items():
                for var, value in defined.items():
                    if isinstance(value, list):
                        v = np.asarray(value, dtype=float)
                        if v.size == a.size and (np.allclose(v.ravel(), a.ravel(), atol=1e-6) or
                                                 np.allclose(v.ravel(), a.T.ravel(), atol=1e-6)):
                            raise Failure(f"workspace {name}: {var} in the parameters cell is the answer of {part!r}")
                for form in (a, a.T):
                    entries = [round(float(x), 3) for x in form.ravel()]
                    if len(entries) >= 3 and _holds(numbers, entries):
                        raise Failure(f"workspace {name} holds the answer of {part!r}")
        report["checks"] += 1
    finally:
        shutil.rmtree(home, ignore_errors=True)


def run_phase_test(server, data, seed):
    before = copy.deepcopy(data)
    random.seed(seed)
    np.random.seed(seed % (2 ** 32))
    server.test(data)
    changed = {k for k in set(before) | set(data) if before.get(k) != data.get(k)}
    bad = changed - ALLOWED["test"]
    if bad:
        raise Failure(f"test: changed {sorted(bad)}, which test() may not change")
    problems = json_problems(data)
    if problems:
        raise Failure(f"test: data is not JSON-safe: {problems[0]}")


def main(argv=None):
    course, qid, variants, seed0 = (argv or sys.argv[1:])[:4]
    variants, seed0 = int(variants), int(seed0)
    qdir = os.path.join(course, "questions", qid)
    report = {"qid": qid, "variants": 0, "checks": 0, "failures": []}
    try:
        sys.path.insert(0, os.path.join(os.path.abspath(course), "serverFilesCourse"))
        os.chdir(qdir)
        with open("question.html", encoding="utf-8") as fh:
            question_html = fh.read()
        server = None
        if os.path.exists("server.py"):
            spec = importlib.util.spec_from_file_location("server", os.path.abspath("server.py"))
            server = importlib.util.module_from_spec(spec)
            spec.loader.exec_module(server)
        if server is None:
            raise Failure("no server.py (only questions with a server.py are exercised)")
        try:
            with open("info.json", encoding="utf-8") as fh:
                expected = "workspaceOptions" in json.load(fh)
        except (OSError, ValueError, TypeError):
            expected = False
        workspace = (os.path.abspath(course), os.path.abspath("."), expected)
        rng = random.Random(seed0)
        for _ in range(variants):
            seed = rng.randrange(2 ** 32)
            try:
                check_variant(server, question_html, seed, report, workspace)
            except Failure as exc:
                report["failures"].append(f"variant {seed}: {exc}")
            except Exception:
                report["failures"].append(f"variant {seed}: exception\n" + traceback.format_exc(limit=4))
            report["variants"] += 1
            if len(report["failures"]) >= 3:
                break
    except Failure as exc:
        report["failures"].append(str(exc))
    except Exception:
        report["failures"].append("could not load the question:\n" + traceback.format_exc(limit=4))
    sys.stdout.write(json.dumps(report) + "\n")
    return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
