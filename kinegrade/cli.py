"""The ``kinegrade`` command: a thin layer over the library.

Bad input gives one clear line on stderr and exit status 2, never a traceback.
"""

from __future__ import annotations

import argparse
import json
import sys

import numpy as np

from . import __version__
from .solve import WHAT, format_prairielearn, load_robot, solve


def _numbers(name, text, degrees=False):
    try:
        values = [float(x) for x in text.replace(";", ",").split(",") if x.strip()]
    except ValueError:
        raise ValueError(f"{name}: expected comma-separated numbers such as 0.5,0.25,0.75; got {text!r}") from None
    arr = np.array(values)
    return np.radians(arr) if degrees else arr


def _matrix_file(name, path):
    try:
        with open(path) as fh:
            data = json.load(fh)
    except FileNotFoundError:
        raise ValueError(f"{name}: no such file {path!r}") from None
    except json.JSONDecodeError as exc:
        raise ValueError(f"{name}: {path!r} is not valid JSON ({exc.msg})") from None
    if isinstance(data, dict):
        data = data.get("T_sd", data.get("T"))
    return np.asarray(data, dtype=float)


def _cmd_solve(args):
    robot = load_robot(args.robot)
    theta = _numbers("--theta", args.theta, args.degrees) if args.theta else None
    theta_dot = _numbers("--theta-dot", args.theta_dot, args.degrees) if args.theta_dot else None
    theta0 = _numbers("--theta0", args.theta0, args.degrees) if args.theta0 else None
    target = _matrix_file("--target", args.target) if args.target else None
    what = [w.strip() for w in args.what.split(",") if w.strip()] if args.what else None
    report = solve(robot, theta, theta_dot, target, theta0, what)
    if args.json:
        out = {
            "robot": report.robot.name,
            "answers": {k: v.tolist() for k, v in report.answers.items()},
            "notes": list(report.notes),
        }
        if args.steps:
            out["steps"] = {
                k: [{"title": s.title, "latex": s.latex} for s in v] for k, v in report.steps.items()
            }
        print(json.dumps(out, indent=2))
        return 0
    print(f"# {report.robot.name} ({report.robot.joints})")
    for name, value in report.answers.items():
        print(f"{name} = {format_prairielearn(value)}")
        if args.steps and name in report.steps:
            _print_steps(report.steps[name])
    if args.steps:
        for name, steps in report.steps.items():
            if name not in report.answers:
                print(f"\n## {name}")
                _print_steps(steps)
    for note in report.notes:
        print(f"note: {note}")
    return 0


def _print_steps(steps):
    for s in steps:
        value = s.value
        shown = format_prairielearn(np.atleast_2d(value)) if isinstance(value, np.ndarray) else ""
        print(f"  - {s.title}: {shown}")


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="kinegrade", description="Kinematics problems, answer keys and grading.")
    parser.add_argument("--version", action="version", version=f"kinegrade {__version__}")
    sub = parser.add_subparsers(dest="command", required=True)
    p = sub.add_parser("solve", help="answers and worked steps for your own robot (JSON)")
    p.add_argument("robot", metavar="ROBOT.json")
    p.add_argument("--theta", help="joint values, comma-separated (radians unless --degrees)")
    p.add_argument("--theta-dot", help="joint rates, comma-separated")
    p.add_argument("--theta0", help="initial guess for --what ik")
    p.add_argument("--target", metavar="T.json", help="desired pose T_sd (a 4×4 JSON list) for ik")
    p.add_argument("--what", help=f"comma-separated subset of: {', '.join(WHAT)}")
    p.add_argument("--degrees", action="store_true", help="--theta/--theta-dot/--theta0 are in degrees")
    p.add_argument("--steps", action="store_true", help="print the worked steps")
    p.add_argument("--json", action="store_true", help="print JSON instead of text")
    p.set_defaults(func=_cmd_solve)
    return parser


def main(argv=None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return args.func(args)
    except ValueError as exc:
        print(f"kinegrade {args.command}: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
