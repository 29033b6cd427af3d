"""PrairieLearn Jupyter workspace questions: the export, each variant's workbook, pl-test's checks, ikin_api.py."""

import json
import subprocess
import sys

import modern_robotics as mr
import numpy as np
import pytest

from kinegrade import problems
from kinegrade import reference as ref
from kinegrade.cli import main
from kinegrade.notebooks.assign import ikin_api
from kinegrade.prairielearn.export import export_course
from kinegrade.prairielearn.tester import check_course, check_info
from kinegrade.prairielearn.emulator.phases import Failure
from kinegrade.prairielearn.emulator.workspace import check_workspace
from kinegrade.prairielearn.workspace import IKIN_API_COURSE_FILE, WORKBOOK, workspace_files
from kinegrade.problems.spec import example_spec_path, load_spec, spec_from_dict

SEEDS = range(3)
#: Runs each workbook's code cells in order, in a fresh namespace per workbook (as a kernel would), and prints
#: the parameters cell's data; stdin holds one JSON list of notebooks.
RUN = r"""
import contextlib, io, json, sys
import numpy as np
out = []
for nb in json.load(sys.stdin):
    ns = {}
    for cell in nb["cells"]:
        if cell["cell_type"] == "code":
            with contextlib.redirect_stdout(io.StringIO()) as printed:
                exec(compile(cell["source"], "cell", "exec"), ns)
            assert "Traceback" not in printed.getvalue()
            if "parameters" in cell["metadata"].get("tags", []):
                given = {k: (np.asarray(v).tolist() if not isinstance(v, str) else v) for k, v in ns.items()
                         if not k.startswith("_") and not callable(v) and type(v).__name__ != "module"}
    out.append(given)
print(json.dumps(out))
"""


def _workspace_course(tmp_path_factory, name):
    """The shipped spec ``name`` exported with --workspace: (spec, course folder)."""
    out = tmp_path_factory.mktemp(f"plws-{name}")
    spec = load_spec(example_spec_path(name))
    export_course(spec, out, workspace=True)
    return spec, out


@pytest.fixture(scope="module")
def course(tmp_path_factory):
    return _workspace_course(tmp_path_factory, "demo")


@pytest.fixture(scope="module")
def ik_course(tmp_path_factory):
    """The course's own workflow: its IK homework (6 questions) as workspace questions."""
    return _workspace_course(tmp_path_factory, "ik")


def test_every_question_is_a_workspace_question_that_passes_the_schema_checks(course):
    spec, out = course
    qids = [f"{spec.slug}/{p.id}" for p in spec.problems]
    assert all(v == [] for v in check_info(out, qids).values())
    for qid in qids:
        info = json.loads((out / "questions" / qid / "info.json").read_text())
        assert info["singleVariant"] is True
        # the graded workbook is a pattern, so PrairieLearn does not require it (boxes graded without the workspace)
        assert info["workspaceOptions"] == {"image": "prairielearn/workspace-jupyterlab-python", "port": 8080,
                                            "home": "/home/jovyan", "gradedFiles": ["Workbook.ipyn[b]"],
                                            "environment": {"LAUNCH_FILE_NAME": WORKBOOK}}
        html = (out / "questions" / qid / "question.html").read_text()
        assert "<pl-workspace></pl-workspace>" in html and "<pl-file-preview>" in html
        assert "WORKSPACE = True" in (out / "questions" / qid / "server.py").read_text()
    assert (out / "serverFilesCourse" / IKIN_API_COURSE_FILE).read_bytes() == ikin_api()
    plain = _plain_question_files(out)
    assert "workspaceOptions" not in plain and "<pl-workspace>" not in plain


def _plain_question_files(out):
    """Without --workspace, a question is as before (no workspace options, no element)."""
    spec = spec_from_dict({"title": "Plain", "secret": "plain-secret-1", "problems": [{"type": "poe-fk"}]})
    target = out.parent / (out.name + "-plain")
    export_course(spec, target)
    q = target / "questions" / spec.slug / "poe-fk"
    return (q / "info.json").read_text() + (q / "question.html").read_text()


@pytest.mark.parametrize("type_id", problems.types())
def test_each_workbook_runs_and_holds_the_question_s_given_data(type_id, tmp_path):
    notebooks, views = [], []
    for seed in SEEDS:
        view = problems.generate(type_id, seed).student_view()
        files = workspace_files(view, "Title")
        assert [f["name"] for f in files] == [WORKBOOK, "ikin_api.py"]
        # shipped as contents: a workspace starts from the question's files, not the course's (a chunked deployment)
        assert files[1]["contents"].encode() == ikin_api() and "serverFilesCourseFile" not in files[1]
        (tmp_path / "ikin_api.py").write_text(files[1]["contents"])
        nb = json.loads(files[0]["contents"])
        import nbformat

        nbformat.validate(nbformat.from_dict(nb))
        notebooks.append(nb)
        views.append(view)
    run = subprocess.run([sys.executable, "-c", RUN], input=json.dumps(notebooks), capture_output=True, text=True,
                         cwd=tmp_path, timeout=120)
    assert run.returncode == 0, run.stderr[-2000:]
    for view, defined in zip(views, json.loads(run.stdout)):
        for name, value in view.given.items():
            if isinstance(value, str):
                assert defined[name] == value
            else:
                assert np.allclose(np.asarray(defined[name], float), np.asarray(value, float), rtol=0, atol=1e-12), name


def test_pl_test_runs_the_workspace_checks(ik_course, capsys):
    spec, out = ik_course  # every type's workbook runs in the test above; here pl-test's own checks on the IK set
    results = check_course(out, variants=2, seed=5, jobs=2)
    ok = [r for r in results if r.qid.startswith(spec.slug)]
    assert len(ok) == len(spec.problems) and all(not r.failures for r in ok), [r.failures for r in ok if r.failures]
    assert main(["pl-test", str(out), "--variants", "1", "--question", f"{spec.slug}/{spec.problems[0].id}"]) == 0


def _data(answer, notebook):
    return {"params": {"_workspace_files": [{"name": WORKBOOK, "contents": json.dumps(notebook)}]},
            "correct_answers": {"x": {"_type": "ndarray", "_value": answer}}}


def _nb(*cells):
    return {"nbformat": 4, "nbformat_minor": 5, "metadata": {},
            "cells": [{"id": f"c{k}", "cell_type": t, "metadata": {"tags": tags} if tags else {}, "source": src,
                       **({"outputs": [], "execution_count": None} if t == "code" else {})}
                      for k, (t, src, tags) in enumerate(cells)]}


@pytest.mark.parametrize("case,said", [
    ("answer in markdown", "holds the answer"), ("answer as given data", "is the answer"),
    ("no parameters cell", "no code cell tagged 'parameters'"), ("fails", "parameters cell fails"),
    ("traversal", "leaves the home directory"), ("missing", "sets no params"),
])
def test_the_workspace_check_can_fail(case, said, tmp_path):
    answer = [[1.2345], [2.5], [3.75]]
    params = ("code", "import numpy as np\nS = np.array([1.0, 2.0])", ["parameters"])
    notebook = {"answer in markdown": _nb(params, ("markdown", "The key is (1.2345, 2.5, 3.75).", None)),
                "answer as given data": _nb(("code", "x = [1.2345, 2.5, 3.75]", ["parameters"])),
                "no parameters cell": _nb(("code", "S = 1", None)),
                "fails": _nb(("code", "import no_such_module", ["parameters"]))}.get(case, _nb(params))
    data = _data(answer, notebook)
    if case == "traversal":
        data["params"]["_workspace_files"][0]["name"] = "../escape.ipynb"
    if case == "missing":
        del data["params"]["_workspace_files"]
    with pytest.raises(Failure, match=said):
        check_workspace(data, str(tmp_path), str(tmp_path), True, {"checks": 0})
    check_workspace(_data(answer, _nb(params)), str(tmp_path), str(tmp_path), True, {"checks": 0})  # and passes clean


@pytest.mark.parametrize("seed", range(40))
def test_ikin_api_matches_modern_robotics_and_the_reference(seed, tmp_path_factory):
    path = tmp_path_factory.getbasetemp() / "ikin_api_module"
    path.mkdir(exist_ok=True)
    (path / "ikin_api.py").write_bytes(ikin_api())
    sys.path.insert(0, str(path))
    try:
        import ikin_api as api
    finally:
        sys.path.remove(str(path))
    rng = np.random.default_rng(seed)
    n = int(rng.integers(2, 7))
    S = np.zeros((6, n))
    for i in range(n):
        w = rng.normal(size=3)
        w /= np.linalg.norm(w)
        S[:, i] = ref.revolute_screw(w, rng.uniform(-1, 1, 3)) if rng.random() < 0.8 else np.r_[0, 0, 0, w]
    M = ref.exp_twist(np.r_[0, 0, 1, 1, 0, 0], rng.uniform(-1, 1))
    M[:3, 3] += rng.uniform(-1, 1, 3)
    B = ref.body_screws_from_space(S, M)
    theta_true = rng.uniform(-1.5, 1.5, n)
    T = ref.fk_space(S, M, theta_true)
    start = theta_true + rng.normal(scale=0.3 if seed % 4 else 2.0, size=n)  # near (converges) or far (may not)
    for ours, theirs, screws, kind in ((api.IKinBody, mr.IKinBody, B, "body"), (api.IKinSpace, mr.IKinSpace, S, "space")):
        th, ok = ours(screws, M, T, start, 1e-3, 1e-3)
        th_mr, ok_mr = theirs(screws, M, T, start, 1e-3, 1e-3)
        r = (ref.ik_body(B, M, T, start) if kind == "body" else ref.ik_space(S, M, T, start))
        if not ok_mr:  # no convergence in 20 steps: the iterates wander chaotically, only the verdict is comparable
            assert not ok and not r.success, (kind, ok, r.success)
            continue
        assert ok == ok_mr == r.success, (kind, ok, ok_mr, r.success)
        assert np.allclose(th, th_mr, atol=1e-6) and np.allclose(r.theta, th, atol=1e-6), (kind, th, th_mr, r.theta)
        if ok:
            assert np.allclose(ref.fk_space(S, M, th), T, atol=1e-2)


def test_pl_test_fails_when_the_workbook_is_a_required_file(course, tmp_path):
    """The export before this fix named the workbook plainly: PrairieLearn then requires it, so a paper worker's
    submission and PrairieLearn's own tester (which never opens the workspace) are invalid. pl-test models that."""
    import shutil

    spec, out = course
    qid = f"{spec.slug}/{spec.problems[0].id}"
    assert [tuple(r.failures) for r in check_course(out, variants=1, question=qid)] == [()]
    old = tmp_path / "old"
    shutil.copytree(out, old)
    info_path = old / "questions" / qid / "info.json"
    info = json.loads(info_path.read_text())
    info["workspaceOptions"]["gradedFiles"] = [WORKBOOK]  # as exported before: a plain name is a required file
    info_path.write_text(json.dumps(info))
    (failures,) = [r.failures for r in check_course(old, variants=1, question=qid)]
    assert failures and "The following required files were missing: Workbook.ipynb" in " ".join(failures)


#: server.py's GRADING for a 5-point problem under the default policy.
GRADING = {"points": 5.0, "credit": {}, "tolerance": {}, "parts": {}}


def _variant(type_id="poe-fk", seed=3):
    from kinegrade.prairielearn import runtime

    options = {"robot": "random", "joints": "", "n": 3, "form": "space"} if type_id == "poe-fk" else {}
    data = {"params": {}, "correct_answers": {}, "variant_seed": seed, "options": {}}
    runtime.generate(data, type_id, options, GRADING, workspace=True)
    return runtime, data, options


def _submission(runtime, data, options, files=None):
    import copy

    sub = copy.deepcopy(data)
    raw = {name: json.dumps(np.asarray(value["_value"]).tolist()) if isinstance(value, dict) else value
           for name, value in data["correct_answers"].items()}
    sub.update({"raw_submitted_answers": raw, "submitted_answers": dict(raw), "format_errors": {}, "partial_scores": {},
                "score": 0.0, "feedback": {}})
    if files is not None:
        sub["submitted_answers"]["_files"] = files
    runtime.parse(sub, "poe-fk", options, GRADING)
    for name, text in raw.items():  # what pl-matrix-input's parse stores
        sub["submitted_answers"][name] = {"_type": "ndarray", "_value": json.loads(text)}
    runtime.grade(sub, "poe-fk", options, GRADING)
    return sub


@pytest.mark.parametrize("contents,said", [
    (b"{not json", "it is not JSON"), (b'{"cells": "x"}', "not a notebook in nbformat 4"), (b"\xff\xfe", "it is not JSON"),
])
def test_a_broken_saved_workbook_is_noted_and_the_boxes_still_graded(contents, said):
    import base64

    runtime, data, options = _variant()
    clean = _submission(runtime, data, options)
    assert clean["score"] == 1.0 and "workbook" not in clean["feedback"]
    nb = [{"name": WORKBOOK, "contents": base64.b64encode(json.dumps(_nb(("code", "x = 1", None))).encode()).decode()}]
    assert "workbook" not in _submission(runtime, data, options, nb)["feedback"]
    broken = _submission(runtime, data, options, [{"name": WORKBOOK, "contents": base64.b64encode(contents).decode()}])
    assert broken["score"] == clean["score"] and broken["partial_scores"] == clean["partial_scores"]
    assert said in broken["feedback"]["workbook"] and "graded as usual" in broken["feedback"]["workbook"]
    huge = _submission(runtime, data, options, [{"name": WORKBOOK, "contents": "A" * (8 * 1024 ** 2)}])
    assert "larger than 5 MB" in huge["feedback"]["workbook"] and huge["score"] == clean["score"]


def test_the_workbook_prints_what_each_box_takes_under_the_box_s_own_label():
    """A count and a choice print whole numbers (the number the grader accepts), labelled as the question's prompts."""
    for type_id, whole in (("ik-planar-2r", {"count"}), ("singularities", {"singular", "why"})):
        view = problems.generate(type_id, 4).student_view()
        nb = json.loads(workspace_files(view, "T")[0]["contents"])
        source = "".join(nb["cells"][-1]["source"])
        assert "what_to_type(" in source and "_" not in "".join(line.split(", what_to_type")[0] for line in
                                                                source.splitlines() if line.startswith("print("))
        for slot in view.slots:
            assert (f"{slot.name}, whole=True))" in source) == (slot.name in whole), (type_id, slot.name)
        helper = {"np": np}
        exec(source.split("\nprint(")[0], helper)  # the helper alone
        assert helper["what_to_type"](2.0, whole=True) == "2" and helper["what_to_type"](1.0, whole=True) == "1"
        assert helper["what_to_type"](0.25) == "0.25" and helper["what_to_type"]([1, 2]) == "[[1.0], [2.0]]"
