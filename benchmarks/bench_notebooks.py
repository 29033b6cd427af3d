"""Notebooks graded per minute: the sandboxed grader against plain nbclient execution, in one run.

    python benchmarks/bench_notebooks.py [--n 40]

Plain: nbclient runs each notebook once, one after another, with no sandbox and
no grading. Ours: ``grade_notebooks`` (sandbox, limits, checkpoints, grading,
feedback HTML, gradebook) with --jobs 1 and --jobs 2. Bars: overhead ≤ 10% over
plain one at a time; --jobs 2 in ≤ 0.7× the plain sequential time.
"""

from __future__ import annotations

import argparse
import shutil
import tempfile
import time
from pathlib import Path

import nbformat
from nbclient import NotebookClient

from kinegrade.notebooks.assign import assign
from kinegrade.notebooks.batch import grade_notebooks
from kinegrade.notebooks.sandbox import describe_sandbox, detect_sandbox
from kinegrade.problems.spec import example_spec_path, load_spec


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--n", type=int, default=40)
    args = parser.parse_args()
    base = Path(tempfile.mkdtemp(prefix="kg-bench-"))
    try:
        roster = [f"s{k:03d}" for k in range(args.n)]
        paths = assign(load_spec(example_spec_path("jacobians")), roster, base / "a", execute_solutions=False,
                       allow_example_secret=True)
        subs = base / "subs"
        subs.mkdir()
        for sid in roster:
            shutil.copy(paths["solutions"] / f"{sid}.ipynb", subs / f"{sid}.ipynb")
        ikin = (paths["key"] / "ikin_api.py").read_bytes()
        t0 = time.perf_counter()
        for sid in roster:
            nb = nbformat.read(subs / f"{sid}.ipynb", 4)
            with tempfile.TemporaryDirectory() as tmp:
                Path(tmp, "ikin_api.py").write_bytes(ikin)
                NotebookClient(nb, timeout=60, kernel_name="python3", resources={"metadata": {"path": tmp}}).execute()
        plain = time.perf_counter() - t0
        results = {}
        for jobs in (1, 2):
            t0 = time.perf_counter()
            r = grade_notebooks(subs, paths["key"], base / f"out{jobs}", jobs=jobs, progress=False)
            results[jobs] = time.perf_counter() - t0
            assert all(row.total == row.max for row in r["rows"]), "every solution should score full marks"
        kind = detect_sandbox()
        print(f"{args.n} notebooks (the jacobians spec, 3 problems, 4 answers each); sandbox: {describe_sandbox(kind)}")
        print(f"{'run':42s}{'seconds':>9s}{'per minute':>12s}{'vs plain':>10s}")
        print(f"{'plain nbclient, one at a time':42s}{plain:9.1f}{60 * args.n / plain:12.1f}{1.0:10.2f}")
        for jobs, t in results.items():
            label = f"kinegrade notebooks grade --jobs {jobs}"
            print(f"{label:42s}{t:9.1f}{60 * args.n / t:12.1f}{t / plain:10.2f}")
        print(f"overhead one at a time: {100 * (results[1] / plain - 1):+.0f}% (bar ≤ +10%); "
              f"--jobs 2: {results[2] / plain:.2f}× plain sequential (bar ≤ 0.70×)")
    finally:
        shutil.rmtree(base, ignore_errors=True)


if __name__ == "__main__":
    main()
