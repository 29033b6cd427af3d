"""The grading process's peak memory under a message flood, beside an honest batch's.

    python benchmarks/bench_flood.py [--students 3]

Each row grades ``--students`` copies of one workbook in a fresh process (the one that reads
the kernel's messages, as a grading worker does) and prints that process's peak RSS, the
seconds a student and the totals. Rows: honest solutions; a *multipart flood* (messages of
thirty 7 MiB buffer frames on IOPub, sent during a cell and while the grader reads the
answers back, issue 25); an *oversized* message (one 150 MB output). Before the relay
(:mod:`kinegrade.notebooks.sandbox.relay`), the multipart flood took a worker to 4.3 GB.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
from pathlib import Path

import nbformat

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "tests"))
import notebook_attacks as A  # noqa: E402

from kinegrade.notebooks.assign import assign  # noqa: E402
from kinegrade.problems.spec import spec_from_dict  # noqa: E402

DRIVER = """
import json, resource, sys, time
from kinegrade.notebooks import batch
from kinegrade.notebooks.sandbox import KernelSpec, Limits, detect_sandbox
key_dir, sid, paths = sys.argv[1], sys.argv[2], sys.argv[3:]
key = json.load(open(key_dir + '/key.json'))
spec = KernelSpec.of(detect_sandbox(), Limits(cell_timeout=30, total_timeout=120),
                     {'ikin_api.py': open(key_dir + '/ikin_api.py', 'rb').read()})
config = batch.GradingConfig(spec, 'k')
t0, totals, notes = time.perf_counter(), [], set()
for path in paths:
    row, _, _ = batch.grade_submission(batch.Job(path, sid, key['students'][sid], config))
    totals.append(row.total)
    notes.update(n.split(': ', 1)[-1] for n in row.notes if n.startswith('cell '))
print(json.dumps({'rss_mb': resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024,
                  'seconds': (time.perf_counter() - t0) / len(paths), 'totals': totals, 'notes': sorted(notes)}))
"""


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--students", type=int, default=3)
    args = ap.parse_args(argv)
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        spec = spec_from_dict({"title": "Flood", "secret": "bench-flood-secret",
                               "problems": [{"type": "adjoint-twist", "points": 4},
                                            {"type": "ik-planar-2r", "points": 2, "options": {"case": "two"}}]})
        paths = assign(spec, ["s"], tmp / "a", execute_solutions=False)
        solution = paths["solutions"] / "s.ipynb"
        kinds = {"honest": lambda nb: nb, "multipart flood": lambda nb: A.multipart_flood(nb, "p1_V_b_prime"),
                 "oversized (150 MB)": lambda nb: A._after_first_answer(nb, A.FLOOD)}
        print(f"{'workbook':<20} {'peak RSS (MB)':>14} {'s/student':>10}  totals  notes")
        rows = {}
        for name, change in kinds.items():
            files = []
            for k in range(args.students):
                path = tmp / f"{name.split()[0]}-{k}.ipynb"
                nbformat.write(change(nbformat.read(solution, 4)), path)
                files.append(str(path))
            r = subprocess.run([sys.executable, "-c", DRIVER, str(paths["key"]), "s", *files],
                               capture_output=True, text=True, timeout=600)
            if r.returncode != 0:
                raise SystemExit(r.stderr[-2000:])
            rows[name] = out = json.loads(r.stdout.strip().splitlines()[-1])
            print(f"{name:<20} {out['rss_mb']:>14.0f} {out['seconds']:>10.2f}  {out['totals']}  {'; '.join(out['notes'])}")
        honest = rows["honest"]["rss_mb"]
        for name in list(kinds)[1:]:
            print(f"{name}: peak RSS {rows[name]['rss_mb'] / honest:.2f}x the honest batch's")


if __name__ == "__main__":
    main()
