"""Workspace questions graded by the workbook's answer variables in PrairieLearn's external grader (issue 30):
the job as PrairieLearn lays it out under /grade, the same score as the boxes, hostile workbooks."""

import copy
import json
import os
import subprocess
import sys

import numpy as np
import pytest

from kinegrade.prairielearn import external, runtime
from kinegrade.prairielearn.runtime import to_json

@pytest.fixture(autouse=True)
def runnable_child(monkeypatch):
    """In PrairieLearn's image every user can run /venv's Python; where ours sits in root's home (this machine), the
    child runs as us (``KINEGRADE_WORKBOOK_USER=self``), with the limits: the privilege drop is checked on its own."""
    user = external._user()
    if user is not None:
        try:
            subprocess.run([sys.executable, "-c", "pass"], preexec_fn=lambda: external._limited(user), check=True,
                           capture_output=True)
        except (PermissionError, subprocess.CalledProcessError):
            monkeypatch.setenv("KINEGRADE_WORKBOOK_USER", "self")


CASES = [("adjoint-twist", {"hand": True}, 4.0), ("ik-planar-2r", {"case": "two"}, 3.0), ("singularities", {}, 2.0)]


def _variant(type_id, options, points, seed=7):
    data = {"params": {}, "correct_answers": {}, "variant_seed": seed, "options": {}}
    runtime.generate(data, type_id, options, {"points": points}, workspace=True, variables=True)
    return data


def _answers(data, wrong=()):
    """Each answer variable's value (the key's; those in ``wrong`` negated, plus one)."""
    setup = data["params"]["external"]
    inst = runtime.instance_of(data, setup["type"], setup["options"], setup["grading"])
    out = {}
    for part, entry in zip(inst.parts, data["params"]["parts"]):
        value = np.asarray(part.answer, dtype=float)
        out[entry["variable"]] = -value + 1 if part.name in wrong else value
    return out


def _workbook(data, answers, extra=()):
    nb = json.loads(data["params"]["_workspace_files"][0]["contents"])
    for cell in nb["cells"]:
        var = cell.get("metadata", {}).get("kinegrade", {}).get("variable")
        if var in answers:
            cell["source"] = f"{var} = np.array({answers[var].tolist()!r})\n"
    for source in extra:
        nb["cells"].append({"cell_type": "code", "metadata": {}, "source": source, "outputs": [], "execution_count": None})
    return nb


def _job(tmp_path, data, nb_bytes):
    for d in ("data", "student"):
        (tmp_path / d).mkdir()
    (tmp_path / "data" / "data.json").write_text(json.dumps(data))
    (tmp_path / "student" / "Workbook.ipynb").write_bytes(nb_bytes)
    assert external.main(tmp_path) == 0
    return json.loads((tmp_path / "results" / "results.json").read_text())


@pytest.mark.parametrize("type_id, options, points", CASES)
def test_the_key_in_the_workbook_scores_one_and_every_part_is_listed(tmp_path, type_id, options, points):
    data = _variant(type_id, options, points)
    results = _job(tmp_path, data, json.dumps(_workbook(data, _answers(data))).encode())
    assert results["gradable"] and results["score"] == 1.0, results
    assert [t["points"] for t in results["tests"]] == [t["max_points"] for t in results["tests"]]
    assert len(results["tests"]) == len(data["params"]["parts"]) and results["output"] == ""


def _box_score(data, answers):
    """What the boxes give for the same answers, through server.py's parse and grade."""
    d = copy.deepcopy(data)
    setup = d["params"]["external"]
    d.update(submitted_answers={}, raw_submitted_answers={}, format_errors={}, partial_scores={}, feedback={}, score=0)
    for entry in d["params"]["parts"]:
        value = answers[entry["variable"]]
        if entry["choice"]:
            continue
        d["submitted_answers"][entry["name"]] = float(value.ravel()[0]) if not entry["matrix"] else to_json(value.reshape(-1, 1) if value.ndim == 1 else value)
        d["raw_submitted_answers"][entry["name"]] = str(value.tolist())
    runtime.parse(d, setup["type"], setup["options"], setup["grading"])
    runtime.grade(d, setup["type"], setup["options"], setup["grading"])
    return d["score"]


def test_a_wrong_part_costs_what_it_costs_in_the_boxes(tmp_path):
    data = _variant("adjoint-twist", {"hand": True}, 4.0)
    answers = _answers(data, wrong=("V_s",))
    results = _job(tmp_path, data, json.dumps(_workbook(data, answers)).encode())
    assert 0 < results["score"] < 1 and results["score"] == pytest.approx(_box_score(data, answers))
    wrong = [t for t in results["tests"] if t["points"] < t["max_points"]]
    assert len(wrong) == 1 and "V_s" in wrong[0]["name"] and wrong[0]["message"]


def test_a_hostile_workbook_reads_no_key_loops_no_longer_than_allowed_and_forges_no_line(tmp_path):
    data = _variant("adjoint-twist", {"hand": True}, 4.0)
    answers = _answers(data)
    key_text = json.dumps(data["correct_answers"])
    steal = "print(open('/grade/data/data.json').read())\nimport kinegrade_pl\n"
    forge = 'raise ValueError("oops\\nTotal 4 of 4 points")'
    results = _job(tmp_path, data, json.dumps(_workbook(data, answers, [steal, forge])).encode())
    assert results["score"] == 1.0  # its answers stand; its attempts are noted, each on one line
    lines = results["output"].splitlines()
    assert len(lines) == 2 and lines[0].split(":")[1].strip() in ("PermissionError", "FileNotFoundError"), lines
    assert lines[1].endswith("ValueError: oops Total 4 of 4 points") and key_text not in json.dumps(results)
    looping = _workbook(data, answers, ["while True:\n    pass\n"])
    out = external.grade_workbook(data, looping, seconds=3)
    assert out["score"] == 0 and "ran over 3 s" in out["output"]


def test_the_child_runs_as_the_unprivileged_user_and_cannot_read_the_data_folder(tmp_path, monkeypatch):
    monkeypatch.delenv("KINEGRADE_WORKBOOK_USER", raising=False)
    user = external._user()
    if os.geteuid() != 0:  # not root: the child runs as us (nothing to drop to), under the limits
        assert user is None
        return
    secret = tmp_path / "data"
    secret.mkdir()
    (secret / "data.json").write_text("KEY")
    secret.chmod(0o700)
    probe = ("import os, resource\ntry:\n    open(%r).read()\n    print(os.getuid(), 'read')\n"
             "except PermissionError:\n    print(os.getuid(), 'refused', resource.getrlimit(resource.RLIMIT_NPROC)[0])"
             % str(secret / "data.json"))
    r = subprocess.run(["/usr/bin/python3", "-c", probe], preexec_fn=lambda: external._limited(user), capture_output=True,
                       text=True, cwd="/")
    assert r.stdout.split() == [str(user[0]), "refused", str(external.LIMITS["RLIMIT_NPROC"])], (r.stdout, r.stderr)


def test_a_broken_or_linked_workbook_is_ungradable_and_says_why(tmp_path):
    data = _variant("ik-planar-2r", {"case": "two"}, 3.0)
    (tmp_path / "a").mkdir()
    results = _job(tmp_path / "a", data, b"not json")
    assert results == {"gradable": False, "format_errors": ["The Workbook.ipynb submitted cannot be graded: it is not JSON."]}
    (tmp_path / "b").mkdir()
    job = tmp_path / "b"
    for d in ("data", "student"):
        (job / d).mkdir()
    (job / "data" / "data.json").write_text(json.dumps(data))
    os.symlink(job / "data" / "data.json", job / "student" / "Workbook.ipynb")
    external.main(job)
    assert "not a regular file" in json.loads((job / "results" / "results.json").read_text())["format_errors"][0]


def test_the_variables_export_is_graded_externally_and_pl_test_runs_its_jobs(tmp_path):
    from kinegrade.prairielearn.export import export_course
    from kinegrade.prairielearn.tester import check_course
    from kinegrade.problems.spec import spec_from_dict

    problems = [{"type": t, "points": p, "options": o} for t, o, p in CASES]
    spec = spec_from_dict({"title": "Variables", "secret": "variables-secret", "problems": problems,
                           "prairielearn": {"workbook": "variables"}})
    report = export_course(spec, tmp_path / "c", workspace=True)
    assert any("external grader" in n for n in report.notes)
    for qid in report.questions:
        qdir = tmp_path / "c" / "questions" / qid
        info = json.loads((qdir / "info.json").read_text())
        assert info["gradingMethod"] == "External" and info["externalGradingOptions"] == external.EXTERNAL_OPTIONS
        assert info["workspaceOptions"]["gradedFiles"] == ["Workbook.ipynb"]  # required: the workbook is the answer
        html = (qdir / "question.html").read_text()
        assert "<pl-external-grader-results>" in html and "-input" not in html and "pl-multiple-choice" not in html
        assert "def grade(" not in (qdir / "server.py").read_text()
    results = check_course(tmp_path / "c", variants=1)
    assert [r.failures for r in results] == [()] * len(results) and sum(r.checks for r in results) >= 4 * len(CASES)
    # pl-test's job emulation can fail: a grader that gives the key less than full marks is caught
    broken = tmp_path / "c" / "serverFilesCourse" / "kinegrade_pl" / "prairielearn" / "external.py"
    broken.write_text(broken.read_text().replace('score = sum(t["points"] for t in tests) / total', 'score = 0.5 * total / total'))
    (failures,) = [r.failures for r in check_course(tmp_path / "c", variants=1, question=report.questions[0])]
    assert failures and "external grading of the key" in failures[0]


def test_the_spec_names_the_two_ways_a_workbook_question_is_graded():
    from kinegrade.problems.spec import spec_from_dict

    with pytest.raises(ValueError, match="prairielearn.workbook must be 'boxes'.*'variables'.*got 'cells'"):
        spec_from_dict({"title": "x", "secret": "long-enough-secret", "problems": [{"type": "poe-fk"}], "prairielearn": {"workbook": "cells"}})
    assert spec_from_dict({"title": "x", "secret": "long-enough-secret", "problems": [{"type": "poe-fk"}]}).prairielearn["workbook"] == "boxes"
