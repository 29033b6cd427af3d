"""``kinegrade notebooks grade``: grade a folder of submitted notebooks without trusting them.

Each submission runs in its own sandboxed kernel (:mod:`kinegrade.sandbox`) in a
fresh scratch folder holding only the notebook and ``ikin_api.py``. After every
code cell a hidden checkpoint writes the answer variables as JSON to a file
whose name is random and never written to disk, so whatever was answered before
a crash survives it. The trusted parent reads that JSON and grades it with
:mod:`kinegrade.grader`; the key never enters the student's process, and
nothing printed or patched in there can change a grade.

Outputs (all written atomically): ``grades.csv`` (one row per roster student),
``feedback/<id>.html`` and ``.md``, ``report.html``, and ``results.jsonl``, which
is appended one complete line per finished student, so a re-run resumes
without losing or duplicating rows.
"""

from __future__ import annotations

import base64
import csv
import io
import json
import multiprocessing
import os
import secrets
import shutil
import sys
import tempfile
import time
from concurrent.futures import ProcessPoolExecutor, as_completed
from pathlib import Path

import numpy as np

from .grader import Grade, grade
from .problems.model import Instance
from .problemset import atomic_write
from .sandbox import BASE_UID, Kernel, Limits, describe_sandbox, detect_sandbox

MAX_ANSWER_JSON = 5 * 1024 ** 2


class Rejected(Exception):
    """The submission cannot be run (empty, not a notebook); the message is the gradebook status."""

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


_SLOT = None


def _init_slot(counter):
    global _SLOT
    with counter.get_lock():
        _SLOT = counter.value
        counter.value += 1


def load_key(key_dir) -> dict:
    path = Path(key_dir) / "key.json"
    try:
        return json.loads(path.read_text())
    except FileNotFoundError:
        raise ValueError(f"--key: no key.json in {str(key_dir)!r} (written by `kinegrade notebooks assign`)") from None
    except json.JSONDecodeError as exc:
        raise ValueError(f"--key: {str(path)!r} is not valid JSON ({exc.msg})") from None


def _value(entry):
    """A checkpoint entry as something the grader reads, or a Grade explaining why not.

    The entry came out of an untrusted process: its structure is checked, not assumed.
    """
    kind = entry.get("kind")
    if kind == "array":
        values, shape = entry.get("value"), entry.get("shape")
        ok = (isinstance(values, list) and isinstance(shape, list) and len(shape) <= 2
              and all(isinstance(x, int) and x >= 0 for x in shape) and all(isinstance(x, (int, float)) for x in values)
              and int(np.prod(shape)) == len(values))
        if not ok:
            return Grade(0.0, "Your answer could not be read back.", None, "unreadable answer", {})
        return np.array(values, dtype=float).reshape(shape or (1,))
    if kind == "text" and isinstance(entry.get("value"), str):
        return entry["value"]
    if kind == "text":
        return entry["value"]
    if kind in ("missing", "none"):
        return Grade(0.0, "No answer: the variable was not set." if kind == "none" else "No answer: the variable is missing.",
                     None, None, {"missing": True})
    if kind == "nonfinite":
        return Grade(0.0, "Your answer contains NaN or infinite values.", None, "NaN or infinite values", {})
    return Grade(0.0, f"Your answer is a {entry.get('type')}, not a numpy array of numbers.", None,
                 f"wrong type ({entry.get('type')})", {})


def _death_reason(code):
    if code is None:
        return "the kernel was stopped"
    if code in (-9, 137):
        return "the kernel was killed (CPU or memory limit)"
    if code in (-24, 152, 128 + 24):
        return "CPU time limit"
    if code in (-11, 139):
        return "the kernel crashed (segmentation fault)"
    return f"the kernel exited (status {code})"


def grade_submission(path, student, entry, limits: Limits, kind: str, ikin: bytes, slot: int | None = None) -> dict:
    """Run and grade one notebook; always returns a result row, whatever the notebook does."""
    import nbformat

    slot = _SLOT if slot is None else slot
    uid = BASE_UID + 1 + (slot or 0)
    started = time.monotonic()
    result = {"student": student, "status": "ok", "notes": [], "parts": {}, "total": 0.0, "sandbox": kind}
    instances = [Instance.from_dict(d) for d in entry["instances"]]
    variables = entry["variables"]
    result["max"] = float(sum(p.points for i in instances for p in i.parts))
    answers = {}
    nb = None
    try:
        raw = Path(path).read_bytes()
        if not raw.strip():
            raise Rejected("empty file")
        try:
            nb = nbformat.reads(raw.decode("utf-8", errors="replace"), as_version=4)
            nbformat.validate(nb)
        except Exception as exc:
            raise Rejected(f"not a valid notebook ({type(exc).__name__}: {str(exc).splitlines()[0][:120]})") from None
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
            checkpoint = checkpoint_code(writer, out_name, [v for v, _, _ in variables])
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
                    if run.truncated and "output truncated" not in " ".join(result["notes"]):
                        result["notes"].append(f"output truncated (over {limits.output_bytes // 1024} KiB) from cell {k + 1}")
                    if run.status == "error":
                        result["notes"].append(f"cell {k + 1}: {run.error}")
                    elif run.status == "timeout" and kernel.alive():
                        result["notes"].append(f"cell {k + 1}: stopped after {limits.cell_timeout:g} s (interrupted)")
                    elif run.status in ("timeout", "dead", "total-timeout"):
                        if run.status == "total-timeout":
                            result["status"] = f"total time limit ({limits.total_timeout:g} s) in cell {k + 1}"
                        elif run.status == "timeout":
                            result["status"] = f"cell {k + 1} ran over {limits.cell_timeout:g} s and ignored the interrupt"
                        elif run.error:
                            result["status"] = f"{run.error} in cell {k + 1}"
                        else:
                            result["status"] = f"{_death_reason(kernel.exit_code())} in cell {k + 1}"
                        break
                    ck = kernel.execute(checkpoint, collect=False)
                    if ck.status in ("dead", "total-timeout", "timeout"):
                        result["status"] = f"{_death_reason(kernel.exit_code())} after cell {k + 1}"
                        break
            if os.path.exists(out_name) and os.path.getsize(out_name) <= MAX_ANSWER_JSON:
                try:
                    answers = json.loads(Path(out_name).read_text())
                except (json.JSONDecodeError, UnicodeDecodeError):
                    result["notes"].append("the answers could not be read back (the file was tampered with)")
        finally:
            shutil.rmtree(scratch, ignore_errors=True)
    except Rejected as exc:
        result["status"] = str(exc)
    except Exception as exc:  # an infrastructure failure must still give a row
        result["status"] = f"grader error: {type(exc).__name__}: {exc}"
    for var, k, part_name in variables:
        part = instances[k].part(part_name)
        entry_v = answers.get(var) if isinstance(answers, dict) else None
        try:
            value = _value(entry_v) if isinstance(entry_v, dict) else Grade(0.0, "No answer: the variable was never set.", None, None, {"missing": True})
            g = value if isinstance(value, Grade) else grade(part, value)
        except Exception as exc:  # never lose the row over one answer
            g = Grade(0.0, "Your answer could not be graded.", None, f"{type(exc).__name__}", {})
        pts = round(g.score * part.points, 10)
        result["parts"][var] = {"points": pts, "max": part.points, "score": g.score, "diagnosis": g.diagnosis,
                                "feedback": g.feedback, "format_error": g.format_error}
        result["total"] += pts
    result["total"] = round(result["total"], 10)
    result["seconds"] = round(time.monotonic() - started, 3)
    result["feedback_html"], result["feedback_md"] = _feedback(nb, result)
    return result


def _feedback(nb, result):
    """The executed notebook with a feedback cell after each answer cell, as HTML, and a Markdown summary."""
    lines = [f"# Feedback for {result['student']}", "", f"Total: {result['total']:g} / {result['max']:g}",
             f"Status: {result['status']}", ""]
    lines += [f"- note: {n}" for n in result["notes"]]
    lines += [""] + [f"- **{v}**: {r['points']:g}/{r['max']:g}. {r['feedback']}" for v, r in result["parts"].items()]
    md = "\n".join(lines) + "\n"
    if nb is None:
        return f"<html><body><pre>{md}</pre></body></html>", md
    import nbformat

    out = nbformat.v4.new_notebook(metadata=nb.metadata)
    out.cells.append(nbformat.v4.new_markdown_cell(md.replace("# Feedback", "## Feedback", 1)))
    for cell in nb.cells:
        out.cells.append(cell)
        meta = cell.get("metadata", {}).get("kinegrade")
        if meta and meta.get("variable") in result["parts"]:
            r = result["parts"][meta["variable"]]
            out.cells.append(nbformat.v4.new_markdown_cell(f"> **Feedback on `{meta['variable']}`: {r['points']:g}/{r['max']:g}.** {r['feedback']}"))
    try:
        html, _ = _html_exporter().from_notebook_node(out)
    except Exception:
        html = f"<html><body><pre>{md}</pre></body></html>"
    return html, md


_EXPORTER = None


def _html_exporter():
    """One nbconvert exporter per process (building one loads its templates: slow)."""
    global _EXPORTER
    if _EXPORTER is None:
        from nbconvert import HTMLExporter

        _EXPORTER = HTMLExporter(template_name="classic")
    return _EXPORTER


# --- the batch ------------------------------------------------------------------------------

def _read_results(path: Path) -> dict:
    """Finished rows by student; a half-written last line (an interrupted run) is dropped."""
    done = {}
    if not path.exists():
        return done
    for line in path.read_text(encoding="utf-8").splitlines():
        try:
            row = json.loads(line)
        except json.JSONDecodeError:
            continue
        done[row["student"]] = row
    return done


def _append(path: Path, row: dict):
    line = json.dumps({k: v for k, v in row.items() if not k.startswith("feedback_")}, sort_keys=True, allow_nan=False)
    with open(path, "a", encoding="utf-8") as fh:
        fh.write(line + "\n")
        fh.flush()
        os.fsync(fh.fileno())


def grade_notebooks(submissions, key_dir, out, jobs=None, scheduler=None, timeout=180.0, cell_timeout=30.0,
                    rerun=False, sandbox=None, progress=True) -> dict:
    """Grade every ``<id>.ipynb`` in ``submissions``; write the outputs under ``out``."""
    key = load_key(key_dir)
    ikin = (Path(key_dir) / "ikin_api.py").read_bytes()
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    kind = sandbox or detect_sandbox()
    limits = Limits(cell_timeout=float(cell_timeout), total_timeout=float(timeout))
    submissions = Path(submissions)
    if not submissions.is_dir():
        raise ValueError(f"SUBMISSIONS_DIR: {str(submissions)!r} is not a folder")
    roster = key["roster"]
    files = {p.stem: p for p in sorted(submissions.glob("*.ipynb"))}
    results_path = out / "results.jsonl"
    done = {} if rerun else _read_results(results_path)
    if rerun and results_path.exists():
        results_path.unlink()
    elif done:
        atomic_write(results_path, "".join(json.dumps(r, sort_keys=True) + "\n" for r in done.values()))
    todo = [s for s in roster if s in files and s not in done]
    rows = dict(done)
    for sid in roster:
        if sid not in files and sid not in done:
            rows[sid] = {"student": sid, "status": "missing submission", "notes": [], "parts": {}, "total": 0.0,
                         "max": float(sum(p["points"] for p in key["problems"])), "sandbox": kind}
            _append(results_path, rows[sid])
    strangers = sorted(set(files) - set(roster))
    jobs = jobs or os.cpu_count() or 1
    finished = 0

    def record(row):
        nonlocal finished
        finished += 1
        html, md = row.pop("feedback_html", None), row.pop("feedback_md", None)
        if html is not None:
            atomic_write(out / "feedback" / f"{row['student']}.html", html)
            atomic_write(out / "feedback" / f"{row['student']}.md", md)
        _append(results_path, row)
        rows[row["student"]] = row
        if progress:
            print(f"\rgraded {finished}/{len(todo)}: {row['student']} ({row['status']})".ljust(70), end="", file=sys.stderr, flush=True)

    if todo and scheduler:
        from dask.distributed import Client

        client = Client(scheduler)
        futures = [client.submit(grade_submission, str(files[s]), s, key["students"][s], limits, kind, ikin, i % max(jobs, 1), pure=False)
                   for i, s in enumerate(todo)]
        for fut in __import__("dask.distributed", fromlist=["as_completed"]).as_completed(futures):
            record(fut.result())
        client.close()
    elif todo:
        counter = multiprocessing.get_context("spawn").Value("i", 0)
        with ProcessPoolExecutor(max_workers=jobs, mp_context=multiprocessing.get_context("spawn"),
                                 initializer=_init_slot, initargs=(counter,)) as pool:
            futures = [pool.submit(grade_submission, str(files[s]), s, key["students"][s], limits, kind, ikin) for s in todo]
            for fut in as_completed(futures):
                record(fut.result())
    if progress and todo:
        print(file=sys.stderr)
    write_gradebook(out, key, rows, kind, strangers)
    return {"graded": len(todo), "resumed": len(done), "missing": [s for s in roster if s not in files],
            "not_on_roster": strangers, "sandbox": kind, "rows": [rows[s] for s in roster]}


def write_gradebook(out: Path, key: dict, rows: dict, kind: str, strangers) -> None:
    """grades.csv (one row per roster student) and report.html, from the finished rows."""
    variables = [v for v, _, _ in key["students"][key["roster"][0]]["variables"]] if key["roster"] else []
    header = ["student", "total", "max", "status"]
    for v in variables:
        header += [f"{v}_points", f"{v}_diagnosis"]
    buf = io.StringIO()
    w = csv.writer(buf)
    w.writerow(header)
    for sid in key["roster"]:
        r = rows.get(sid, {"total": 0, "max": 0, "status": "not graded", "parts": {}})
        line = [sid, f"{r['total']:g}", f"{r['max']:g}", r["status"]]
        for v in variables:
            p = r["parts"].get(v, {})
            line += [f"{p.get('points', 0):g}", p.get("diagnosis") or ""]
        w.writerow(line)
    atomic_write(out / "grades.csv", buf.getvalue())
    atomic_write(out / "report.html", _report_html(key, rows, variables, kind, strangers))


def _plot_png(fig) -> str:
    buf = io.BytesIO()
    fig.savefig(buf, format="png", metadata={"Software": None})
    return base64.b64encode(buf.getvalue()).decode()


def _report_html(key, rows, variables, kind, strangers) -> str:
    from html import escape

    from matplotlib.figure import Figure

    roster = key["roster"]
    totals = [rows[s]["total"] for s in roster if s in rows]
    top = float(sum(p["points"] for p in key["problems"])) or 1.0
    fig = Figure(figsize=(6, 3), dpi=100)
    ax = fig.add_subplot()
    ax.hist(totals, bins=10, range=(0, top), color="#1f77b4", edgecolor="white")
    ax.set_xlabel("total points")
    ax.set_ylabel("students")
    ax.set_title(f"{key['title']}: scores")
    fig.tight_layout()
    parts_html = []
    for v in variables:
        counts = {}
        for s in roster:
            d = rows.get(s, {}).get("parts", {}).get(v, {}).get("diagnosis")
            if d:
                counts[d] = counts.get(d, 0) + 1
        n = max(1, len(roster))
        if counts:
            f2 = Figure(figsize=(6, 0.5 + 0.35 * len(counts)), dpi=100)
            a2 = f2.add_subplot()
            names = sorted(counts, key=counts.get)
            a2.barh(names, [100 * counts[c] / n for c in names], color="#ff7f0e")
            a2.set_xlabel("% of students")
            a2.set_title(v)
            f2.tight_layout()
            img = f'<img alt="diagnoses for {escape(v)}" src="data:image/png;base64,{_plot_png(f2)}">'
        else:
            img = "<p>No named mistakes.</p>"
        items = "".join(f"<li>{100 * c / n:.0f}% {escape(d)}</li>" for d, c in sorted(counts.items(), key=lambda x: -x[1]))
        parts_html.append(f"<h3>{escape(v)}</h3><ul>{items}</ul>{img}")
    status_rows = "".join(f"<tr><td>{escape(s)}</td><td>{rows[s]['total']:g}</td><td>{escape(rows[s]['status'])}</td></tr>"
                          for s in roster if s in rows)
    strange = "".join(f"<li>{escape(s)}.ipynb</li>" for s in strangers) or "<li>none</li>"
    return (f"<!doctype html><html><head><meta charset='utf-8'><title>{escape(key['title'])}: report</title></head><body>"
            f"<h1>{escape(key['title'])}</h1><p>Sandbox: {escape(describe_sandbox(kind))}.</p>"
            f"<img alt='score histogram' src='data:image/png;base64,{_plot_png(fig)}'>"
            f"<h2>Mistakes by part</h2>{''.join(parts_html)}<h2>Students</h2><table border='1' cellpadding='3'>"
            f"<tr><th>student</th><th>total</th><th>status</th></tr>{status_rows}</table>"
            f"<h2>Files that are not roster ids (not graded)</h2><ul>{strange}</ul></body></html>")
