"""A whole course at class scale: assign, grade, exam, handouts, keys and PrairieLearn export for N students, in one run.

    python benchmarks/bench_course.py [--students 300] [--plain 20] [--jobs 2]

The shipped ``jacobians`` spec (3 problems) with its own course secret. Anchors, measured in the
same run: plain nbclient executing the same solution notebooks one at a time (a fresh kernel each,
no sandbox), on ``--plain`` of them, per notebook. Ratios are kinegrade's wall time over what plain
nbclient would take for all N notebooks one by one. Bars (issue 17): assign ≤ 0.15×, grade ≤ 0.25×;
(issue 27) handouts (Markdown, LaTeX and PDF) ≤ 0.4 s and keys ≤ 0.2 s a student.
"""

from __future__ import annotations

import argparse
import os
import shutil
import tempfile
import time
from pathlib import Path

import nbformat
from nbclient import NotebookClient

from kinegrade.documents.exam import write_exam
from kinegrade.documents.handout import write_handouts
from kinegrade.documents.keys import write_keys
from kinegrade.notebooks.assign import assign
from kinegrade.notebooks.batch import grade_notebooks
from kinegrade.notebooks.sandbox import describe_sandbox, detect_sandbox
from kinegrade.prairielearn.export import export_course
from kinegrade.problems.spec import example_spec_path, load_spec


def plain_nbclient(paths, ikin: bytes) -> float:
    """Seconds per notebook for nbclient, one fresh kernel per notebook, one after another (their stderr hushed)."""
    saved = os.dup(2)
    null = os.open(os.devnull, os.O_WRONLY)
    os.dup2(null, 2)  # the anchor's kernels warn about TCP on stderr; the table is what this prints
    try:
        t0 = time.perf_counter()
        for path in paths:
            nb = nbformat.read(path, 4)
            with tempfile.TemporaryDirectory() as tmp:
                Path(tmp, "ikin_api.py").write_bytes(ikin)
                NotebookClient(nb, timeout=120, kernel_name="python3", resources={"metadata": {"path": tmp}}).execute()
        return (time.perf_counter() - t0) / len(paths)
    finally:
        os.dup2(saved, 2)
        os.close(saved)
        os.close(null)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--students", type=int, default=300)
    parser.add_argument("--plain", type=int, default=20, help="notebooks the nbclient anchor runs (its per-notebook time)")
    parser.add_argument("--jobs", type=int, default=2)
    args = parser.parse_args()
    base = Path(tempfile.mkdtemp(prefix="kg-course-"))
    text = example_spec_path("jacobians").read_text()
    spec_path = base / "course.toml"
    spec_path.write_text("\n".join('secret = "bench-course-secret-0001"' if line.startswith("secret =") else line
                                   for line in text.splitlines()) + "\n")
    spec = load_spec(spec_path)
    roster = [f"s{k:03d}" for k in range(args.students)]
    rows = []
    try:
        t0 = time.perf_counter()
        paths = assign(spec, roster, base / "a", jobs=args.jobs)
        rows.append(("notebooks assign (executes every solution)", time.perf_counter() - t0))
        ikin = (paths["key"] / "ikin_api.py").read_bytes()
        plain = plain_nbclient([paths["solutions"] / f"{sid}.ipynb" for sid in roster[:args.plain]], ikin)
        subs = base / "subs"
        subs.mkdir()
        for sid in roster:
            shutil.copy(paths["solutions"] / f"{sid}.ipynb", subs / f"{sid}.ipynb")
        t0 = time.perf_counter()
        r = grade_notebooks(subs, paths["key"], base / "graded", jobs=args.jobs, progress=False)
        rows.append((f"notebooks grade --jobs {args.jobs} (sandboxed)", time.perf_counter() - t0))
        assert all(row.total == row.max for row in r["rows"]), "every solution should score full marks"
        t0 = time.perf_counter()
        write_exam(spec, 3, base / "exam")
        exam = time.perf_counter() - t0
        t0 = time.perf_counter()
        h = write_handouts(spec, roster, base / "handouts", jobs=args.jobs)
        handouts = time.perf_counter() - t0
        assert h["pdf"], h["message"]
        t0 = time.perf_counter()
        write_keys(spec, roster, base / "keys")
        keys = time.perf_counter() - t0
        t0 = time.perf_counter()
        export_course(spec, base / "pl")
        export = time.perf_counter() - t0
    finally:
        shutil.rmtree(base, ignore_errors=True)
    n = args.students
    print(f"{n} students, the jacobians spec (3 problems); {os.cpu_count()} cores; sandbox: {describe_sandbox(detect_sandbox())}")
    print(f"anchor: plain nbclient, a fresh kernel per notebook, one at a time: {plain:.2f} s per notebook "
          f"(measured on {args.plain}; {plain * n:.0f} s for {n})")
    print(f"{'step':48s}{'seconds':>9s}{'per student':>13s}{'students/s':>12s}{'vs plain':>10s}{'bar':>8s}")
    bars = {0: "≤ 0.15", 1: "≤ 0.25"}
    for k, (label, t) in enumerate(rows):
        print(f"{label:48s}{t:9.1f}{t / n:13.3f}{n / t:12.1f}{t / (plain * n):9.2f}×{bars[k]:>8s}")
    for label, t, per, bar in (("exam, 3 versions with keys (LaTeX and PDF)", exam, None, ""),
                               (f"handouts, {n} students (Markdown, LaTeX, PDF)", handouts, n, "≤ 0.4 s"),
                               (f"keys, {n} students (HTML, Markdown, LaTeX)", keys, n, "≤ 0.2 s"),
                               ("PrairieLearn export (3 questions and the runtime)", export, None, "")):
        print(f"{label:48s}{t:9.1f}" + (f"{t / per:13.3f}{n / t:12.1f}{'':>10s}{bar:>9s}" if per else f"{'–':>13s}"))


if __name__ == "__main__":
    main()
