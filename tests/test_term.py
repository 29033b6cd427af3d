"""A whole term (issue 29): rosters as LMSs export them, regrading what changed, overrides, late work, the
workbook's self-check, and Gradescope matching the roster's own columns.

Not in the "sandbox" xdist group: these grade a few ordinary notebooks (no attack, no time limit near its edge),
so they run beside the group's batches instead of after them.
"""

import csv
import json

import nbformat
import pytest

from gradescope_layout import layout as _layout, run as _run
from kinegrade.cli import main
from kinegrade.notebooks.assign import assign
from kinegrade.notebooks.batch import grade_notebooks
from kinegrade.notebooks.gradescope import gradescope_config, roster_problems, write_gradescope
from kinegrade.problems.spec import example_spec_path, spec_from_dict

SPEC = spec_from_dict({"title": "Gradescope term", "secret": "gradescope-term-secret", "problems": [
    {"type": "adjoint-twist", "points": 4}, {"type": "singularities", "points": 3}]})
ROSTER = {"ada@uni.edu": {"student": "ada@uni.edu", "name": "Ada"}, "bob@uni.edu": {"student": "bob@uni.edu", "name": "Bob"}}


def _solution(paths, sid):
    return nbformat.read(paths["solutions"] / f"{sid}.ipynb", 4)


def test_rosters_take_any_script_report_every_problem_at_once_and_read_canvas_s_export_as_exported(tmp_path, capsys):
    """Issue 29: garcía was refused though ids may hold letters; errors came one at a time; Canvas's own export
    failed on its "Points Possible" row."""
    from kinegrade.files import read_roster_rows
    from kinegrade.notebooks.submissions import match_files

    (tmp_path / "r.csv").write_text("student,email\ngarcía,mg@uni.edu\no'brien,ob@uni.edu\nZoë.K-1+x@uni,z@uni.edu\n")
    ids, rows = read_roster_rows(tmp_path / "r.csv")
    assert ids == ["garcía", "o'brien", "Zoë.K-1+x@uni"] and rows["o'brien"]["email"] == "ob@uni.edu"
    (tmp_path / "bad.csv").write_text("student\nann marie\nada\n\nADA\n../x\n")
    with pytest.raises(ValueError) as err:
        read_roster_rows(tmp_path / "bad.csv")
    said = str(err.value)
    assert "3 problems" in said and all(f"line {k}:" in said for k in (2, 5, 6)) and "line 3:" not in said  # (4 is blank)
    assert "'ADA' appears twice (as 'ada' on line 3" in said
    subs = tmp_path / "subs"
    subs.mkdir()
    (subs / "Garci\u0301a.ipynb").write_text("{}")  # a zip made on a Mac: NFD, and another case
    assert list(match_files(subs, ids)[0]) == ["garcía"]
    canvas = ("Student,ID,SIS User ID,SIS Login ID,Section,HW 3 (12345)\n"
              "    Points Possible,,,,,10.00\n"
              '"Doe, Jane",101,900101,jdoe,S1,\n'
              '"García, María",102,900102,mgarcia,S2,\n'
              '"Student, Test",999,,,S1,\n')
    (tmp_path / "canvas.csv").write_text(canvas, encoding="utf-8-sig")
    notes = []
    ids, rows = read_roster_rows(tmp_path / "canvas.csv", notes)
    assert ids == ["jdoe", "mgarcia"] and rows["jdoe"]["Student"] == "Doe, Jane" and rows["mgarcia"]["SIS User ID"] == "900102"
    assert notes == ["--roster: line 2 skipped: Canvas's points row ('Points Possible')",
                     "--roster: line 5 skipped: Canvas's test student ('Student, Test')",
                     "--roster: a Canvas gradebook export: student ids from its 'SIS Login ID' column"]
    assert main(["key", str(example_spec_path("screws")), "--roster", str(tmp_path / "canvas.csv"), "--out", str(tmp_path / "k")]) == 0
    assert "note: --roster: line 2 skipped: Canvas's points row" in capsys.readouterr().out
    assert (tmp_path / "k" / "mgarcia.html").is_file()


def test_the_workbook_s_self_check_passes_every_key_and_names_what_to_fix():
    """Issue 29: students could not check their work before handing in (otter's grader.check()); the check knows no
    answer, only each part's form."""
    import contextlib
    import io

    import numpy as np

    from kinegrade import problems
    from kinegrade.render.sheet import problem_sheet
    from kinegrade.render.workbook import self_check_source, variable

    for t in problems.types():
        for seed, options in ((1, {}), (2, {"case": "none"} if t.startswith("ik-") and "case" in problems.problem_type(t).options else {})):
            inst = problems.generate(t, seed, **options)
            src = self_check_source([problem_sheet(inst.student_view(), 1)])
            assert all(f"{x:.6g}" not in src for p in inst.parts for x in p.answer.ravel() if abs(x) > 1.5 and x != int(x))
            given = {variable(0, p.name): (float(p.answer[0, 0]) if p.kind.is_number else p.answer) for p in inst.parts}
            out = io.StringIO()
            with contextlib.redirect_stdout(out):
                exec(src, {"np": np} | given)
            assert out.getvalue().endswith("Every answer has the form its part asks.\n"), (t, out.getvalue())
            wrong = dict(given)
            first = inst.parts[0]
            wrong[variable(0, first.name)] = None
            out = io.StringIO()
            with contextlib.redirect_stdout(out):
                exec(src, {"np": np} | wrong)
            assert f"{variable(0, first.name)}: not set yet" in out.getvalue() and "1 answer(s) to fix" in out.getvalue()


def test_overrides_adjust_a_part_or_a_total_everywhere_and_survive_reruns(tmp_path):
    """Issue 29: no way to override one score; now a part's points or the total, with a reason, in grades.csv, the LMS
    CSV and the feedback page, kept for later runs and never written into results.jsonl."""
    spec = spec_from_dict({"title": "Overrides", "secret": "overrides-secret-1", "problems": [{"type": "twist-from-rates"}]})
    roster = {"ann": {"student": "ann", "SIS Login ID": "ann"}, "ben": {"student": "ben", "SIS Login ID": "ben"}}
    paths = assign(spec, roster, tmp_path / "a", execute_solutions=False)
    subs = tmp_path / "subs"
    subs.mkdir()
    for sid in roster:
        nbformat.write(nbformat.read(paths["students"] / f"{sid}.ipynb", 4), subs / f"{sid}.ipynb")  # nothing answered
    out = tmp_path / "out"
    bad = tmp_path / "bad.csv"
    bad.write_text("student,part,score,reason\nzed,total,3,x\nann,p1_nope,1,y\nben,p1_V_s,99,z\nann,total,2,\n")
    with pytest.raises(ValueError) as err:
        grade_notebooks(subs, paths["key"], out, overrides=bad, progress=False)
    assert all(f"line {k}:" in str(err.value) for k in (2, 3, 4, 5)) and "4 problems" in str(err.value)
    good = tmp_path / "ok.csv"
    good.write_text("student,part,score,reason\nann,p1_V_s,0.5,\"used body twist, method right\"\nben,total,1,regrade request\n")
    r = grade_notebooks(subs, paths["key"], out, overrides=good, progress=False, lms=("canvas",))
    rows = {row.student: row for row in r["rows"]}
    assert rows["ann"].total == 0.5 and rows["ben"].total == 1.0 and rows["ben"].graded_total == 0.0
    grades = {g["student"]: g for g in csv.DictReader(open(out / "grades.csv"))}
    assert (grades["ann"]["total"], grades["ann"]["graded_total"], grades["ann"]["p1_V_s_points"]) == ("0.5", "0", "0.5")
    assert grades["ben"]["adjusted"] == "total set to 1 (regrade request)"
    canvas = list(csv.reader(open(out / "grades-canvas.csv")))
    assert [row[-1] for row in canvas[2:]] == ["0.5", "1"]
    page = (out / "feedback" / "ann.html").read_text()
    assert "Total: 0.5 / 1" in page and "Adjusted by the instructor: used body twist, method right." in page
    assert page.count('<header class="kg-score">') == 1
    stored = [json.loads(line) for line in open(out / "results.jsonl")]
    assert {s["student"]: s["total"] for s in stored} == {"ann": 0.0, "ben": 0.0}  # as graded
    r = grade_notebooks(subs, paths["key"], out, progress=False)  # a later run: the kept overrides still apply
    assert {row.student: row.total for row in r["rows"]} == {"ann": 0.5, "ben": 1.0}
    empty = tmp_path / "none.csv"
    empty.write_text("student,part,score,reason\n")
    r = grade_notebooks(subs, paths["key"], out, overrides=empty, progress=False)
    assert {row.student: row.total for row in r["rows"]} == {"ann": 0.0, "ben": 0.0}
    assert "Adjusted by the instructor" not in (out / "feedback" / "ann.html").read_text()


def test_a_term_of_three_rounds_changed_files_late_work_and_an_override(tmp_path, capsys):
    """Issue 29's term: first grading; two files changed and one late; one override. grades.csv and the Canvas CSV
    are right after each round, and an unchanged row is never graded again (a fixed resubmission kept its old score,
    "already graded, kept", with no warning); then --student regrades only the students it names."""
    spec = spec_from_dict({"title": "Term", "secret": "term-secret-1", "problems": [{"type": "screw-axis", "points": 10}],
                           "late": {"due": "2026-10-01T23:59:00-04:00", "penalty_per_day": 0.1, "max_days": 5}})
    roster = {s: {"student": s, "SIS Login ID": s} for s in ("ann", "ben", "cy", "dee", "eve")}
    paths = assign(spec, roster, tmp_path / "a", execute_solutions=False)
    subs, out = tmp_path / "subs", tmp_path / "out"
    subs.mkdir()

    def hand_in(sid, right, name=None):
        nb = nbformat.read(paths["solutions" if right else "students"] / f"{sid}.ipynb", 4)
        nbformat.write(nb, subs / (name or f"{sid}.ipynb"))

    def tables():
        grades = {g["student"]: g for g in csv.DictReader(open(out / "grades.csv"))}
        canvas = {row[3]: row[-1] for row in list(csv.reader(open(out / "grades-canvas.csv")))[2:]}
        return grades, canvas

    for sid in ("ann", "ben", "cy", "dee"):
        hand_in(sid, right=sid in ("ann", "cy"))
    r1 = {r.student: r for r in grade_notebooks(subs, paths["key"], out, progress=False, lms=("canvas",))["rows"]}
    grades, canvas = tables()
    assert [grades[s]["total"] for s in roster] == ["10", "0", "10", "0", "0"] and canvas["eve"] == "0"
    # Round 2: ben and dee fix their work; eve hands in two days late (by the times the LMS exported).
    hand_in("ben", right=True)
    hand_in("dee", right=True)
    hand_in("eve", right=True)
    (tmp_path / "times.csv").write_text("student,time\neve,2026-10-03T12:00:00-04:00\nann,2026-10-01T20:00:00-04:00\n")
    r = grade_notebooks(subs, paths["key"], out, progress=False, lms=("canvas",), submitted_at=tmp_path / "times.csv")
    r2 = {row.student: row for row in r["rows"]}
    assert sorted(r["regraded"]) == ["ben", "dee"] and r["graded"] == 3  # ben, dee again; eve for the first time
    assert r2["ann"].notes == r1["ann"].notes and r2["cy"].seconds == r1["cy"].seconds  # untouched rows
    grades, canvas = tables()
    assert (grades["eve"]["total"], grades["eve"]["graded_total"], grades["eve"]["days_late"]) == ("8", "10", "2")
    assert canvas == {"ann": "10", "ben": "10", "cy": "10", "dee": "10", "eve": "8"}
    # Round 3: an override for dee (a part set by hand), and a file Canvas marked late with no time known.
    (tmp_path / "ov.csv").write_text("student,part,score,reason\ndee,p1_S,7,copied the axis from the lecture slide\n")
    (subs / "ann.ipynb").unlink()
    hand_in("ann", right=True, name="ann_late_12345_67890_hw.ipynb")
    r = grade_notebooks(subs, paths["key"], out, progress=False, lms=("canvas",), submitted_at=tmp_path / "times.csv",
                        overrides=tmp_path / "ov.csv")
    assert r["graded"] == 0  # same bytes under another name: nothing to grade again
    grades, canvas = tables()
    assert (grades["dee"]["total"], grades["dee"]["graded_total"]) == ("7", "10") and "copied the axis" in grades["dee"]["adjusted"]
    assert canvas["dee"] == "7" and canvas["eve"] == "8" and grades["ann"]["days_late"] == ""  # ann: a time says on time
    (tmp_path / "times.csv").write_text("student,time\neve,2026-10-03T12:00:00-04:00\n")
    r = grade_notebooks(subs, paths["key"], out, progress=False, submitted_at=tmp_path / "times.csv")
    ann = {row.student: row for row in r["rows"]}["ann"]
    assert ann.total == 10 and "marked late in its file name by the LMS; no time known, so no penalty" in ann.notes
    assert r["graded"] == 0 and r["regraded"] == {}  # nothing changed: nothing graded
    hand_in("cy", right=False)
    assert main(["notebooks", "grade", str(subs), "--key", str(paths["key"]), "--out", str(out), "--student", "BEN",
                 "--jobs", "1", "--submitted-at", str(tmp_path / "times.csv")]) == 0
    said = capsys.readouterr().out
    assert "graded 1 notebooks" in said and "ben: graded again (--student)" in said
    assert "cy: the file changed since it was graded; kept as graded (not named by --student)" in said
    with pytest.raises(ValueError, match="--student: not on this key's roster: 'zed'"):
        grade_notebooks(subs, paths["key"], out, students=["zed"], progress=False)


def test_an_ordinary_roster_is_matched_by_its_email_column_and_one_that_cannot_match_is_refused(tmp_path):
    """Issue 29: --match email compared Gradescope's e-mail with the roster's ids, and every student scored 0."""
    roster = {"jdoe": {"student": "jdoe", "name": "Jane Doe", "email": "jdoe@uni.edu", "section": "201"},
              "ann": {"student": "ann", "name": "Ann Lee", "email": "ALee@Uni.edu", "section": "202"}}
    paths = write_gradescope(SPEC, roster, tmp_path / "out", gradescope_config(), execute_solutions=False)
    root = _layout(tmp_path, paths, "jdoe", nbformat.writes(_solution(paths, "jdoe")).encode(),
                   [{"email": "JDoe@uni.edu ", "id": 7, "name": "Jane"}])
    r, res = _run(root)
    assert res is not None and res["score"] == 7.0, (r.stdout, r.stderr, res)
    bad = {"jdoe": {"student": "jdoe", "name": "Jane"}, "ann": {"student": "ann", "name": "Ann"}}
    with pytest.raises(ValueError, match=r"no e-mail column .* 2 of 2 ids are not e-mail addresses: line 2 \(jdoe\), line 3 \(ann\)"):
        write_gradescope(SPEC, bad, tmp_path / "bad", gradescope_config(), execute_solutions=False)
    half = {"jdoe": {"email": "jdoe@uni.edu"}, "ann": {"email": ""}, "bo": {"email": "JDOE@uni.edu"}}
    assert roster_problems(list(half), half, ["email"], "email") == [
        "line 3 (ann): no e-mail in the 'email' column", "line 4 (bo): e-mail 'JDOE@uni.edu' is also line 2's (jdoe)"]
    assert roster_problems(["a"], {}, [], "sid")[0].startswith("the roster has no SIS id column")


def test_gradescope_applies_the_late_policy_from_its_own_submission_time(tmp_path):
    spec = spec_from_dict({"title": "Late", "secret": "gradescope-late-secret", "problems": [{"type": "adjoint-twist", "points": 4}],
                           "late": {"due": "2026-10-01T23:59:00-04:00", "penalty_per_day": 0.25, "max_days": 3}})
    paths = write_gradescope(spec, ROSTER, tmp_path / "out", gradescope_config(), execute_solutions=False)
    users = [{"email": "ada@uni.edu", "id": 7, "name": "Ada"}]
    root = _layout(tmp_path, paths, "late", nbformat.writes(_solution(paths, "ada@uni.edu")).encode(), users)
    (root / "submission_metadata.json").write_text(json.dumps({"id": 1, "users": users, "created_at": "2026-10-02T10:00:00-04:00"}))
    r, res = _run(root)
    assert res is not None and res["score"] == 3.0, (r.stdout, r.stderr, res)  # one day late: 25% off the 4 points
    assert "handed in 1 day late: 25% off" in res["output"]


def test_a_submitted_at_file_that_is_not_utf8_is_a_clear_error(tmp_path):
    from kinegrade.notebooks.late import read_submitted_at

    (tmp_path / "t.csv").write_bytes("student,time\ngarcía,2026-10-01T10:00:00Z\n".encode("latin-1"))
    with pytest.raises(ValueError, match="--submitted-at: .* is not UTF-8 text"):
        read_submitted_at(tmp_path / "t.csv", ["garcía"])
