"""PrairieLearn export and the local tester: the demo course passes, broken questions fail."""

import json
import re
import os
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest

from kinegrade import problems
from kinegrade.cli import main
from kinegrade.prairielearn.export import INFO_KEYS, RUNTIME, export_course, question_uuid
from kinegrade.prairielearn.tester import check_course, format_table
from kinegrade.problems.spec import example_spec_path, load_spec

GOLDEN = Path(__file__).parent / "golden" / "prairielearn"
TOPICS = ("screws", "poe", "jacobians", "dh", "velocity", "statics", "ik")


@pytest.fixture(scope="module")
def demo_course(tmp_path_factory):
    out = tmp_path_factory.mktemp("pl") / "course"
    export_course(load_spec(example_spec_path("demo")), out)
    return out


def test_demo_course_passes_the_tester_on_10_variants_of_every_type(demo_course):
    """(``kinegrade pl-test`` runs 20 by default; the stress test draws hundreds of each type.)"""
    results = check_course(demo_course, variants=10, jobs=2)
    print(format_table(results))
    questions = [r for r in results if not r.qid.startswith("courseInstances/")]
    assert len(questions) == len(problems.types()) and len(results) == len(questions) + 2  # + course instance, assessment
    assert all(r.ok for r in results), [(r.qid, r.failures[:1]) for r in results if not r.ok]
    assert all(r.variants == 10 and r.checks >= 10 * 8 for r in questions)


def test_export_layout_and_info_json(demo_course):
    info_course = json.loads((demo_course / "infoCourse.json").read_text())
    assert {"uuid", "name", "title", "topics", "tags"} <= set(info_course)
    infos = [json.loads(p.read_text()) for p in sorted((demo_course / "questions").rglob("info.json"))]
    assert len({i["uuid"] for i in infos}) == len(infos) == len(problems.types())
    topics = {t["name"] for t in info_course["topics"]}
    tags = {t["name"] for t in info_course["tags"]}
    for info in infos:
        assert set(info) <= INFO_KEYS and info["type"] == "v3" and info["topic"] in topics and set(info["tags"]) <= tags
    qdir = demo_course / "questions" / "kinegrade-demo" / "jacobian-space"
    assert json.loads((qdir / "info.json").read_text())["uuid"] == question_uuid("kinegrade-demo/jacobian-space")
    assert not {"numeric", "by-hand"} & tags  # PrairieLearn's own default tags are not redefined
    runtime = demo_course / "serverFilesCourse" / "kinegrade_pl"
    assert (runtime / "prairielearn" / "runtime.py").is_file() and (runtime / "grader" / "grading.py").is_file()
    shipped = sorted(str(p.relative_to(runtime)) for p in runtime.rglob("*.py"))
    assert shipped == sorted(["__init__.py"] + list(RUNTIME))  # exactly the manifest, nothing by accident
    import re

    for f in runtime.rglob("*.py"):
        for line in f.read_text().splitlines():  # import statements, not docstring examples
            assert not re.match(r"\s*(from|import)\s+(kinegrade|prairielearn)\b", line), (f, line)


def test_export_is_deterministic(tmp_path):
    spec = load_spec(example_spec_path("demo"))
    export_course(spec, tmp_path / "a")
    export_course(spec, tmp_path / "b")
    files = sorted(p.relative_to(tmp_path / "a") for p in (tmp_path / "a").rglob("*") if p.is_file())
    assert files == sorted(p.relative_to(tmp_path / "b") for p in (tmp_path / "b").rglob("*") if p.is_file())
    for rel in files:
        assert (tmp_path / "a" / rel).read_bytes() == (tmp_path / "b" / rel).read_bytes(), rel


def test_merge_into_an_existing_course_touches_nothing_else(tmp_path):
    course = tmp_path / "course"
    (course / "questions" / "theirs").mkdir(parents=True)
    (course / "serverFilesCourse").mkdir()
    files = {
        "infoCourse.json": '{"uuid": "1b4bd1a7-0000-4000-8000-000000000000", "name": "X", "title": "Theirs", "topics": []}\n',
        "questions/theirs/info.json": '{"uuid": "2b4bd1a7-0000-4000-8000-000000000000", "type": "v3", "title": "t", "topic": "t"}\n',
        "questions/theirs/question.html": "<p>theirs</p>\n",
        "serverFilesCourse/their_lib.py": "X = 1\n",
    }
    for rel, text in files.items():
        (course / rel).write_text(text)
    report = export_course(load_spec(example_spec_path("poe")), course)
    assert not report.created_course
    for rel, text in files.items():
        if rel != "infoCourse.json":  # which gains only the topics and tags the new questions use
            assert (course / rel).read_text() == text
    assert (course / "questions" / "product-of-exponentials" / "poe-fk" / "server.py").is_file()
    info = json.loads((course / "infoCourse.json").read_text())
    assert info["title"] == "Theirs"  # their course keeps its identity
    assert {"product of exponentials"} <= {t["name"] for t in info["topics"]}  # and gains the topics its new questions use
    assert "kinegrade-by-hand" in {t["name"] for t in info["tags"]}


@pytest.mark.parametrize("topic", TOPICS)
def test_golden_export_one_question_per_topic(tmp_path, topic):
    export_course(load_spec(example_spec_path(topic)), tmp_path)
    spec = load_spec(example_spec_path(topic))
    qdir = tmp_path / "questions" / spec.slug / spec.problems[0].id
    for name in ("info.json", "question.html", "server.py"):
        golden = GOLDEN / topic / name
        produced = re.sub(r'RUNTIME = "[^"]+"', 'RUNTIME = "<the runtime id>"', (qdir / name).read_text())  # changes with the code
        if os.environ.get("KINEGRADE_UPDATE_GOLDEN"):
            golden.parent.mkdir(parents=True, exist_ok=True)
            golden.write_text(produced)
        assert produced == golden.read_text(), f"{topic}/{name} differs from the golden file"


def test_runtime_runs_without_kinegrade(demo_course):
    qdir = demo_course / "questions" / "kinegrade-demo" / "ik-spherical-wrist"
    code = textwrap.dedent("""
        import importlib.util, json, sys
        for poisoned in ("kinegrade", "matplotlib", "jinja2", "nbformat", "tomllib", "latex2mathml", "markupsafe"):
            sys.modules[poisoned] = None     # importing any of them now fails
        sys.path.insert(0, sys.argv[1])
        spec = importlib.util.spec_from_file_location("server", "server.py")
        server = importlib.util.module_from_spec(spec); spec.loader.exec_module(server)
        data = {"params": {}, "correct_answers": {}, "variant_seed": 12345, "options": {}}
        server.generate(data)
        sols = data["correct_answers"]["solutions"]["_value"]
        data.update({"submitted_answers": {"count": 8, "solutions": data["correct_answers"]["solutions"]},
                     "raw_submitted_answers": {}, "format_errors": {}, "partial_scores": {}, "score": 0.0, "feedback": {}})
        server.grade(data)
        data["filename"] = "figure.svg"
        svg = server.file(data)
        print(json.dumps({"score": data["score"], "shape": [len(sols), len(sols[0])], "svg": svg[:4],
                          "mods": sorted(m for m in sys.modules if m == "kinegrade" or m.startswith("kinegrade."))}))
    """)
    out = subprocess.run([sys.executable, "-c", code, str(demo_course / "serverFilesCourse")], cwd=qdir,
                         capture_output=True, text=True, check=True)
    result = json.loads(out.stdout)
    assert result["score"] == 1.0 and result["shape"] == [6, 8] and result["svg"] == "<svg"
    assert result["mods"] == ["kinegrade"]  # only the poisoned entry: nothing of ours was imported


def test_parse_accepts_expressions_and_turns_rows_into_columns(demo_course):
    pl = _runtime(demo_course)
    data = {"params": {}, "correct_answers": {}, "variant_seed": 7, "options": {}}
    pl.generate(data, "adjoint-twist", {"hand": True}, 1.0)
    assert "key" not in data["params"] and "mistakes" not in json.dumps(data["params"])  # no key in params
    V = np.array(data["correct_answers"]["V_s"]["_value"])
    assert V.shape == (6, 1)
    row = "[" + ", ".join(f"{x} + 0*pi" for x in V.ravel()) + "]"  # the element rejects expressions
    data.update({"raw_submitted_answers": {"V_s": row, "V_b_prime": "[1, 2"}, "submitted_answers": {},
                 "format_errors": {"V_s": "Invalid format", "V_b_prime": "Invalid format"}, "partial_scores": {}, "score": 0.0,
                 "feedback": {}})
    pl.parse(data, "adjoint-twist", {"hand": True}, 1.0)
    assert "V_s" not in data["format_errors"] and "V_b_prime" in data["format_errors"]
    assert np.array(data["submitted_answers"]["V_s"]["_value"]).shape == (6, 1)
    assert "read as a column" in data["feedback"]["V_s_shape"]


def _runtime(course):
    sys.path.insert(0, str(course / "serverFilesCourse"))
    try:
        from kinegrade_pl.prairielearn import runtime
    finally:
        sys.path.pop(0)
    return runtime


def test_messages_are_escaped_html_with_the_input_in_code(demo_course):
    """Typed markup never comes back as markup: PrairieLearn shows format errors as HTML (a popover, sanitize off)."""
    pl = _runtime(demo_course)
    options = {"robot": "random", "joints": "", "n": 3, "form": "space"}
    data = {"params": {}, "correct_answers": {}, "variant_seed": 3, "options": {}}
    pl.generate(data, "poe-fk", options, 1.0)
    attack = "[<svg/onload=alert(1)>]"
    data.update({"raw_submitted_answers": {"T_sb": attack}, "submitted_answers": {"T_sb": None},
                 "format_errors": {"T_sb": "Invalid format"}, "partial_scores": {}, "score": 0.0, "feedback": {}})
    pl.parse(data, "poe-fk", options, 1.0)
    message = data["format_errors"]["T_sb"]
    assert "<svg" not in message and "&lt;svg/onload=alert(1)&gt;" in message and "<code>" in message


BROKEN = {
    "nan-param": "def generate(data):\n    data['params']['x'] = float('nan')\n    data['correct_answers']['a'] = 1.0\n",
    "numpy-scalar": "import numpy as np\ndef generate(data):\n    data['correct_answers']['a'] = np.int64(1)\n",
    "writes-submitted": "def generate(data):\n    data['correct_answers']['a'] = 1.0\n    data['submitted_answers'] = {}\n",
    "stale-score": ("def generate(data):\n    data['correct_answers']['a'] = 1.0\n"
                    "def grade(data):\n    data['partial_scores']['a'] = {'score': 0.5, 'weight': 1}\n"),
    "lying-test": ("def generate(data):\n    data['correct_answers']['a'] = 1.0\n"
                   "def test(data):\n    data['raw_submitted_answers']['a'] = '7'\n    data['partial_scores']['a'] = {'score': 1.0, 'weight': 1}\n    data['score'] = 1.0\n"),
    "crashes": "def generate(data):\n    raise RuntimeError('boom')\n",
    # grade() adds feedback that test() does not predict: PrairieLearn's Test button files a course issue each time
    "test-without-feedback": ("def generate(data):\n    data['correct_answers']['a'] = 1.0\n"
                              "def grade(data):\n    for k in data['partial_scores']:\n        data['partial_scores'][k]['feedback'] = 'ok'\n"
                              "def test(data):\n    data['raw_submitted_answers']['a'] = '1.0' if data['test_type'] == 'correct' else '7'\n"
                              "    data['partial_scores']['a'] = {'score': 1.0 if data['test_type'] == 'correct' else 0.0, 'weight': 1}\n"
                              "    if data['test_type'] == 'invalid':\n        data['raw_submitted_answers']['a'] = 'x'\n"
                              "        data['partial_scores'].clear(); data['format_errors']['a'] = 'bad'\n"),
    # parse() quotes what was typed, unescaped (stored XSS in a staff member's session)
    "echoes-markup": ("def generate(data):\n    data['correct_answers']['a'] = 1.0\n"
                      "def parse(data):\n    for k in list(data['format_errors']):\n"
                      "        data['format_errors'][k] = 'Could not read ' + str(data['raw_submitted_answers'].get(k))\n"),
}
MESSAGES = {
    "nan-param": "not JSON-safe", "numpy-scalar": "not plain JSON", "writes-submitted": "which generate() may not change",
    "stale-score": "not the weighted total", "crashes": "RuntimeError: boom",
    "lying-test": "expected {'score': 1.0, 'weight': 1}, graded {'score': 0.0, 'weight': 1}",
    "test-without-feedback": "PrairieLearn compares them exactly", "echoes-markup": "holds the typed markup unescaped",
}


def _broken_course(tmp_path):
    course = tmp_path / "broken"
    for name, server in BROKEN.items():
        q = course / "questions" / name
        q.mkdir(parents=True)
        (q / "info.json").write_text(json.dumps({"uuid": question_uuid(name), "type": "v3", "title": name, "topic": "t"}))
        (q / "question.html").write_text('<pl-number-input answers-name="a"></pl-number-input>\n')
        (q / "server.py").write_text(server)
    q = course / "questions" / "bad-info"
    q.mkdir(parents=True)
    (q / "info.json").write_text(json.dumps({"uuid": question_uuid("nan-param"), "type": "v3", "title": "x", "topic": "t", "author": "me"}))
    (q / "question.html").write_text('<pl-number-input answers-name="a"></pl-number-input>\n')
    (q / "server.py").write_text("def generate(data):\n    data['correct_answers']['a'] = 2.0\n")
    return course


def test_the_tester_catches_broken_questions(tmp_path):
    results = {r.qid: r for r in check_course(_broken_course(tmp_path), variants=3)}
    for name, needle in MESSAGES.items():
        assert not results[name].ok and needle in "\n".join(results[name].failures), (name, results[name].failures)
    bad = "\n".join(results["bad-info"].failures)
    assert "strict schema rejects: ['author']" in bad and "is also used by" in bad


def test_pl_test_command_exit_status(tmp_path, capsys, demo_course):
    assert main(["pl-test", str(demo_course), "--variants", "2", "--question", "kinegrade-demo/screw-axis"]) == 0
    assert "1 passed, 0 failed" in capsys.readouterr().out
    assert main(["pl-test", str(_broken_course(tmp_path)), "--variants", "2"]) == 1
    assert main(["pl-test", str(tmp_path / "nowhere")]) == 2
    assert main(["export", "prairielearn", str(example_spec_path("ik")), "--out", str(tmp_path / "c")]) == 0
    assert "created course" in capsys.readouterr().out


def _spec(title, problems, **extra):
    from kinegrade.problems.spec import spec_from_dict

    return spec_from_dict({"title": title, "secret": "upkeep-secret-1", "problems": problems} | extra)


def test_reexport_after_reordering_and_deleting_problems_keeps_ids_and_removes_stale_questions(tmp_path):
    from kinegrade.problems.spec import instances_for

    course = tmp_path / "c"
    first = _spec("HW 1", [{"type": "poe-fk", "points": 3}, {"type": "screw-axis", "points": 2}, {"type": "dh-fk", "points": 4}])
    export_course(first, course)
    qroot = course / "questions" / "hw-1"
    before = {q: json.loads((qroot / q / "info.json").read_text())["uuid"] for q in ("poe-fk", "screw-axis", "dh-fk")}
    again = _spec("HW 1", [{"type": "dh-fk", "points": 4}, {"type": "poe-fk", "points": 3}])  # reordered, screw-axis dropped
    report = export_course(again, course)
    assert report.removed == ("hw-1/screw-axis",) and not (qroot / "screw-axis").exists()
    for q in ("poe-fk", "dh-fk"):
        assert json.loads((qroot / q / "info.json").read_text())["uuid"] == before[q]
    assert instances_for(first, "ada")[0].to_json() == instances_for(again, "ada")[1].to_json()  # the same variant for ada
    assessment = json.loads((course / "courseInstances" / "Kinegrade" / "assessments" / "hw-1" / "infoAssessment.json").read_text())
    assert [(q["id"], q["autoPoints"]) for q in assessment["zones"][0]["questions"]] == [("hw-1/dh-fk", 4.0), ("hw-1/poe-fk", 3.0)]
    assert all(r.ok for r in check_course(course, variants=1)), "the course still passes the tester"


def test_two_specs_whose_titles_slugify_alike_do_not_merge_silently(tmp_path):
    course = tmp_path / "c"
    export_course(_spec("HW 1", [{"type": "poe-fk"}]), course)
    with pytest.raises(ValueError, match="give this spec an explicit 'id'"):
        export_course(_spec("HW-1", [{"type": "screw-axis"}]), course)
    export_course(_spec("HW-1", [{"type": "screw-axis"}], id="hw-1b"), course)  # with its own id, its own folder
    assert (course / "questions" / "hw-1" / "poe-fk").is_dir() and (course / "questions" / "hw-1b" / "screw-axis").is_dir()


def test_course_instance_and_assessment_follow_the_spec(tmp_path):
    spec = _spec("Midterm 1", [{"type": "poe-fk", "points": 6}, {"type": "jacobian-space", "points": 4}],
                 prairielearn={"type": "Exam", "set": "Exam", "number": "1", "course_instance": "Fall2026",
                               "release": "2026-10-01T09:00:00", "due": "2026-10-01T11:00:00"})
    export_course(spec, tmp_path)
    ci = json.loads((tmp_path / "courseInstances" / "Fall2026" / "infoCourseInstance.json").read_text())
    assert set(ci) == {"uuid", "longName", "timezone", "selfEnrollment", "publishing"}
    assert (ci["timezone"], ci["selfEnrollment"]) == ("UTC", {"enabled": False})  # safe defaults: the staff adds students
    assert ci["publishing"] == {"startDate": "2026-10-01T09:00:00", "endDate": "2027-10-01T23:59:59"}
    path = tmp_path / "courseInstances" / "Fall2026" / "assessments" / "midterm-1" / "infoAssessment.json"
    a = json.loads(path.read_text())
    assert (a["type"], a["title"], a["set"], a["number"]) == ("Exam", "Midterm 1", "Exam", "1")
    assert a["accessControl"][0]["dateControl"] == {"release": {"date": "2026-10-01T09:00:00"}, "due": {"date": "2026-10-01T11:00:00"}}
    assert sum(q["autoPoints"] for q in a["zones"][0]["questions"]) == spec.total_points
    export_course(spec, tmp_path)
    assert json.loads(path.read_text())["uuid"] == a["uuid"]  # stable across re-exports
    with pytest.raises(ValueError, match="prairielearn.type"):
        _spec("x", [{"type": "poe-fk"}], prairielearn={"type": "Quiz"})


def test_prairielearn_settings_have_safe_defaults_and_are_checked(tmp_path, monkeypatch):
    monkeypatch.setenv("SOURCE_DATE_EPOCH", "1796083200")  # 2026-12-01 UTC: the export's day is the release
    report = export_course(_spec("HW 2", [{"type": "poe-fk", "points": 5}]), tmp_path)
    ci = json.loads((tmp_path / "courseInstances" / "Kinegrade" / "infoCourseInstance.json").read_text())
    assert ci["publishing"] == {"startDate": "2026-12-01T00:00:01", "endDate": "2027-12-01T23:59:59"}
    assert ci["selfEnrollment"] == {"enabled": False} and ci["timezone"] == "UTC"
    a = json.loads(report.assessment.read_text())
    assert a["accessControl"] == [{"dateControl": {"release": {"date": "2026-12-01T00:00:01"}}}]  # no due: no null date
    assert any("no due date" in n for n in report.notes) and any("cannot enroll themselves" in n for n in report.notes)

    course = tmp_path / "exam"
    spec = _spec("Final", [{"type": "poe-fk", "points": 6}, {"type": "dh-fk", "points": 4}],
                 prairielearn={"type": "Exam", "attempts": 3, "timezone": "America/Chicago", "self_enrollment": True,
                               "course_instance": "Sp27", "due": "2027-05-01T12:00:00"})
    report = export_course(spec, course)
    ci = json.loads((course / "courseInstances" / "Sp27" / "infoCourseInstance.json").read_text())
    assert (ci["timezone"], ci["selfEnrollment"]) == ("America/Chicago", {"enabled": True})
    a = json.loads(report.assessment.read_text())
    assert [q["autoPoints"] for q in a["zones"][0]["questions"]] == [[6.0, 6.0, 6.0], [4.0, 4.0, 4.0]]  # three attempts
    assert not any("one attempt" in n for n in report.notes)
    leap = export_course(_spec("Leap", [{"type": "poe-fk"}], prairielearn={"course_instance": "Sp28",
                                                                            "release": "2028-02-29T08:00:00"}), course)
    ci = json.loads((leap.assessment.parents[2] / "infoCourseInstance.json").read_text())
    assert ci["publishing"] == {"startDate": "2028-02-29T08:00:00", "endDate": "2029-02-28T23:59:59"}  # a real day
    one = export_course(_spec("Quiz", [{"type": "poe-fk"}], prairielearn={"type": "Exam", "course_instance": "Sp27"}), course)
    assert any("one attempt" in n for n in one.notes)

    for table, name in [({"timezone": "Mars/Olympus"}, "prairielearn.timezone"), ({"timezone": 5}, "prairielearn.timezone"),
                        ({"self_enrollment": "yes"}, "prairielearn.self_enrollment"), ({"attempts": 0}, "prairielearn.attempts"),
                        ({"attempts": 2.5}, "prairielearn.attempts"), ({"attempts": True}, "prairielearn.attempts"),
                        ({"release": "next week"}, "prairielearn.release"),
                        ({"due": "2027-02-30T12:00:00"}, "prairielearn.due")]:
        with pytest.raises(ValueError, match=name):
            _spec("x", [{"type": "poe-fk"}], prairielearn=table)


def test_a_toml_date_time_is_taken_as_the_release(tmp_path):
    path = tmp_path / "s.toml"
    path.write_text('title = "HW"\nsecret = "a course secret"\n[prairielearn]\nrelease = 2026-09-01T08:00:00\n[[problems]]\ntype = "poe-fk"\n')
    assert load_spec(path).prairielearn["release"] == "2026-09-01T08:00:00"


def test_runtimes_are_told_apart_and_a_variant_from_another_runtime_fails_loudly(demo_course):
    from kinegrade.prairielearn import export

    init = (demo_course / "serverFilesCourse" / "kinegrade_pl" / "__init__.py").read_text()
    assert f'RUNTIME_ID = "{export.runtime_id()}"' in init and "+" in export.runtime_id()
    pl = _runtime(demo_course)
    options = {"robot": "random", "joints": "", "n": 3, "form": "space"}
    data = {"params": {}, "correct_answers": {}, "variant_seed": 11, "options": {}}
    pl.generate(data, "poe-fk", options, 1.0)
    data["params"]["fingerprint"] = "0" * 16  # as if generated by another runtime
    data.update({"submitted_answers": {"T_sb": data["correct_answers"]["T_sb"]}, "raw_submitted_answers": {},
                 "format_errors": {}, "partial_scores": {}, "score": 0.0, "feedback": {}})
    with pytest.raises(pl.VariantMismatch, match="another version"):
        pl.grade(data, "poe-fk", options, 1.0)


def test_panels_as_prairielearn_authors_write_them(demo_course):
    """Current attribute forms, an aria-label per box, help in the question panel only, one feedback line per part."""
    html = next((demo_course / "questions").rglob("question.html")).read_text()
    assert "fixed-order" not in html and 'order="fixed"' in html
    for tag in ("pl-matrix-input", "pl-number-input", "pl-integer-input", "pl-multiple-choice"):
        assert re.search(rf'<{tag} answers-name="{{{{name}}}}" aria-label="{{{{label}}}}"', html), tag
    assert '<pl-question-panel><small class="text-muted">{{help}}</small></pl-question-panel>' in html
    assert "<strong>{{label}}</strong>" in html and "<strong>{{name}}</strong>" not in html
    pl = _runtime(demo_course)
    grading = {"points": 4.0, "credit": {}, "tolerance": {}, "parts": {}}
    data = {"params": {}, "correct_answers": {}, "variant_seed": 7, "options": {}}
    pl.generate(data, "velocity-propagation", {}, grading)
    assert [p["label"] for p in data["params"]["parts"]] == ["(a) ³v₃", "(b) ⁰v₃"]  # the prompt, as plain text
    data.update({"submitted_answers": {"v_tip": {"_type": "ndarray", "_value": [[0.0], [0.0], [0.0]]},
                                       "v_base": data["correct_answers"]["v_base"]},
                 "raw_submitted_answers": {}, "format_errors": {}, "partial_scores": {}, "score": 0.0, "feedback": {}})
    pl.grade(data, "velocity-propagation", {}, grading)
    assert [(p["name"], p["label"]) for p in data["feedback"]["parts"]] == [("v_tip", "(a) ³v₃"), ("v_base", "(b) ⁰v₃")]
    data = {"params": {}, "correct_answers": {}, "variant_seed": 7, "options": {}}
    pl.generate(data, "singularities", {}, grading)
    keys = {p["name"]: "abcdefgh"[[c["correct"] for c in p["choices"]].index("true")] for p in data["params"]["parts"] if p["choice"]}
    data.update({"submitted_answers": {**data["correct_answers"], **keys}, "raw_submitted_answers": {},
                 "format_errors": {}, "partial_scores": {}, "score": 0.0, "feedback": {}})
    pl.grade(data, "singularities", {}, grading)
    assert data["score"] == 1.0 and data["feedback"]["parts"] == []  # a choice and a number show their own feedback
