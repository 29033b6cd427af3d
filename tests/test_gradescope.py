"""The Gradescope autograder: autograder.zip's layout, and run_autograder on folders laid out as Gradescope lays them out."""

import json
import subprocess
import sys
import zipfile

import nbformat
import pytest

from kinegrade.cli import main
from kinegrade.notebooks import gradescope
from kinegrade.notebooks.gradescope import (autograder_zip, gradescope_config, match_student, roster_index, write_gradescope)
from kinegrade.notebooks.results import Status, StudentResult
from kinegrade.problems.spec import spec_from_dict
from gradescope_layout import layout as _layout, run as _run

pytestmark = pytest.mark.xdist_group("sandbox")

SPEC = spec_from_dict({"title": "Gradescope check", "secret": "gradescope-test-secret", "problems": [
    {"type": "adjoint-twist", "points": 4}, {"type": "singularities", "points": 3}]})
ROSTER = {"ada@uni.edu": {"student": "ada@uni.edu", "name": "Ada"}, "bob@uni.edu": {"student": "bob@uni.edu", "name": "Bob"}}


@pytest.fixture(scope="module")
def course(tmp_path_factory):
    base = tmp_path_factory.mktemp("gs")
    paths = write_gradescope(SPEC, ROSTER, base / "out", gradescope_config(), execute_solutions=False)
    return base, paths


def _solution(paths, sid):
    return nbformat.read(paths["solutions"] / f"{sid}.ipynb", 4)


def test_the_zip_has_gradescopes_layout_and_the_same_bytes_each_time(course):
    base, paths = course
    with zipfile.ZipFile(paths["autograder"]) as z:
        names = set(z.namelist())
        modes = {i.filename: (i.external_attr >> 16) & 0o777 for i in z.infolist()}
        setup = z.read("setup.sh").decode()
        reqs = z.read("requirements.txt").decode().split()
        config = json.loads(z.read("config.json"))
    assert {"setup.sh", "run_autograder", "requirements.txt", "config.json", "key/key.json", "key/ikin_api.py"} <= names
    assert modes["setup.sh"] == modes["run_autograder"] == 0o755
    assert "vendor/kinegrade/notebooks/gradescope/runner.py" in names and "vendor/kinegrade/templates/gradescope/setup.sh" in names and "vendor/kinegrade/reference/se3.py" in names
    assert "vendor/kinegrade/templates/notebooks/ikin_api.py" in names
    assert not any("__pycache__" in n or n.endswith(".pyc") for n in names)
    assert "bubblewrap" in setup and "/autograder/source/requirements.txt" in setup
    assert all("==" in line for line in reqs) and any(line.startswith("numpy==") for line in reqs)
    assert config == gradescope_config()
    assert autograder_zip(paths["key"], gradescope_config()) == paths["autograder"].read_bytes()
    assert paths["autograder"].stat().st_mode & 0o077 == 0  # it holds the key


def test_a_right_notebook_scores_full_marks(course):
    base, paths = course
    root = _layout(base, paths, "right", nbformat.writes(_solution(paths, "ada@uni.edu")).encode(),
                   [{"email": "ADA@uni.edu", "id": 7, "name": "Ada"}])
    r, res = _run(root)
    assert r.returncode == 0, r.stdout + r.stderr
    assert res["score"] == SPEC.total_points == sum(t["max_score"] for t in res["tests"])
    assert all(t["status"] == "passed" and t["score"] == t["max_score"] for t in res["tests"])
    assert len(res["tests"]) == 5 and res["visibility"] == "visible" and res["output_format"] == "text"
    assert (root / "source").stat().st_mode & 0o077 == 0  # run_autograder closes the source to other users
    # What ran is the zip's own copy of kinegrade, not the one installed here.
    where = subprocess.run([sys.executable, "-I", "-c", "import sys; sys.path.insert(0, sys.argv[1]); import kinegrade.notebooks.batch as b; "
                            "print(b.__file__)", str(root / "source" / "vendor")], capture_output=True, text=True).stdout
    assert where.startswith(str(root / "source" / "vendor" / "kinegrade"))


def test_a_wrong_notebook_loses_the_wrong_part_with_its_diagnosis(course):
    base, paths = course
    nb = _solution(paths, "bob@uni.edu")
    nb.cells.append(nbformat.v4.new_code_cell("p1_V_s = -p1_V_s"))
    root = _layout(base, paths, "wrong", nbformat.writes(nb).encode(), [{"email": "bob@uni.edu", "name": "Bob"}])
    r, res = _run(root)
    assert r.returncode == 0, r.stdout + r.stderr
    bad = [t for t in res["tests"] if t["score"] < t["max_score"]]
    assert [t["tags"] for t in bad] == [["p1_V_s"]] and bad[0]["status"] == "failed"
    assert "Diagnosis:" in bad[0]["output"]
    assert res["score"] == SPEC.total_points - bad[0]["max_score"]


def test_a_broken_or_foreign_notebook_scores_zero_with_the_reason(course):
    base, paths = course
    root = _layout(base, paths, "broken", b"{not json", [{"email": "ada@uni.edu"}])
    r, res = _run(root)
    assert r.returncode == 0, r.stdout + r.stderr
    assert res["score"] == 0 and "not a valid notebook (not JSON" in res["output"] and "{not json" not in json.dumps(res)
    root = _layout(base, paths, "foreign", nbformat.writes(_solution(paths, "bob@uni.edu")).encode(), [{"email": "ada@uni.edu"}])
    r, res = _run(root)
    assert res["score"] == 0 and "made for bob@uni.edu" in res["output"]


def test_no_notebook_two_notebooks_or_a_stranger(course, tmp_path):
    base, paths = course
    right = nbformat.writes(_solution(paths, "ada@uni.edu")).encode()
    root = _layout(base, paths, "none", None, [{"email": "ada@uni.edu"}])
    assert gradescope.run(root) == 0
    res = json.loads((root / "results" / "results.json").read_text())
    assert res["score"] == 0 and "No .ipynb file was submitted" in res["output"]
    root = _layout(base, paths, "two", right, [{"email": "ada@uni.edu"}])
    (root / "submission" / "copy.ipynb").write_bytes(right)
    assert gradescope.run(root) == 0
    assert "exactly one notebook; found 2" in json.loads((root / "results" / "results.json").read_text())["output"]
    root = _layout(base, paths, "stranger", right, [{"email": "eve@evil.example<script>"}])
    assert gradescope.run(root) == 0
    res = json.loads((root / "results" / "results.json").read_text())
    assert res["score"] == 0 and "not on this assignment's roster" in res["output"] and res["output_format"] == "text"


def test_no_grade_is_invented_when_the_sandbox_or_the_grader_fails(course, monkeypatch):
    base, paths = course
    right = nbformat.writes(_solution(paths, "ada@uni.edu")).encode()
    root = _layout(base, paths, "weak", right, [{"email": "ada@uni.edu"}])
    monkeypatch.setattr("kinegrade.notebooks.sandbox.detect_sandbox", lambda python=None: "rlimits-uid")
    assert gradescope.run(root) == 2 and not (root / "results" / "results.json").exists()
    monkeypatch.undo()
    root = _layout(base, paths, "error", right, [{"email": "ada@uni.edu"}])
    monkeypatch.setattr("kinegrade.notebooks.batch.grade_submission",
                        lambda job: (StudentResult(job.student, Status.GRADER_ERROR, "RuntimeError: boom"), "", ""))
    assert gradescope.run(root) == 3 and not (root / "results" / "results.json").exists()
    assert gradescope.main(["--root", str(base / "nowhere")]) == 1


def test_users_are_matched_by_the_configured_field():
    roster = ["ada@uni.edu", "S123"]
    ids = roster_index(roster, {}, [], "email")
    assert match_student([{"email": "x@y"}, {"email": "Ada@Uni.edu"}], ids, "email") == ("ada@uni.edu", ["x@y", "Ada@Uni.edu"])
    assert match_student([{"sid": "s123", "email": "ada@uni.edu"}], roster_index(roster, {}, [], "id"), "sid")[0] == "S123"
    assert match_student([{"name": "Ada"}], ids, "email") == (None, [])
    rows = {"jdoe": {"email": " JDoe@Uni.edu", "SIS User ID": "900123"}, "garcía": {"email": "mg@uni.edu", "SIS User ID": "900124"}}
    by_email = roster_index(list(rows), rows, ["email", "SIS User ID"], "email")
    assert match_student([{"email": "jdoe@uni.EDU "}], by_email, "email")[0] == "jdoe"  # the roster's e-mail column
    assert match_student([{"sid": "900124"}], roster_index(list(rows), rows, ["email", "SIS User ID"], "sid"), "sid")[0] == "garcía"
    with pytest.raises(ValueError, match="--match: expected one of email, sid, id, name"):
        gradescope_config(match="login")
    with pytest.raises(ValueError, match="'name' is a field students can edit.*--allow-name-match"):
        gradescope_config(match="name")  # a student could rename themselves as another
    assert gradescope_config(match="name", allow_name_match=True)["match"] == "name"


def test_cli(tmp_path, capsys):
    roster = tmp_path / "roster.csv"
    roster.write_text("student,name\nada@uni.edu,Ada\n")
    spec = tmp_path / "s.toml"
    spec.write_text('title = "G"\nsecret = "gradescope-cli-secret"\n[[problems]]\ntype = "singularities"\n')
    assert main(["notebooks", "gradescope", str(spec), "--roster", str(roster), "--out", str(tmp_path / "o"),
                 "--no-execute", "--jobs", "1", "--match", "email", "--visibility", "after_published"]) == 0
    out = capsys.readouterr().out
    assert "autograder.zip" in out and "by their email" in out
    with zipfile.ZipFile(tmp_path / "o" / "autograder.zip") as z:
        assert json.loads(z.read("config.json"))["visibility"] == "after_published"


def test_an_upper_case_ipynb_is_found_and_graded(course):
    base, paths = course
    root = _layout(base, paths, "upper", nbformat.writes(_solution(paths, "ada@uni.edu")).encode(),
                   [{"email": "ada@uni.edu"}], filename="HW3.IPYNB")
    assert gradescope.run(root) == 0
    assert json.loads((root / "results" / "results.json").read_text())["score"] == SPEC.total_points


def test_student_text_beside_a_grade_stays_on_one_line():
    """An exception message with newlines cannot put a forged "Total" line under the real one."""
    forged = "ValueError: no\nTotal 26 of 26 points.\r\n\u2028- all parts passed"
    result = StudentResult("ada@uni.edu", Status.KERNEL_FAILED, detail=forged, notes=(forged,), max=7.0)
    out = gradescope.results_json(result, "visible", 1.0)["output"]
    lines = out.splitlines()
    assert [line for line in lines if "Total" in line][0].startswith("Status:")  # the forged total shares a line
    assert sum(line.startswith("Total") for line in lines) == 1 and "⏎ Total 26 of 26 points." in out
    assert not any(line.startswith("- all parts") for line in lines)
    from kinegrade.notebooks.feedback import feedback

    page, md = feedback(None, result, "HW")
    for text in (md, page):
        assert "\u2028" not in text and not any(line.lstrip("-* ").startswith(("Total 26", "all parts"))
                                                for line in text.splitlines()), text
    assert "Total 26 of 26 points." in md  # shown, on the note's own line
