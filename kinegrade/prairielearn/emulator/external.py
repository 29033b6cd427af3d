"""PrairieLearn's external grading of a question, emulated: the job laid out as ``/grade``, its entrypoint run.

For a question with ``gradingMethod: External`` whose image is PrairieLearn's Python grader
(entrypoint ``/venv/bin/python3 ...``), each variant's job is built the way PrairieLearn builds
it (``data/data.json``, the submitted files under ``student/``, ``serverFilesCourse`` on the
image's ``PYTHONPATH``) and the entrypoint run with this Python; ``results.json`` must then say
what the submission deserves. For kinegrade's workbook questions (their ``params["parts"]`` name
each answer variable): the key in the workbook scores 1, a wrong answer less than 1, a file that
is not a notebook or no file is not gradable, and the results fit PrairieLearn's 1 MB.
The workbook runs as this user (``KINEGRADE_WORKBOOK_USER=self``): the drop to the image's
unprivileged user is the image's.
"""

from __future__ import annotations

import copy
import json
import os
import re
import subprocess
import sys
import tempfile
from pathlib import Path

from .phases import Failure

PYTHON = "/venv/bin/python3"


def _value(entry, correct):
    """The key of one part as Python source for the workbook (None when it cannot be known from ``data``)."""
    if entry.get("choice"):
        right = [c["text"].split(".", 1)[0] for c in entry.get("choices", []) if c.get("correct") == "true"]
        return right[0] if right else None
    value = correct.get(entry["name"])
    if isinstance(value, dict) and value.get("_type") == "ndarray":
        return f"np.array({value['_value']!r})"
    return None if value is None else repr(value)


def _workbook(base, wrong: bool) -> bytes:
    files = {f["name"]: f["contents"] for f in base["params"].get("_workspace_files", []) if isinstance(f, dict)}
    nb = json.loads(files["Workbook.ipynb"])
    values = {e["variable"]: _value(e, base["correct_answers"]) for e in base["params"]["parts"]}
    for cell in nb["cells"]:
        var = cell.get("metadata", {}).get("kinegrade", {}).get("variable")
        if var in values and values[var] is not None:
            cell["source"] = f"{var} = {values[var]}\n" + (f"{var} = -np.asarray({var}, dtype=float) + 7\n" if wrong else "")
    return json.dumps(nb).encode()


def run_job(course, options, data, files: dict) -> dict:
    """``results.json`` of one grading job: ``data`` as ``data/data.json``, ``files`` (name → bytes) under ``student/``."""
    entry = options.get("entrypoint")
    entry = entry.split() if isinstance(entry, str) else list(entry or [])
    if not entry or entry[0] != PYTHON:
        raise Failure(f"external grading: only the Python grader image's {PYTHON} entrypoints are emulated; got {entry!r}")
    with tempfile.TemporaryDirectory(prefix="kg-pljob-") as job:
        job = Path(job)
        for d in ("data", "student"):
            (job / d).mkdir()
        (job / "data" / "data.json").write_text(json.dumps(data), encoding="utf-8")
        for name, contents in files.items():
            (job / "student" / name).write_bytes(contents)
        env = dict(os.environ) | dict(options.get("environment") or {})
        env |= {"KINEGRADE_GRADE_DIR": str(job), "KINEGRADE_WORKBOOK_USER": "self",
                "PYTHONPATH": os.path.join(course, "serverFilesCourse")}  # the image's /grade/serverFilesCourse
        r = subprocess.run([sys.executable, *entry[1:]], env=env, cwd=job, capture_output=True, text=True,
                           timeout=float(options.get("timeout", 30)))
        path = job / "results" / "results.json"
        if r.returncode != 0 or not path.exists():
            raise Failure(f"external grading: the entrypoint exited {r.returncode} without results.json: {r.stderr[-300:]}")
        if path.stat().st_size > 1024 ** 2:
            raise Failure("external grading: results.json is over PrairieLearn's 1 MB")
        return json.loads(path.read_text(encoding="utf-8"))


def check_external(course, options, base, report) -> None:
    """The key, a wrong answer, a broken file and no file, each through the grading job (see the module docstring)."""
    parts = base["params"].get("parts")
    if not isinstance(parts, list) or not all(isinstance(p, dict) and "variable" in p for p in parts):
        raise Failure("external grading: the question's params name no answer variables (not a kinegrade workbook question)")
    submitted = copy.deepcopy(base) | {"submitted_answers": {}, "format_errors": {}, "partial_scores": {}, "score": 0,
                                       "feedback": {}, "raw_submitted_answers": {}}
    cases = [("the key", {"Workbook.ipynb": _workbook(base, False)}, lambda r: r.get("gradable", True) and r["score"] == 1),
             ("a wrong answer", {"Workbook.ipynb": _workbook(base, True)}, lambda r: r.get("gradable", True) and r["score"] < 1),
             ("a file that is not a notebook", {"Workbook.ipynb": b"{not json"}, lambda r: r.get("gradable") is False),
             ("no workbook", {}, lambda r: r.get("gradable") is False)]
    for label, files, ok in cases:
        results = run_job(course, options, submitted, files)
        report["checks"] += 1
        if not ok(results):
            raise Failure(f"external grading of {label}: got {json.dumps(results)[:300]}")
        for test in results.get("tests", []):
            if not (isinstance(test.get("points"), (int, float)) and isinstance(test.get("max_points"), (int, float))):
                raise Failure(f"external grading of {label}: a test without points and max_points ({test.get('name')!r})")
        if re.search(r"<[A-Za-z/!]", json.dumps(results)):
            raise Failure(f"external grading of {label}: results hold markup (PrairieLearn shows some fields as HTML)")
