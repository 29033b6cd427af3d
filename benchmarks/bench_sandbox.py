"""How much a hostile neighbour slows an honest kernel, with and without a control group per kernel.

    python benchmarks/bench_sandbox.py [--spinners 50] [--seconds 3] [--autogroup-off]

Two sandboxed kernels at once (the grader's --jobs 2 on this 2-core machine): the honest
one runs a fixed CPU-bound cell and the parent times it; the neighbour starts
``--spinners`` busy processes. Printed: the honest cell's time alone, beside the spinners
with the per-kernel control groups (one CPU each), and beside them with the groups
switched off (what the per-uid process limit alone gives), as ratios to alone.

Where the kernel groups tasks per session (``kernel.sched_autogroup_enabled``, on by default
on desktop kernels), each sandbox's own session already shares the CPU fairly;
``--autogroup-off`` switches that off for the run (and back on after; root only), as on
servers built without it, which is where the red team saw a 13x slowdown.
"""

from __future__ import annotations

import argparse
import threading
import time
from pathlib import Path

from kinegrade.notebooks import kernel as kernel_module
from kinegrade.notebooks.sandbox import Kernel, KernelSpec, Limits, detect_sandbox
from kinegrade.notebooks.sandbox.cgroups import cgroups_available

HONEST = "s = 0\nfor i in range(6_000_000):\n    s += i * i\n"


def spin(n, seconds):
    return ("import os, time\nkids = []\n"
            f"for _ in range({n}):\n    pid = os.fork()\n    if pid == 0:\n        end = time.time() + {seconds}\n"
            "        while time.time() < end:\n            pass\n        os._exit(0)\n    kids.append(pid)\n"
            "for pid in kids:\n    os.waitpid(pid, 0)\n")


def honest_seconds(kind, limits, neighbour=None):
    with Kernel(KernelSpec.of(kind, limits)) as honest:
        honest.execute("x = 1")
        thread = None
        if neighbour is not None:
            box = {}

            def run():
                with Kernel(KernelSpec.of(kind, limits)) as k:
                    box["ready"] = True
                    k.execute(neighbour, collect=False)

            thread = threading.Thread(target=run)
            thread.start()
            while "ready" not in box:
                time.sleep(0.05)
            time.sleep(0.5)  # the spinners are up
        t0 = time.perf_counter()
        run = honest.execute(HONEST)
        elapsed = time.perf_counter() - t0
        assert run.status == "ok", run
        if thread is not None:
            thread.join()
        return elapsed


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--spinners", type=int, default=50)
    parser.add_argument("--seconds", type=float, default=3.0)
    parser.add_argument("--autogroup-off", action="store_true", help="switch off per-session scheduling for the run")
    args = parser.parse_args()
    autogroup = Path("/proc/sys/kernel/sched_autogroup_enabled")
    before = autogroup.read_text().strip() if autogroup.exists() else "absent"
    if args.autogroup_off and before == "1":
        autogroup.write_text("0")
    try:
        run(args, "off" if args.autogroup_off and before == "1" else before)
    finally:
        if args.autogroup_off and before == "1":
            autogroup.write_text("1")


def run(args, autogroup):
    kind = detect_sandbox()
    limits = Limits(cell_timeout=120, total_timeout=300, processes=args.spinners + 40)
    alone = min(honest_seconds(kind, limits) for _ in range(3))
    with_groups = honest_seconds(kind, limits, spin(args.spinners, max(args.seconds, 3 * alone)))
    real = kernel_module.make_cgroup
    kernel_module.make_cgroup = lambda *a, **k: None
    try:
        without = honest_seconds(kind, limits, spin(args.spinners, max(args.seconds, 3 * alone)))
    finally:
        kernel_module.make_cgroup = real
    print(f"sandbox {kind}; control groups here: {cgroups_available()}; neighbour: {args.spinners} spinning processes; "
          f"sched_autogroup: {autogroup}")
    print(f"{'honest cell':44s}{'seconds':>9s}{'vs alone':>10s}")
    print(f"{'alone':44s}{alone:9.2f}{1.0:10.2f}")
    print(f"{'beside the spinners, a group per kernel':44s}{with_groups:9.2f}{with_groups / alone:10.2f}")
    print(f"{'beside the spinners, no groups (uid limit)':44s}{without:9.2f}{without / alone:10.2f}")


if __name__ == "__main__":
    main()
