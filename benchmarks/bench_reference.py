"""Speed and IK success of kinegrade.reference against modern_robotics, in one run.

    python benchmarks/bench_reference.py [--robots 1000] [--targets 1000]

Prints best-of-7 times over the same random 6-joint robots (80% revolute with random
axes through points in [-1, 1]^3, 20% prismatic; random M) and the ratios
against the anchor measured in this run. Not a test: numbers vary by machine.
"""

from __future__ import annotations

import argparse
import time

import modern_robotics as mr
import numpy as np

from kinegrade.reference import (
    exp_twist,
    fk_jacobian_space_batch,
    fk_space,
    jacobian_space,
    log_transform,
    solve_ik,
)


def random_robot(rng, n=6):
    cols, rev = [], []
    for _ in range(n):
        w = rng.normal(size=3)
        w /= np.linalg.norm(w)
        if rng.random() < 0.8:
            q = rng.uniform(-1, 1, 3)
            cols.append(np.r_[w, -np.cross(w, q)])
            rev.append(True)
        else:
            cols.append(np.r_[0, 0, 0, w])
            rev.append(False)
    R = mr.MatrixExp3(mr.VecToso3(rng.normal(size=3)))
    M = mr.RpToTrans(R, rng.uniform(-1, 1, 3))
    return np.array(cols).T, M, np.array(rev)


def random_theta(rng, rev):
    return np.where(rev, rng.uniform(-np.pi, np.pi, rev.size), rng.uniform(-0.5, 0.5, rev.size))


def per_call_pair(anchor, ours, cases, repeat=7):
    """Best-of-``repeat`` mean time per call (µs) of two functions over the same cases.

    Passes alternate between the two, so drifts in machine load hit both alike;
    the minimum over passes is timeit's statistic (noise only ever adds time).
    """
    best = [float("inf"), float("inf")]
    for _ in range(repeat):
        for k, func in enumerate((anchor, ours)):
            t0 = time.perf_counter()
            for args in cases:
                func(*args)
            best[k] = min(best[k], (time.perf_counter() - t0) / len(cases))
    return best[0] * 1e6, best[1] * 1e6


def verified(S, M, theta, T):
    Tq = mr.FKinSpace(M, S, theta)
    R = Tq[:3, :3].T @ T[:3, :3]
    angle = np.arccos(np.clip((np.trace(R) - 1) / 2, -1, 1))
    return angle < 1e-3 and np.linalg.norm(Tq[:3, 3] - T[:3, 3]) < 1e-3


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--robots", type=int, default=1000)
    parser.add_argument("--targets", type=int, default=1000)
    args = parser.parse_args()
    rng = np.random.default_rng(2026)
    robots = [random_robot(rng) for _ in range(args.robots)]
    cases = [(S, M, random_theta(rng, rev)) for S, M, rev in robots]

    print(f"kinegrade.reference vs modern_robotics {mr.__version__ if hasattr(mr, '__version__') else '1.1.1'}"
          f" — {args.robots} random 6-joint robots, one configuration each; best of 7 interleaved passes")
    rows = []
    mr_fk, kg_fk = per_call_pair(lambda S, M, t: mr.FKinSpace(M, S, t), fk_space, cases)
    rows.append(("fk_space (single call)", mr_fk, kg_fk, "≥ 20×"))
    mr_js, kg_js = per_call_pair(lambda S, M, t: mr.JacobianSpace(S, t), lambda S, M, t: jacobian_space(S, t), cases)
    rows.append(("jacobian_space (single call)", mr_js, kg_js, "≥ 15×"))
    twists = [(rng.normal(size=6), rng.uniform(-3, 3)) for _ in range(args.robots)]
    mr_exp, kg_exp = per_call_pair(lambda V, t: mr.MatrixExp6(mr.VecTose3(V) * t), exp_twist, twists)
    rows.append(("exp_twist", mr_exp, kg_exp, ""))
    poses = [(mr.FKinSpace(M, S, t),) for S, M, t in cases]
    mr_log, kg_log = per_call_pair(mr.MatrixLog6, log_transform, poses)
    rows.append(("log_transform", mr_log, kg_log, ""))
    print(f"{'operation':32s}{'modern_robotics µs':>20s}{'kinegrade µs':>14s}{'speed-up':>10s}  bar")
    for name, a, b, bar in rows:
        print(f"{name:32s}{a:20.1f}{b:14.2f}{a / b:9.1f}×  {bar}")

    S, M, rev = robots[0]
    thetas = np.array([random_theta(rng, rev) for _ in range(1000)])
    reps = []
    for _ in range(7):
        t0 = time.perf_counter()
        fk_jacobian_space_batch(S, M, thetas)
        reps.append(time.perf_counter() - t0)
    batch = min(reps) / 1000 * 1e6
    mr_both = mr_fk + mr_js
    print(f"{'fk+J_s batched, N = 1000':32s}{mr_both:20.1f}{batch:14.2f}{mr_both / batch:9.0f}×  ≤ 3 µs per configuration")

    # IK from θ0 = 0 on reachable targets
    n_t = args.targets
    targets = [(S, M, mr.FKinSpace(M, S, random_theta(rng, rev))) for S, M, rev in robots[:n_t]]
    ours_ok = ours_false = ours_flag = 0
    times = []
    for S, M, T in targets:
        t0 = time.perf_counter()
        r = solve_ik(S, M, T)
        times.append(time.perf_counter() - t0)
        ok = verified(S, M, r.theta, T)
        ours_ok += ok
        ours_flag += r.success
        ours_false += r.success and not ok
    mr_ok = mr_false = mr_flag = 0
    mr_times = []
    for S, M, T in targets:
        t0 = time.perf_counter()
        theta, flag = mr.IKinSpace(S, M, T, np.zeros(6), 1e-3, 1e-3)
        mr_times.append(time.perf_counter() - t0)
        ok = verified(S, M, theta, T)
        mr_ok += ok
        mr_flag += flag
        mr_false += flag and not ok
    print(f"\nIK from θ0 = 0 on {n_t} reachable random 6-joint targets "
          "(verified: rotation error < 1e-3 rad and position error < 1e-3)")
    print(f"{'solver':32s}{'verified':>10s}{'flagged':>10s}{'false successes':>17s}{'median ms':>11s}")
    print(f"{'modern_robotics IKinSpace':32s}{100 * mr_ok / n_t:9.1f}%{100 * mr_flag / n_t:9.1f}%"
          f"{mr_false:17d}{1e3 * np.median(mr_times):11.2f}")
    print(f"{'kinegrade solve_ik':32s}{100 * ours_ok / n_t:9.1f}%{100 * ours_flag / n_t:9.1f}%"
          f"{ours_false:17d}{1e3 * np.median(times):11.2f}   bars: ≥ 99.5%, 0 false, ≤ 2 ms")


if __name__ == "__main__":
    main()
