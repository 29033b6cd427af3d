"""Graded submissions per second for 6×6 Jacobian parts, with mistake matching, in one run.

    python benchmarks/bench_grader.py [--n 20000]

Submissions are a realistic mix, typed as strings: right answers (PrairieLearn
lists and MATLAB), each named mistake, rounded answers, wrong columns, and
malformed input. The bar is ≥ 5,000 graded submissions per second.
"""

from __future__ import annotations

import argparse
import json
import time

import numpy as np

from kinegrade import problems
from kinegrade.grader import grade, prepare


def matlab(a):
    return "[" + "; ".join(" ".join(f"{x:.6g}" for x in row) for row in a) + "]"


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--n", type=int, default=20000)
    args = parser.parse_args()
    rng = np.random.default_rng(0)
    parts = [problems.generate("jacobian-space", s, joints="RRRRRR").part("J_s") for s in range(20)]
    subs = []
    for k in range(args.n):
        p = parts[k % len(parts)]
        r = rng.random()
        if r < 0.3:
            sub = json.dumps(np.round(p.answer, 6).tolist())
        elif r < 0.45:
            sub = matlab(p.answer)
        elif r < 0.8:
            m = p.mistakes[rng.integers(len(p.mistakes))]
            sub = json.dumps(np.round(m.answer, 6).tolist())
        elif r < 0.9:
            bad = p.answer.copy()
            bad[:, rng.integers(6)] += 1
            sub = json.dumps(np.round(bad, 4).tolist())
        elif r < 0.95:
            sub = json.dumps(np.round(p.answer, 1).tolist())
        else:
            sub = "[[1, 2], [3"
        subs.append((p, sub))
    keys = {id(p): prepare(p) for p in parts}
    for prepared, label in ((False, "from Part objects"), (True, "from prepared keys")):
        t0 = time.perf_counter()
        counts = {}
        for p, sub in subs:
            g = grade(keys[id(p)] if prepared else p, sub)
            outcome = g.diagnosis or ("format error" if g.format_error else ("right" if g.score == 1 else "wrong"))
            counts[outcome] = counts.get(outcome, 0) + 1
        dt = time.perf_counter() - t0
        print(f"{label:20s}: {args.n} submissions in {dt:.2f} s = {args.n / dt:,.0f} graded/s (bar ≥ 5,000/s)")
    print("outcomes:", dict(sorted(counts.items(), key=lambda kv: -kv[1])))


if __name__ == "__main__":
    main()
