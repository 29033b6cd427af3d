"""Running one untrusted notebook in a sandboxed kernel, with the answers read out after every cell.

Each code cell runs through :class:`~kinegrade.notebooks.sandbox.Kernel` with the cell and
total deadlines. After every cell a hidden checkpoint writes the answer variables as JSON
to a file whose name is random and never written to disk before, defined before any
student code runs, so patching numpy, json or builtins later cannot reach it, and
whatever was answered before a crash survives it.
"""

from __future__ import annotations

import json
import os
import secrets
import shutil
import tempfile
from dataclasses import dataclass, field
from pathlib import Path

from .sandbox import Kernel, Limits

MAX_ANSWER_JSON = 5 * 1024 ** 2


@dataclass
class RunResult:
    """What running a notebook gave: a status for the gradebook, notes, raw answer records, the executed cells."""

    status: str = "ok"
    notes: list = field(default_factory=list)
    answers: dict = field(default_factory=dict)
    cells: list = field(default_factory=list)


def checkpoint_setup(name: str) -> str:
    """The hidden first cell: defines the answer writer ``name`` before any student code runs.

    The functions it needs (json.dumps, open, float, isfinite, numpy.asarray) are bound
    as default arguments now, so patching numpy, json or builtins later cannot reach it.
    """
    return f'''
def {name}(path, names, _dumps=__import__("json").dumps, _open=open, _float=float,
           _finite=__import__("math").isfinite, _asarray=__import__("numpy").asarray, _str=str, _type=type,
           _isinstance=isinstance, _len=len, _list=list, _g=globals):
    out = {{}}
    g = _g()
    for n in names:
        if n not in g:
            out[n] = {{"kind": "missing"}}
            continue
        v = g[n]
        try:
            if v is None:
                out[n] = {{"kind": "none"}}
                continue
            if _isinstance(v, _str):
                out[n] = {{"kind": "text", "value": v[:20000]}}
                continue
            a = _asarray(v, dtype=_float)
            if a.size > 10000 or a.ndim > 2:
                out[n] = {{"kind": "type", "type": "array of shape " + _str(a.shape)}}
                continue
            vals = [_float(x) for x in a.ravel()]
            if not all(_finite(x) for x in vals):
                out[n] = {{"kind": "nonfinite"}}
                continue
            out[n] = {{"kind": "array", "shape": _list(a.shape), "value": vals}}
        except Exception:
            out[n] = {{"kind": "type", "type": _type(v).__name__}}
    with _open(path, "w") as fh:
        fh.write(_dumps(out))
'''


def checkpoint_code(name: str, path: str, names) -> str:
    """The hidden cell run after every cell: write the answer variables to ``path``."""
    return f"{name}({path!r}, {list(names)!r})"


def death_reason(code):
    if code is None:
        return "the kernel was stopped"
    if code in (-9, 137):
        return "the kernel was killed (CPU or memory limit)"
    if code in (-24, 152, 128 + 24):
        return "CPU time limit"
    if code in (-11, 139):
        return "the kernel crashed (segmentation fault)"
    return f"the kernel exited (status {code})"


def run_notebook(nb, variables, kind: str, uid: int, limits: Limits, ikin: bytes) -> RunResult:
    """Run every code cell of ``nb`` (a parsed, validated notebook) in a fresh sandbox; outputs go into ``nb``."""
    import nbformat

    result = RunResult()
    scratch = tempfile.mkdtemp(prefix="kg-scratch-")
    try:
        (Path(scratch) / "ikin_api.py").write_bytes(ikin)
        clean = nbformat.from_dict(json.loads(json.dumps(nb)))
        for c in clean.cells:
            if c.cell_type == "code":
                c.outputs, c.execution_count = [], None
        nbformat.write(clean, os.path.join(scratch, "submission.ipynb"))
        out_name = os.path.join(scratch, f".{secrets.token_hex(16)}.json")
        writer = f"_kg_{secrets.token_hex(8)}"
        checkpoint = checkpoint_code(writer, out_name, list(variables))
        with Kernel(scratch, kind, uid, limits) as kernel:
            setup = kernel.execute(checkpoint_setup(writer), collect=False)
            if setup.status != "ok":
                raise RuntimeError(f"the answer writer could not be set up ({setup.status}: {setup.error})")
            for k, cell in enumerate(nb.cells):
                if cell.cell_type != "code":
                    continue
                cell.outputs = []
                run = kernel.execute(cell.source)
                cell.outputs = run.outputs
                if run.truncated and "output truncated" not in " ".join(result.notes):
                    result.notes.append(f"output truncated (over {limits.output_bytes // 1024} KiB) from cell {k + 1}")
                if run.status == "error":
                    result.notes.append(f"cell {k + 1}: {run.error}")
                elif run.status == "timeout" and kernel.alive():
                    result.notes.append(f"cell {k + 1}: stopped after {limits.cell_timeout:g} s (interrupted)")
                elif run.status in ("timeout", "dead", "total-timeout"):
                    if run.status == "total-timeout":
                        result.status = f"total time limit ({limits.total_timeout:g} s) in cell {k + 1}"
                    elif run.status == "timeout":
                        result.status = f"cell {k + 1} ran over {limits.cell_timeout:g} s and ignored the interrupt"
                    elif run.error:
                        result.status = f"{run.error} in cell {k + 1}"
                    else:
                        result.status = f"{death_reason(kernel.exit_code())} in cell {k + 1}"
                    break
                ck = kernel.execute(checkpoint, collect=False)
                if ck.status in ("dead", "total-timeout", "timeout"):
                    result.status = f"{death_reason(kernel.exit_code())} after cell {k + 1}"
                    break
        if os.path.exists(out_name) and os.path.getsize(out_name) <= MAX_ANSWER_JSON:
            try:
                answers = json.loads(Path(out_name).read_text())
                result.answers = answers if isinstance(answers, dict) else {}
            except (json.JSONDecodeError, UnicodeDecodeError):
                result.notes.append("the answers could not be read back (the file was tampered with)")
    finally:
        shutil.rmtree(scratch, ignore_errors=True)
    return result
