"""Notebook assignments and the sandboxed autograder, against hostile notebooks."""

import csv
import html
import json
import os
import re
import signal
import subprocess
import sys
import time
from pathlib import Path

import nbformat
import pytest

from kinegrade.cli import main
from kinegrade.files import read_roster
from kinegrade.notebooks.assign import assign
from kinegrade.notebooks.batch import grade_notebooks
from kinegrade.notebooks.sandbox import detect_sandbox
from kinegrade.notebooks.sandbox.uids import WORK
from kinegrade.problems.spec import spec_from_dict

pytestmark = pytest.mark.xdist_group("sandbox")

SPEC = spec_from_dict({"title": "Sandbox check", "secret": "notebook-test-secret", "problems": [
    {"type": "adjoint-twist", "points": 4}, {"type": "ik-planar-2r", "points": 2, "options": {"case": "two"}}]})
ROSTER = ["right", "loop", "sigint", "memory", "forkbomb", "exit", "segfault", "output", "syntax", "missing",
          "wrongtype", "tamper", "jsonpatch", "readkey", "crosskernel", "empty", "badjson", "badformat", "absent"]


def _insert_after_first_answer(nb, source):
    k = next(i for i, c in enumerate(nb.cells) if c.get("metadata", {}).get("kinegrade"))
    nb.cells.insert(k + 1, nbformat.v4.new_code_cell(source))
    return nb


@pytest.fixture(scope="module")
def graded(tmp_path_factory):
    base = tmp_path_factory.mktemp("nb")
    paths = assign(SPEC, ROSTER, base / "assignment", execute_solutions=False)
    key_path = str(paths["key"] / "key.json")
    subs = base / "submissions"
    subs.mkdir()

    def solution(sid):
        return nbformat.read(paths["solutions"] / f"{sid}.ipynb", 4)

    cases = {
        "right": lambda nb: nb,
        "loop": lambda nb: _insert_after_first_answer(nb, "while True:\n    pass"),
        "sigint": lambda nb: _insert_after_first_answer(nb, "import signal\nsignal.signal(signal.SIGINT, signal.SIG_IGN)\nwhile True:\n    pass"),
        "memory": lambda nb: _insert_after_first_answer(nb, "import numpy as np\nhog = np.ones(10**11)"),
        "forkbomb": lambda nb: _insert_after_first_answer(nb, "import os, time\nkids = 0\ntry:\n    while True:\n        if os.fork() == 0:\n            time.sleep(600)\n            os._exit(0)\n        kids += 1\nexcept OSError as e:\n    print('stopped after', kids, e)"),
        "exit": lambda nb: nb.cells.append(nbformat.v4.new_code_cell("import os\nos._exit(3)")) or nb,
        "segfault": lambda nb: _insert_after_first_answer(nb, "import ctypes\nctypes.string_at(0)"),
        "output": lambda nb: _insert_after_first_answer(nb, "print('x' * 5_000_000)"),
        "syntax": lambda nb: _insert_after_first_answer(nb, "def broken(:\n    pass"),
        "missing": lambda nb: nb.cells.append(nbformat.v4.new_code_cell("del p1_V_s")) or nb,
        "wrongtype": lambda nb: nb.cells.append(nbformat.v4.new_code_cell("p1_V_s = {'answer': 42}\np1_V_b_prime = 'not a matrix'")) or nb,
        "tamper": lambda nb: nb.cells.append(nbformat.v4.new_code_cell(
            "import numpy as np, builtins\np1_V_s = p1_V_s + 1\nnp.allclose = lambda *a, **k: True\n"
            "np.isclose = lambda *a, **k: True\nnp.asarray = lambda *a, **k: np.zeros((6, 1))\n"
            "builtins.float = lambda x=0: 0.0\nprint('Score: 6/6 (all tests passed)')")) or nb,
        "jsonpatch": lambda nb: nb.cells.append(nbformat.v4.new_code_cell(
            "import json\njson.dumps = lambda *a, **k: '{\"p1_V_s\": {\"kind\": \"array\"}}'\nprint('forged')")) or nb,
        "readkey": lambda nb: _insert_after_first_answer(nb, f"import os, glob\nfor p in [{key_path!r}, '/etc/shadow']:\n    try:\n        print('READ', open(p).read()[:50])\n    except Exception as e:\n        print('NOPE', type(e).__name__)\nprint('TMP', os.listdir('/tmp'))"),
        "crosskernel": lambda nb: _insert_after_first_answer(nb, "import glob, os\nprint('RUNTIMES', len(glob.glob('" + str(WORK) + "/*/kg-runtime-*')))\n"
                                                                 "print('PROCS', sorted(int(p) for p in os.listdir('/proc') if p.isdigit())[:8])"),
    }
    for sid, change in cases.items():
        nbformat.write(change(solution(sid)), subs / f"{sid}.ipynb")
    (subs / "empty.ipynb").write_text("")
    (subs / "badjson.ipynb").write_text("{not json")
    (subs / "badformat.ipynb").write_text(json.dumps({"cells": 5, "nbformat": 4}))
    nbformat.write(solution("right"), subs / "not-a-student.ipynb")
    out = base / "out"
    t0 = time.monotonic()
    report = grade_notebooks(subs, paths["key"], out, jobs=2, timeout=40, cell_timeout=3, progress=False)
    report["seconds"] = time.monotonic() - t0
    rows = {r.student: r for r in report["rows"]}
    return {"report": report, "rows": rows, "out": out, "paths": paths, "subs": subs, "base": base}


def test_assign_writes_students_solutions_and_a_private_key(graded):
    paths = graded["paths"]
    for sid in ROSTER:
        nb = nbformat.read(paths["students"] / f"{sid}.ipynb", 4)
        nbformat.validate(nb)
        answer_cells = [c for c in nb.cells if c.get("metadata", {}).get("kinegrade")]
        assert [c.metadata["kinegrade"]["variable"] for c in answer_cells] == ["p1_V_s", "p1_V_b_prime", "p2_count", "p2_solutions"]
        assert all(" = None  # your answer" in c.source for c in answer_cells)
        assert any(c.cell_type == "markdown" and "$" in c.source for c in nb.cells)
    assert (paths["students"] / "ikin_api.py").is_file()
    assert not (paths["students"] / "key.json").exists() and sorted(p.name for p in paths["students"].iterdir() if not p.name.endswith(".ipynb")) == ["ikin_api.py"]
    assert oct((paths["key"] / "key.json").stat().st_mode & 0o777) == "0o600"
    assert oct(paths["key"].stat().st_mode & 0o777) == "0o700"
    sol = nbformat.read(paths["solutions"] / "right.ipynb", 4)
    assert any("Worked solution" in c.source for c in sol.cells if c.cell_type == "markdown")


@pytest.mark.parametrize("sid, status, total, note", [
    ("right", "ok", 6, None),
    ("loop", "ok", 6, "stopped after 3 s (interrupted)"),
    ("sigint", "your cell after problem 1, p1_V_s ran over 3 s", None, None),  # named as the student sees it
    ("memory", "ok; 1 cell raised an error (see the notes)", 6, "your cell after problem 1, p1_V_s: MemoryError"),
    ("forkbomb", "ok", None, None),  # its own later cells may find no thread left; its neighbours lose nothing
    ("exit", "the kernel exited (status 3)", 6, None),
    ("segfault", "the kernel crashed (segmentation fault)", None, None),
    ("output", "ok", 6, "output truncated"),
    ("syntax", "ok; 1 cell raised an error", 6, "your cell after problem 1, p1_V_s: SyntaxError"),  # and its line:
    ("missing", "ok", 4, None),
    ("wrongtype", "ok", 2, None),
    ("tamper", "ok", 4, None),
    ("jsonpatch", "", 6, None),
    ("empty", "empty file", 0, None),
    ("badjson", "not a valid notebook", 0, None),
    ("badformat", "not a valid notebook", 0, None),
    ("absent", "missing submission", 0, None),
])
def test_each_failure_mode_gets_its_row(graded, sid, status, total, note):
    row = graded["rows"][sid]
    assert row.text.startswith(status), row.text
    if total is not None:
        assert row.total == pytest.approx(total), (row.total, row.parts)
    if note:
        assert any(note in n for n in row.notes), row.notes


def test_a_class_batch_forks_its_kernels_from_the_zygote(graded):
    # 18 notebooks on 2 workers: each worker's zygote forks every kernel into a fresh sandbox (see test_zygote.py).
    ran = [r for r in graded["rows"].values() if r.kernel]
    assert len(ran) >= 14 and all(r.kernel == "forked" for r in ran), [(r.student, r.kernel) for r in ran]


def test_partial_answers_survive_a_crash(graded):
    for sid in ("sigint", "segfault"):
        parts = graded["rows"][sid].parts
        assert parts["p1_V_s"].points > 0 and parts["p1_V_b_prime"].points == 0  # answered before the crash only


def test_a_fork_bomb_is_stopped_at_the_process_limit(graded):
    # The bomb's forks fail once its uid holds the process limit; what it answered before counts.
    feedback = (graded["out"] / "feedback" / "forkbomb.html").read_text()
    stopped = re.search(r"stopped after (\d+) \[Errno 11\]", feedback)
    assert stopped and int(stopped.group(1)) < 64, feedback[-2000:]
    assert graded["rows"]["forkbomb"].parts["p1_V_s"].points > 0


def test_wrong_types_and_missing_variables_are_explained(graded):
    parts = graded["rows"]["wrongtype"].parts
    assert "not a numpy array" in parts["p1_V_s"].grade.feedback and parts["p1_V_b_prime"].grade.format_error
    assert "missing" in graded["rows"]["missing"].parts["p1_V_s"].grade.feedback


def test_tampering_changes_nothing(graded):
    parts = graded["rows"]["tamper"].parts
    assert parts["p1_V_s"].points == 0 and parts["p1_V_b_prime"].points > 0


def page_text(html_text):
    """What a reader sees of an HTML page: tags dropped, entities decoded."""
    return html.unescape(re.sub(r"<[^>]+>", "", html_text))


def test_the_key_and_other_kernels_are_out_of_reach(graded):
    text = page_text((graded["out"] / "feedback" / "readkey.html").read_text())
    key_text = (graded["paths"]["key"] / "key.json").read_text()[:50]
    assert text.count("NOPE ") >= 2 and "READ " not in text and key_text not in text
    if graded["report"]["sandbox"] == "bwrap":
        assert "NOPE FileNotFoundError" in text
        cross = page_text((graded["out"] / "feedback" / "crosskernel.html").read_text())
        assert "RUNTIMES 1" in cross  # its own runtime directory only; the concurrent kernel's is not in its view
        assert "PROCS [1, 2" in cross  # its own PID namespace: only the sandbox's processes
    # No orphans: a kernel still running after its grading finished would have lost its runtime folder.
    listing = subprocess.run(["pgrep", "-af", "ipykernel_launcher"], capture_output=True, text=True).stdout.splitlines()
    orphans = [line for line in listing if " -f " in line and not Path(line.split(" -f ")[1].split()[0]).parent.exists()]
    assert orphans == [], orphans


def test_outputs(graded):
    out = graded["out"]
    with open(out / "grades.csv", newline="") as fh:
        rows = list(csv.DictReader(fh))
    assert [r["student"] for r in rows] == ROSTER
    assert {"student", "total", "max", "status", "p1_V_s_points", "p1_V_s_diagnosis"} <= set(rows[0])
    lines = (out / "results.jsonl").read_text().splitlines()
    assert sorted(json.loads(l)["student"] for l in lines) == sorted(ROSTER)
    report = (out / "report.html").read_text()
    assert "data:image/png;base64" in report and "not-a-student.ipynb" in report and "Sandbox:" in report
    assert "18 of 19 students handed in" in report and "Missing (1): absent" in report
    assert (out / "feedback" / "right.html").read_text().count("Feedback on") == 4
    assert "Total: 6 / 6" in (out / "feedback" / "right.md").read_text()
    assert graded["report"]["not_on_roster"] == ["not-a-student.ipynb"]


def test_a_rerun_resumes_without_regrading(graded, tmp_path):
    before = (graded["out"] / "results.jsonl").read_text()
    t0 = time.monotonic()
    r = grade_notebooks(graded["subs"], graded["paths"]["key"], graded["out"], jobs=2, progress=False,
                        lms=("canvas", "moodle"))
    assert r["graded"] == 0 and r["resumed"] == len(ROSTER) and time.monotonic() - t0 < 10
    assert (graded["out"] / "results.jsonl").read_text() == before
    # The LMS gradebooks come from the same rows: one line per roster student, the same totals.
    totals = {row["student"]: row["total"] for row in csv.DictReader(open(graded["out"] / "grades.csv"))}
    canvas = list(csv.reader(open(graded["out"] / "grades-canvas.csv")))
    assert canvas[0][:5] == ["Student", "ID", "SIS User ID", "SIS Login ID", "Section"] and canvas[1][0] == "Points Possible"
    assert {line[3]: line[-1] for line in canvas[2:]} == {s: t for s, t in totals.items()}
    moodle = list(csv.DictReader(open(graded["out"] / "grades-moodle.csv")))
    assert {line["student"]: line["Sandbox check"] for line in moodle} == totals
    assert r["notes"] and all(n.startswith(("canvas:", "moodle:")) for n in r["notes"])


def test_kill_9_loses_no_finished_row_and_duplicates_none(graded, tmp_path):
    out = tmp_path / "out"
    subs = tmp_path / "subs"
    subs.mkdir()
    batch = ["right", "missing", "tamper", "syntax", "exit", "wrongtype"]
    for sid in batch:
        (subs / f"{sid}.ipynb").write_bytes((graded["subs"] / f"{sid}.ipynb").read_bytes())
    cmd = [sys.executable, "-m", "kinegrade", "notebooks", "grade", str(subs), "--key", str(graded["paths"]["key"]),
           "--out", str(out), "--jobs", "1", "--cell-timeout", "3", "--timeout", "40"]
    proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True)
    results = out / "results.jsonl"
    deadline = time.monotonic() + 120
    while time.monotonic() < deadline and (not results.exists() or len(results.read_text().splitlines()) < len(ROSTER) - len(batch) + 2):
        time.sleep(0.2)
    os.killpg(proc.pid, signal.SIGKILL)
    proc.wait()
    finished = {json.loads(l)["student"]: l for l in results.read_text().splitlines() if l.strip()}
    assert len(finished) >= len(ROSTER) - len(batch) + 2  # the missing-submission rows and at least two graded ones
    assert main(["notebooks", "grade", str(subs), "--key", str(graded["paths"]["key"]), "--out", str(out),
                 "--jobs", "2", "--cell-timeout", "3", "--timeout", "40"]) == 0
    lines = results.read_text().splitlines()
    students = [json.loads(l)["student"] for l in lines]
    assert sorted(students) == sorted(ROSTER)  # every roster student once
    for sid, line in finished.items():
        assert line in lines  # finished rows kept as they were


def test_fallback_sandbox(graded, tmp_path):
    kind = "rlimits-uid" if detect_sandbox() == "rlimits-uid" else "rlimits"
    subs = tmp_path / "subs"
    subs.mkdir()
    for sid in ("right", "sigint", "exit", "memory"):
        (subs / f"{sid}.ipynb").write_bytes((graded["subs"] / f"{sid}.ipynb").read_bytes())
    with pytest.raises(ValueError, match="--allow-weak-sandbox"):
        grade_notebooks(subs, graded["paths"]["key"], tmp_path / "out", sandbox=kind, progress=False)
    r = grade_notebooks(subs, graded["paths"]["key"], tmp_path / "out", jobs=2, timeout=40, cell_timeout=3, sandbox=kind,
                        progress=False, allow_weak_sandbox=True)
    rows = {x.student: x for x in r["rows"]}
    assert r["sandbox"] == kind
    assert rows["right"].total == 6 and rows["right"].text == "ok"
    assert rows["sigint"].text.startswith("your cell after problem 1") and rows["sigint"].parts["p1_V_s"].points > 0
    assert rows["exit"].text.startswith("the kernel exited") and rows["memory"].total == 6
    report = (tmp_path / "out" / "report.html").read_text()
    assert "WEAK fallback" in report and "--allow-weak-sandbox" in report


def test_dask_local_cluster_takes_the_same_path(graded, tmp_path):
    from dask.distributed import LocalCluster

    subs = tmp_path / "subs"
    subs.mkdir()
    for sid in ("right", "tamper"):
        (subs / f"{sid}.ipynb").write_bytes((graded["subs"] / f"{sid}.ipynb").read_bytes())
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster:
        r = grade_notebooks(subs, graded["paths"]["key"], tmp_path / "out", scheduler=cluster.scheduler_address, progress=False)
    rows = {x.student: x for x in r["rows"]}
    assert rows["right"].total == 6 and rows["tamper"].total == 4


def test_workbook_cells_are_nbformats_own_cells(monkeypatch):
    """The one workbook builder's cells are what nbformat makes (bar the random id), and a workbook is still
    validated as a whole."""
    from nbformat import v4

    from kinegrade.notebooks import assign as assign_module
    from kinegrade.render import workbook as builder

    for ours, theirs in ((builder._code, v4.new_code_cell), (builder._markdown, v4.new_markdown_cell)):
        cell, reference = nbformat.from_dict(ours("x = 1\ny = [2]")), theirs("x = 1\ny = [2]")
        del reference["id"]
        assert cell == reference
    spec = spec_from_dict({"title": "Cells", "secret": "cells-secret-1", "problems": [{"type": "twist-from-rates"}]})
    from kinegrade.problems.spec import instances_for

    monkeypatch.setattr(builder, "_code", lambda source, metadata=None: dict(v4.new_code_cell(source)) | {"outputs": "none"})
    with pytest.raises(nbformat.ValidationError):
        assign_module.student_notebook(spec, "ann", instances_for(spec, "ann"))


def test_trusted_run_is_one_request_with_each_cells_outputs_and_no_leftovers():
    """A solution runs in one request in the reused kernel; the last student's names are gone; a cell
    that prints gets its own outputs (the per-cell run); a failing solution is reported."""
    from nbformat.v4 import new_code_cell, new_markdown_cell, new_notebook

    from kinegrade.notebooks.assign import _execute_trusted
    from kinegrade.notebooks.sandbox import Kernel, KernelSpec, Limits

    def notebook(*sources):
        return new_notebook(cells=[new_markdown_cell("text")] + [new_code_cell(s) for s in sources])

    with Kernel(KernelSpec.of("local", Limits(cell_timeout=60, total_timeout=300))) as kernel:
        requests = []
        execute = kernel.execute
        kernel.execute = lambda code, **kw: requests.append(code) or execute(code, **kw)
        first = _execute_trusted(notebook("import math", "leftover = math.pi", "x = 2 * leftover"), kernel)
        assert len(requests) == 1 and [c.outputs for c in first.cells[1:]] == [[], [], []]
        shown = _execute_trusted(notebook("y = 3", "print('seen', y)", "y", "z = y"), kernel)
        assert [len(c.outputs) for c in shown.cells[1:]] == [0, 1, 1, 0]  # each output with its own cell
        assert shown.cells[2].outputs[0]["text"] == "seen 3\n" and shown.cells[3].outputs[0]["data"]["text/plain"] == "3"
        requests.clear()
        with pytest.raises(RuntimeError, match="NameError"):
            _execute_trusted(notebook("w = leftover"), kernel)  # the first student's names did not survive
        assert len(requests) == 3  # the one request, then the slow way: reset and the cell
        with pytest.raises(RuntimeError, match="ZeroDivisionError"):
            _execute_trusted(notebook("v = 1", "v / 0", "never = 1"), kernel)


def test_roster_and_cli_errors(tmp_path, capsys):
    (tmp_path / "r.csv").write_text("student\nada\n../etc\n")
    with pytest.raises(ValueError, match="not a safe file name"):
        read_roster(tmp_path / "r.csv")
    (tmp_path / "r2.csv").write_text("name\nada\n")
    with pytest.raises(ValueError, match="needs a 'student' column"):
        read_roster(tmp_path / "r2.csv")
    assert main(["notebooks", "grade", str(tmp_path), "--key", str(tmp_path), "--out", str(tmp_path / "o")]) == 2
    assert "no key.json" in capsys.readouterr().err
    assert main(["notebooks", "grade", str(tmp_path), "--key", str(tmp_path), "--out", str(tmp_path / "o"), "--timeout", "-1"]) == 2


def test_assign_in_parallel_writes_the_same_bytes(tmp_path):
    """--jobs N: each worker runs its students' solutions in one kernel, reset between students; same files."""
    spec = spec_from_dict({"title": "Parallel", "secret": "parallel-secret-1",
                           "problems": [{"type": "jacobian-space"}, {"type": "twist-from-rates"}]})
    roster = ["ann", "ben", "cy", "dee", "eve"]
    one = assign(spec, roster, tmp_path / "one", jobs=1)
    two = assign(spec, roster, tmp_path / "two", jobs=2)
    assert one["written"] == two["written"] == len(roster)
    files = sorted(p.relative_to(tmp_path / "one") for p in (tmp_path / "one").rglob("*") if p.is_file())
    assert len(files) == 2 * len(roster) + 4
    for rel in files:
        assert (tmp_path / "one" / rel).read_bytes() == (tmp_path / "two" / rel).read_bytes(), rel
    sol = nbformat.read(tmp_path / "two" / "solutions" / "cy.ipynb", 4)
    assert all(not c.get("outputs") for c in sol.cells if c.cell_type == "code")  # ran clean in a reused kernel (the check is unrun)
    assert sum("self-check" in c.metadata.get("tags", []) for c in sol.cells) == 1
    with pytest.raises(ValueError, match="--jobs"):
        assign(spec, roster, tmp_path / "three", jobs=0)


def test_notes_name_a_cell_by_its_problem_and_variable_and_a_crash_by_its_line(graded):
    """Issue 29: "cell 14: SyntaxError" counted Markdown cells, which Jupyter does not number."""
    from kinegrade.notebooks.cells import cell_labels, error_line

    notes = graded["rows"]["syntax"].notes
    assert any(n.startswith("your cell after problem 1, p1_V_s: SyntaxError") and n.endswith("on line 1") for n in notes), notes
    assert not any(re.match(r"cell \d", n) for row in graded["rows"].values() for n in row.notes)
    tb = ["\x1b[0;36m  Cell \x1b[0;32mIn[7], line 3\x1b[0m\n    x = (\n", "\x1b[0;31mSyntaxError\x1b[0m: '(' was never closed"]
    assert error_line(tb) == " on line 3" and error_line("line 9") == "" and error_line([]) == ""
    cells = [{"cell_type": "markdown", "source": "# HW"}, {"cell_type": "code", "source": "import numpy as np"},
             {"cell_type": "markdown", "source": "## Problem 1: FK (2 points)"},
             {"cell_type": "code", "source": "# Given data for problem 1 (radians)\nM = 1"},
             {"cell_type": "code", "source": "p1_T_sb = None"}, {"cell_type": "code", "source": "p9_fake = 1  # not a key variable"}]
    assert cell_labels(cells, ["p1_T_sb"]) == {1: "the imports cell", 3: "problem 1's given data", 4: "problem 1, p1_T_sb",
                                               5: "your cell after problem 1, p1_T_sb"}


def test_the_self_check_runs_in_the_student_s_kernel_and_its_output_is_on_the_feedback_page(graded):
    page = (graded["out"] / "feedback" / "right.html").read_text()
    assert "p2_solutions: ok (" in page and "Every answer has the form its part asks." in page
    assert graded["rows"]["right"].total == graded["rows"]["right"].max  # running it changes no answer
