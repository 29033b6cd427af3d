"""A workspace question's files, checked as PrairieLearn reads them (``params["_workspace_files"]``).

Names inside the home, exactly one source each, encodings and modes PrairieLearn accepts, course files that
exist, under 1 MB in all, every notebook valid nbformat whose parameters cell runs (with the cells before it,
beside the other files) and defines data, and no answer anywhere in the files.
"""

from __future__ import annotations

import base64
import json
import os
import re
import shutil
import subprocess
import sys
import tempfile

import numpy as np

from .phases import Failure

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
