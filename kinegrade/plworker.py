"""One question under test, in its own process: ``python -m kinegrade.plworker COURSE QID VARIANTS SEED``.

Runs a question's ``server.py`` the way PrairieLearn does: ``serverFilesCourse`` on
``sys.path``, the question folder as working directory, ``random`` and
``numpy.random`` seeded from the variant seed before each phase. For each
variant it runs ``generate`` (and ``prepare``), renders ``question.html``'s
mustache, finds the input elements, then submits correct, wrong,
convention-mistaken, shape-mistaken and malformed answers through the
elements' parsing (PrairieLearn's rules for ``pl-matrix-input`` and
``pl-number-input``), ``parse``, the elements' grading and ``grade``, and
finally replays ``test()`` for each test type. Every phase is checked for the
``data`` keys it may change and for JSON safety. Prints one JSON report.

Only the standard library and numpy are used, so questions not written with
kinegrade can be tested too.
"""

from __future__ import annotations

import copy
import html as htmlmod
import importlib.util
import json
import math
import os
import random
import re
import sys
import traceback

import numpy as np

ALLOWED = {
    "generate": {"params", "correct_answers"},
    "prepare": {"params", "correct_answers"},
    "parse": {"params", "correct_answers", "submitted_answers", "format_errors", "feedback"},
    "grade": {"params", "correct_answers", "submitted_answers", "format_errors", "feedback", "partial_scores", "score"},
    "test": {"raw_submitted_answers", "partial_scores", "score", "format_errors", "feedback"},
}
INPUTS = ("pl-matrix-input", "pl-number-input", "pl-integer-input", "pl-matrix-component-input", "pl-string-input")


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
    out = []
    for m in re.finditer(r"<(pl-[\w-]+)([^>]*)>", rendered):
        tag, attrs = m.group(1), dict(re.findall(r'([\w-]+)\s*=\s*"([^"]*)"', m.group(2)))
        if tag in INPUTS and "answers-name" in attrs:
            out.append((tag, attrs))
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


def element_parse(data, tag, attrs):
    name = attrs["answers-name"]
    raw = data["raw_submitted_answers"].get(name)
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
    elif tag in ("pl-number-input", "pl-integer-input"):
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
    if true is not None and sub is not None and tag in ("pl-matrix-input", "pl-number-input", "pl-integer-input"):
        a, b = from_json(sub), from_json(true)
        if a.shape == b.shape:
            mode = attrs.get("comparison", "relabs")
            if mode == "relabs":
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
    extra = set(data) - set(before)
    if extra:
        raise Failure(f"{phase}: added top-level keys {sorted(extra)} (a fatal error in PrairieLearn)")
    bad = changed - ALLOWED[phase] - {"variant_seed"}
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
    for tag, attrs in els:
        element_parse(data, tag, attrs)
    run_phase(server, "parse", data, seed)
    if data["format_errors"]:
        return data
    for tag, attrs in els:
        element_grade(data, tag, attrs)
    data["score"] = weighted_score(data)
    run_phase(server, "grade", data, seed)
    if not 0.0 <= data["score"] <= 1.0:
        raise Failure(f"grade: score {data['score']} outside [0, 1]")
    if abs(data["score"] - weighted_score(data)) > 1e-9:
        raise Failure(f"grade: score {data['score']:.6g} is not the weighted total of partial_scores ({weighted_score(data):.6g})")
    return data


def typed(a):
    a = np.asarray(a, dtype=float)
    if a.shape == (1, 1):
        return repr(float(a[0, 0]))
    return "[" + ", ".join("[" + ", ".join(repr(float(x)) for x in row) + "]" for row in a) + "]"


def submissions(base, els):
    """The answer sets to try: name → typed string, with the expected outcome."""
    correct, wrong, convention, shape, malformed = {}, {}, {}, {}, {}
    key = base["params"].get("key") if isinstance(base["params"], dict) else None
    mistakes = {}
    if isinstance(key, dict) and "parts" in key:
        for p in key["parts"]:
            if p.get("mistakes"):
                mistakes[p["name"]] = np.array(p["mistakes"][0]["answer"], dtype=float)
    for tag, attrs in els:
        name = attrs["answers-name"]
        true = base["correct_answers"].get(name)
        if true is None:
            continue
        a = from_json(true)
        correct[name] = typed(a)
        wrong[name] = typed(a + 1000.0 + np.abs(a))
        m = mistakes.get(name)
        convention[name] = typed(m) if m is not None else typed(-a - 1.0)
        shape[name] = typed(a.T) if a.shape[1] == 1 and a.shape[0] > 1 else typed(a)
        malformed[name] = "[1, 2" if tag == "pl-matrix-input" else "one and a half"
    return [("correct", correct, "score == 1"), ("wrong", wrong, "score < 1"), ("convention", convention, "score < 1"),
            ("shape", shape, "score == 1" if key else "graded"), ("malformed", malformed, "format error")]


def check_variant(server, question_html, seed, report):
    base = {"params": {}, "correct_answers": {}, "variant_seed": seed, "options": {}}
    run_phase(server, "generate", base, seed)
    run_phase(server, "prepare", base, seed)
    rendered = render_mustache(question_html, [base])
    els = elements(rendered)
    if not els:
        raise Failure("question.html has no input elements after rendering")
    for tag, attrs in els:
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
    if hasattr(server, "test"):
        for test_type in ("correct", "incorrect", "invalid"):
            t = copy.deepcopy(base)
            t.update({"raw_submitted_answers": {}, "partial_scores": {}, "score": 0.0, "format_errors": {}, "feedback": {},
                      "test_type": test_type})
            before_keys = set(t)
            run_phase_test(server, t, seed)
            if set(t) != before_keys:
                raise Failure("test: added or removed top-level keys")
            data = submit(server, base, els, t["raw_submitted_answers"], seed)
            report["checks"] += 1
            if test_type == "invalid":
                if not data["format_errors"] or not set(t["format_errors"]) <= set(data["format_errors"]):
                    raise Failure(f"test(invalid): expected format errors {sorted(t['format_errors'])}, got {data['format_errors']}")
                continue
            if data["format_errors"]:
                raise Failure(f"test({test_type}): its answers gave format errors {data['format_errors']}")
            for name, expected in t["partial_scores"].items():
                actual = data["partial_scores"].get(name, {}).get("score")
                if actual is None or abs(actual - expected["score"]) > 1e-9:
                    raise Failure(f"test({test_type}): part {name!r} expected score {expected['score']}, graded {actual}")
            if abs(data["score"] - t["score"]) > 1e-9:
                raise Failure(f"test({test_type}): expected total {t['score']}, graded {data['score']}")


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
        rng = random.Random(seed0)
        for _ in range(variants):
            seed = rng.randrange(2 ** 32)
            try:
                check_variant(server, question_html, seed, report)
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
