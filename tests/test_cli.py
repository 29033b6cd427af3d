"""`kinegrade solve` on the seeds' robots, bad input, and plain (non-editable) installs."""

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import kinegrade
from kinegrade.cli import main

ROOT = Path(__file__).resolve().parents[1]
ROBOTS = ROOT / "examples" / "robots"


def run(capsys, *argv):
    code = main([str(a) for a in argv])
    out = capsys.readouterr()
    return code, out.out, out.err


def test_rrp_seed_pose(capsys):
    code, out, _ = run(capsys, "solve", ROBOTS / "rrp.json", "--theta", "0.25,0.5,0.75", "--what", "fk")
    assert code == 0
    assert "T_sb = [[0.68163876, 0.73168887, 0, -0.53662226], [0.73168887, -0.68163876, 0, -1.36327752], [0, 0, -1, -6.75], [0, 0, 0, 1]]" in out


def test_prpr_seed_twists_as_columns(capsys):
    code, out, _ = run(capsys, "solve", ROBOTS / "prpr.json", "--theta", "0,0.5,0.75,1",
                       "--theta-dot", "0.1,0.2,0.3,0.4", "--what", "twist")
    assert code == 0
    assert "V_s = [[-0.6], [0], [0], [-0.1], [1.17418329], [2.72357921]]" in out
    assert "V_b = [[0], [0.6], [0], [-0.96148813], [0.1], [0.2608459]]" in out


def test_json_and_steps(capsys):
    code, out, _ = run(capsys, "solve", ROBOTS / "two_link_dh.json", "--theta", "45,170", "--degrees",
                       "--json", "--steps")
    data = json.loads(out)
    assert code == 0
    assert np.allclose(np.array(data["answers"]["J_geometric"])[0], [-0.0668, 0.2868], atol=5e-5)
    assert data["steps"]["T_0n"][-1]["title"] == "Forward kinematics"


def test_ik_from_a_target_file(capsys, tmp_path):
    from kinegrade.reference import fk_space
    from kinegrade.solve import load_robot

    robot = load_robot(ROBOTS / "prpr.json")
    T = fk_space(robot.screws_space(), robot.M, [0.3, 0.4, 0.5, 0.6])
    (tmp_path / "T.json").write_text(json.dumps(T.tolist()))
    code, out, _ = run(capsys, "solve", ROBOTS / "prpr.json", "--target", tmp_path / "T.json", "--what", "ik", "--json")
    theta = np.array(json.loads(out)["answers"]["theta_ik"]).ravel()
    assert code == 0 and np.abs(fk_space(robot.screws_space(), robot.M, theta) - T).max() < 1e-6


@pytest.mark.parametrize("argv, needle", [
    (["solve", "missing.json"], "no such file"),
    (["solve", ROBOTS / "rrp.json", "--theta", "1,2"], "theta: expected 3 joint values"),
    (["solve", ROBOTS / "rrp.json", "--theta", "a,b,c"], "--theta: expected comma-separated numbers"),
    (["solve", ROBOTS / "rrp.json", "--what", "everything"], "unknown item 'everything'"),
    (["solve", ROBOTS / "rrp.json", "--theta", "0,0,0", "--what", "twist"], "--theta-dot: needed"),
    (["solve", ROBOTS / "rrp.json", "--what", "fk"], "--theta: needed for 'fk'"),
    (["solve", ROBOTS / "rrp.json", "--what", "jacobian-space,manipulability"], "--theta: needed for 'jacobian-space', 'manipulability'"),
    (["solve", ROBOTS / "rrp.json", "--theta", "0,0,0", "--what", "manipulability", "--rows", "wz,up"], "--rows: expected distinct names"),
])
def test_bad_input_is_one_line_and_exit_2(capsys, argv, needle):
    code, out, err = run(capsys, *argv)
    assert code == 2 and needle in err and err.count("\n") == 1 and "Traceback" not in err


def test_degrees_convert_revolute_joints_only(capsys):
    from kinegrade.solve import load_robot

    robot = load_robot(ROBOTS / "prpr.json")
    code, out, _ = run(capsys, "solve", ROBOTS / "prpr.json", "--theta", "0.5,90,0.25,45", "--degrees", "--what", "fk", "--json")
    T = np.array(json.loads(out)["answers"]["T_sb"])
    assert code == 0 and np.allclose(T, robot.fk(np.array([0.5, np.pi / 2, 0.25, np.pi / 4])))  # d1, d3 are lengths


def test_manipulability_uses_the_rows_the_arm_moves_in(capsys):
    from kinegrade import reference as ref
    from kinegrade.solve import load_robot, moving_rows, solve

    arm = load_robot(ROBOTS / "two_link_dh.json")  # planar 2R: moves in ωz, vx, vy
    q = np.radians([45.0, 170.0])
    report = solve(arm, theta=q, what=["manipulability"])
    w = report.answers["manipulability"][0, 0]
    J = arm.jacobian_body(q)
    assert w > 0.01 and moving_rows(arm) == (2, 3, 4)
    l1, l2 = (abs(a) for a in np.asarray(arm.chain.dh)[:, 0])
    assert w == pytest.approx(np.sqrt(np.linalg.det(J[[2, 3, 4]].T @ J[[2, 3, 4]])))  # 3 rows, 2 joints: √det(Jᵀ J)
    assert ref.manipulability(J) == pytest.approx(0, abs=1e-9)  # the full 6×2 J: zero, what the old output printed
    assert "√det(Jᵀ J) of J_b's rows wz, vx, vy" in " ".join(report.notes)
    chosen = solve(arm, theta=q, what=["manipulability"], rows=["vx", "vy"]).answers["manipulability"][0, 0]
    assert chosen == pytest.approx(abs(np.linalg.det(J[[3, 4]])))  # the 2×2 planar position Jacobian: |det|
    assert chosen == pytest.approx(l1 * l2 * abs(np.sin(q[1])))  # the closed form l1 l2 |sin θ2|


def test_unreachable_ik_fails_loudly_and_the_shipped_target_is_reached(capsys, tmp_path):
    code, out, err = run(capsys, "solve", ROBOTS / "rrp.json", "--target", ROBOTS / "rrp_target.json", "--what", "ik")
    assert code == 0 and "converged" in out
    (tmp_path / "far.json").write_text(json.dumps({"T_sd": [[1, 0, 0, 50], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]}))
    code, out, err = run(capsys, "solve", ROBOTS / "rrp.json", "--target", tmp_path / "far.json", "--what", "ik")
    assert code == 1 and "no joint values reach the target" in err and "did not converge" in out
    code, out, _ = run(capsys, "solve", ROBOTS / "rrp.json", "--target", tmp_path / "far.json", "--what", "ik", "--json")
    assert code == 1 and json.loads(out)["failures"]


def test_bad_robot_files(capsys, tmp_path):
    cases = {
        "notjson.json": "{",
        "unknown.json": json.dumps({"M": np.eye(4).tolist(), "S": [[0]] * 6, "colour": 1}),
        "badM.json": json.dumps({"M": [[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 1, 1]], "S": [[0], [0], [1], [0], [0], [0]]}),
        "nojoints.json": json.dumps({"dh": [[0, 0, 0, 0]], "convention": "standard"}),
    }
    for name, text in cases.items():
        (tmp_path / name).write_text(text)
        code, _, err = run(capsys, "solve", tmp_path / name)
        assert code == 2 and err.startswith("kinegrade solve: "), (name, err)


def test_plain_install_outside_the_source_tree(tmp_path):
    """A non-editable install resolves every subpackage and the package data from site-packages."""
    target = tmp_path / "site"
    subprocess.run(
        [sys.executable, "-m", "pip", "install", "--quiet", "--no-deps",
         "--target", str(target), str(ROOT)],
        check=True, capture_output=True, cwd=tmp_path,
    )
    code = (
        "import importlib.resources as r, kinegrade, kinegrade.reference as ref, kinegrade.problems, "
        "kinegrade.grader, kinegrade.templates;"
        f"assert ref.__file__.startswith({str(target)!r}), ref.__file__;"
        "assert r.files('kinegrade.templates').joinpath('__init__.py').is_file();"
        "assert r.files('kinegrade.templates').joinpath('prairielearn', 'server.py.j2').is_file();"
        "assert r.files('kinegrade.problems').joinpath('specs', 'demo.toml').is_file();"
        "print(ref.fk_space([[0],[0],[1],[0],[0],[0]], [[1,0,0,0],[0,1,0,0],[0,0,1,0],[0,0,0,1]], [0])[0,0])"
    )
    env = dict(os.environ, PYTHONPATH=str(target))
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=tmp_path, env=env)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == "1.0"
    # From the repository root the local kinegrade/ folder comes first on sys.path: it must
    # still find its subpackages (the checkout and the installed copy agree).
    here = subprocess.run([sys.executable, "-c", "import kinegrade, kinegrade.reference, kinegrade.templates; print(kinegrade.__version__)"],
                          capture_output=True, text=True, cwd=ROOT, env=env)
    assert here.returncode == 0, here.stderr
    assert here.stdout.strip() == kinegrade.__version__
    for bare in ("reference", "grader", "problems", "templates"):
        assert not (target / bare).exists(), f"installed a bare top-level package {bare!r}"
    cli = subprocess.run([sys.executable, "-m", "kinegrade", "solve", str(ROBOTS / "rrp.json"), "--what", "screws"],
                         capture_output=True, text=True, cwd=tmp_path, env=env)
    assert cli.returncode == 0 and "S = [[0, 0, 0]" in cli.stdout
    spec = target / "kinegrade" / "problems" / "specs" / "ik.toml"
    export = subprocess.run([sys.executable, "-m", "kinegrade", "export", "prairielearn", str(spec), "--out", str(tmp_path / "course")],
                            capture_output=True, text=True, cwd=tmp_path, env=env)
    assert export.returncode == 0, export.stderr
    assert (tmp_path / "course" / "serverFilesCourse" / "kinegrade_pl" / "prairielearn" / "runtime.py").is_file()
