"""Gradebook CSVs for Canvas's and Moodle's imports: their columns, the roster's columns kept, no lost grade."""

import csv
import io

import pytest

from kinegrade.grader import Grade
from kinegrade.notebooks.lms import CANVAS_COLUMNS, canvas_csv, grade_cell, lms_csv, moodle_csv
from kinegrade.notebooks.results import PartResult, Status, StudentResult


def _key(fields, columns, title="HW 3: Jacobians"):
    roster = list(columns)
    return {"title": title, "assignment": "hw3", "roster": roster, "roster_fields": ["student", *fields],
            "roster_columns": columns, "problems": [{"points": 6}, {"points": 4.5}]}


def _result(sid, status, points=0.0, detail=""):
    parts = {"p1_J_s": PartResult.of("p1_J_s", 0, "J_s", points, 10.5, Grade(points / 10.5, ""))} if points else {}
    return StudentResult(sid, status, detail, parts=parts, max=10.5)


ROWS = {"ada": _result("ada", Status.OK, 9.5), "bob": _result("bob", Status.MISSING),
        "cy": _result("cy", Status.GRADER_ERROR, detail="RuntimeError: x"),
        "dee": _result("dee", Status.KERNEL_FAILED, 3, "the kernel was killed (CPU or memory limit) in cell 4")}


def _read(text):
    return list(csv.reader(io.StringIO(text)))


def test_canvas_keeps_canvas_ids_and_has_the_points_possible_row():
    cols = {s: {"Student": f"{s.title()}, A", "ID": str(100 + k), "SIS User ID": f"u{k}", "SIS Login ID": f"{s}@uni",
                "Section": "L01", "email": f"{s}@uni"} for k, s in enumerate(["ada", "bob", "cy", "dee", "eve"])}
    text, notes = canvas_csv(_key(["Student", "ID", "SIS User ID", "SIS Login ID", "Section", "email"], cols), ROWS)
    table = _read(text)
    assert table[0] == [*CANVAS_COLUMNS, "HW 3: Jacobians"]
    assert table[1] == ["Points Possible", "", "", "", "", "10.5"]
    assert table[2] == ["Ada, A", "100", "u0", "ada@uni", "L01", "9.5"]
    assert [r[-1] for r in table[2:]] == ["9.5", "0", "", "3", ""]  # missing is 0; failed or never graded is empty
    assert notes == [] and text.endswith("\r\n")


def test_canvas_updates_an_existing_assignment_column_and_falls_back_to_student_ids():
    cols = {"ada": {"name": "Ada L", "HW 3: Jacobians (4411)": "7"}}
    text, notes = canvas_csv(_key(["name", "HW 3: Jacobians (4411)"], cols), ROWS)
    table = _read(text)
    assert table[0][-1] == "HW 3: Jacobians (4411)"
    assert table[2] == ["Ada L", "", "", "ada", "", "9.5"]
    assert len(notes) == 1 and "SIS Login ID" in notes[0]


def test_moodle_keeps_every_roster_column_and_needs_an_identifier():
    cols = {"ada": {"Email address": "ada@uni", "First name": "Ada"}, "bob": {"Email address": "bob@uni", "First name": "Bob"}}
    text, notes = moodle_csv(_key(["Email address", "First name"], cols), ROWS)
    assert _read(text) == [["student", "Email address", "First name", "HW 3: Jacobians"],
                           ["ada", "ada@uni", "Ada", "9.5"], ["bob", "bob@uni", "Bob", "0"]]
    assert notes == []
    _, notes = moodle_csv(_key(["First name"], {"ada": {"First name": "Ada"}}), ROWS)
    assert "map the student column" in notes[0]


def test_grade_cells_and_bad_names():
    assert grade_cell(_result("a", Status.OK, 2.0)) == "2"
    assert grade_cell(_result("a", Status.OTHER_STUDENT, detail="this is the workbook made for bob: not graded")) == "0"
    assert grade_cell(_result("a", Status.REJECTED_FILE, detail="not a regular file (a symbolic link): not graded")) == "0"
    assert grade_cell(_result("a", Status.OTHER_KEY, detail="made for another version (another key): not graded")) == ""
    assert grade_cell(_result("a", Status.NOT_ATTEMPTED)) == "0" and grade_cell(None) == ""
    # the decision is the status's, not its wording: a grader error that happens to read "ok" is still no grade
    assert grade_cell(_result("a", Status.GRADER_ERROR, detail="ok")) == ""
    with pytest.raises(ValueError, match="--lms: expected one of canvas, moodle; got 'blackboard'"):
        lms_csv("blackboard", _key([], {"ada": {}}), ROWS)


def test_item_statistics_per_part_with_titles_discrimination_and_section_histograms(tmp_path):
    """Issue 29: per part the mean, % full marks, % attempted, discrimination (top vs bottom 27 %), each diagnosis's
    share, the problem's title; a histogram per section; a full-credit note (a row read as a column) is no mistake."""
    from kinegrade.notebooks.gradebook import ITEM_COLUMNS, write_gradebook

    students = [f"s{k:02d}" for k in range(10)]
    columns = {s: {"section": "A" if k < 5 else "B"} for k, s in enumerate(students)}
    key = {"title": "HW", "assignment": "hw", "roster": students, "roster_fields": ["section"], "roster_columns": columns,
           "problems": [{"points": 4, "title": "Space Jacobian"}, {"points": 2, "title": "Twists"}],
           "students": {s: {"variables": [["p1_J_s", 0, "J_s"], ["p2_V_s", 1, "V_s"]]} for s in students}}
    rows = {}
    for k, s in enumerate(students):  # the strong half gets J_s right; V_s is right for everyone (two as a row)
        j = Grade(1.0, "") if k >= 5 else Grade(0.0, "", "space-body-swapped" if k % 2 else "transposed")
        v = Grade(1.0, "Correct.", "row-vector" if k < 2 else None)
        rows[s] = StudentResult(s, Status.OK, parts={"p1_J_s": PartResult.of("p1_J_s", 0, "J_s", 4.0 * j.score, 4.0, j),
                                                     "p2_V_s": PartResult.of("p2_V_s", 1, "V_s", 2.0, 2.0, v)}, max=6.0)
    write_gradebook(tmp_path, key, rows, "bwrap", [])
    items = {r["variable"]: r for r in csv.DictReader(open(tmp_path / "item-stats.csv"))}
    assert list(items["p1_J_s"]) == list(ITEM_COLUMNS)
    j, v = items["p1_J_s"], items["p2_V_s"]
    assert (j["title"], j["mean"], j["full_marks_pct"], j["attempted_pct"], j["discrimination"]) == ("Space Jacobian", "2.00", "50", "100", "1.00")
    assert j["diagnoses"] == "transposed 30%; space-body-swapped 20%"  # most common first
    assert (v["full_marks_pct"], v["discrimination"], v["diagnoses"]) == ("100", "0.00", "")  # the row-vector note is no mistake
    page = (tmp_path / "report.html").read_text()
    assert "1. Space Jacobian" in page and "score histogram of section A (5 students)" in page and "section B" in page
