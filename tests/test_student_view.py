"""What a student receives never holds the key, and a choice is graded by the number printed beside it.

For every problem type and several seeds, every student-facing output is built from the
student view (a notebook workbook, the PrairieLearn question panel as PrairieLearn renders
it, an exam page, a handout) and searched for the answers, written every way kinegrade
writes numbers, and for any matrix that equals an answer or its transpose.
"""

import json
import re

import numpy as np
import pytest

from kinegrade import problems
from kinegrade.documents.exam import document_latex, exam_problem, key_problem
from kinegrade.documents.handout import handout_markdown
from kinegrade.documents.keys import key_html
from kinegrade.documents.problemset import instance_markdown
from kinegrade.grader import grade
from kinegrade.notebooks.assign import student_notebook
from kinegrade.prairielearn import runtime
from kinegrade.prairielearn.emulator.elements import elements
from kinegrade.prairielearn.emulator.mustache import render_mustache
from kinegrade.prairielearn.workspace import workspace_files
from kinegrade.render.figures.svg import render_svg
from kinegrade.problems.instance import StudentView
from kinegrade.problems.model import Kind
from kinegrade.problems.spec import spec_from_dict
from kinegrade.problems.text import row, tex
from kinegrade.render.answers import python_literal, typed

SEEDS = range(4)
QUESTION_HTML = (__import__("pathlib").Path(__file__).parents[1] / "templates" / "prairielearn" / "question.html.j2").read_text()
INTERNAL = re.compile(r"(?i:\bseed\b|\brandom\b|seed-|lecture-|joint-angle-set|_build)|\bKind\.|\bNone\b")


def _spec(type_id):
    return spec_from_dict({"title": "View check", "secret": "student-view-secret", "problems": [{"type": type_id}]})


def _pl_panel(inst):
    data = {"params": {}, "correct_answers": {}, "variant_seed": 0, "options": {}}
    runtime._instance_cached.cache_clear()
    original = runtime.instance_of
    runtime.instance_of = lambda d, t, o, p: inst  # the panel of this very instance
    try:
        runtime.generate(data, inst.type, inst.options, inst.points)
    finally:
        runtime.instance_of = original
    html = render_mustache(QUESTION_HTML.replace("[[ title | e ]]", inst.title), [data])
    return html, data


def _outputs(inst):
    """Every student-facing text of one instance, by output."""
    view = inst.student_view()
    spec = _spec(inst.type)
    nb = "\n".join(c.source for c in student_notebook(spec, "ada", [inst]).cells)  # every cell's text (not the figure's pixels)
    panel, _ = _pl_panel(inst)
    page = exam_problem(view, 1, inst.title, None)
    exam = "\n".join([page["statement"]] + [f"{p['prompt']} {p['body']} " + " ".join(c["text"] for c in p["choices"])
                                          for p in page["parts"]])
    figure = render_svg(view.figure) if view.figure is not None else ""
    handout = handout_markdown(spec, "ada", [view], {}) + document_latex(spec, [page], "Handout for ada", False, view.points, cover=False)
    workspace = "\n".join(f.get("contents") or "" for f in workspace_files(view, inst.title))  # the PL JupyterLab workbook
    return {"notebook": nb, "PrairieLearn panel": panel, "exam": exam, "figure": figure, "handout": handout,
            "PrairieLearn workspace": workspace}


def _written_forms(a):
    """The answer as kinegrade writes numbers anywhere."""
    forms = {tex(a), typed(a), typed(a, 4), typed(a, 6), typed(a, 8), python_literal(a), json.dumps(a.tolist())}
    if 1 in a.shape:
        forms |= {row(a.ravel()), tex(a.ravel())}
    return {f for f in forms if len(f) > 8}


_BMATRIX = re.compile(r"\\begin\{bmatrix\}(.*?)\\end\{bmatrix\}", re.S)
_LIST = re.compile(r"\[\[[-0-9., \[\]e]+\]\]")
_TRANSPOSED_ROW = re.compile(r"\[([-0-9.,\\ ]+)\]\^\{T\}")  # a column vector set inline on paper: [1,\ 0,\ -2]^{T}


def _matrices(text):
    """Every matrix written in a text: LaTeX bmatrices and nested lists."""
    out = []
    for m in _BMATRIX.finditer(text):
        try:
            rows = [[float(x) for x in r.split("&")] for r in m.group(1).split("\\\\")]
            out.append(np.array(rows))
        except ValueError:
            continue
    for m in _TRANSPOSED_ROW.finditer(text):
        try:
            out.append(np.array([[float(x.strip(" \\"))] for x in m.group(1).split(",")]))
        except ValueError:
            continue
    for m in _LIST.finditer(text):
        try:
            out.append(np.array(json.loads(m.group(0)), dtype=float))
        except ValueError:
            continue
    return out


def _same(a, b):
    return a.size == b.size and a.size >= 2 and np.allclose(a.ravel(), b.ravel(), rtol=0, atol=1e-4)


@pytest.mark.parametrize("type_id", problems.types())
def test_no_student_facing_output_holds_an_answer(type_id):
    for seed in SEEDS:
        inst = problems.generate(type_id, seed)
        view = inst.student_view()
        assert isinstance(view, StudentView)
        assert not {"answer", "mistakes", "steps", "seed", "options"} & set(view.to_dict())
        outputs = _outputs(inst)
        for part in inst.parts:
            a = part.answer
            if part.kind.is_number or a.size < 2:
                continue
            answers = [a, a.T] if part.kind != Kind.JOINT_ANGLE_SET else [a[:, k:k + 1] for k in range(a.shape[1])]
            for name, value in view.given.items():
                g = np.asarray(value, dtype=float) if not isinstance(value, str) else None
                assert g is None or not any(_same(g, x) for x in answers), (type_id, seed, name, part.name)
            for where, text in outputs.items():
                for form in set().union(*(_written_forms(x) for x in answers)):
                    assert form not in text, (type_id, seed, where, part.name, form)
                for m in _matrices(text):
                    assert not any(_same(m, x) for x in answers), (type_id, seed, where, part.name, m)


@pytest.mark.parametrize("type_id", problems.types())
def test_student_facing_text_has_no_internal_labels(type_id):
    for seed in SEEDS[:2]:
        inst = problems.generate(type_id, seed)
        for where, text in _outputs(inst).items():
            if where == "notebook":
                cells = student_notebook(_spec(type_id), "ada", [inst]).cells
                text = "\n".join(c.source for c in cells if c.cell_type == "markdown")
            elif where == "PrairieLearn workspace":  # what a student reads there: the workbook's text cells
                cells = json.loads(workspace_files(inst.student_view(), inst.title)[0]["contents"])["cells"]
                text = "\n".join(c["source"] for c in cells if c["cell_type"] == "markdown")
            elif where == "figure":
                text = " ".join(re.findall(r">([^<>]+)<", text))  # the words a student sees in the picture
            hit = INTERNAL.search(text)
            assert hit is None, (type_id, seed, where, text[max(0, hit.start() - 60):hit.end() + 60])
        if inst.figure is not None:
            name = inst.figure.robot.name
            assert re.fullmatch(r"[A-Z]+ (robot|arm)|planar [23]R arm|PUMA 560|UR5|Stanford arm|SCARA|6R arm with a spherical wrist",
                                name), name


def _choice_instances():
    for robot in ("planar-2r", "puma-560"):
        for seed in range(6):
            yield problems.generate("singularities", seed, robot=robot)


def _printed(text, choice):
    return re.search(rf"(?m)^\s*(?:\\item\[)?{choice.number}[.\]]+\s*{re.escape(choice.text[:20])}", text) is not None


def test_every_output_prints_the_number_the_grader_accepts():
    seen = set()
    for inst in _choice_instances():
        view = inst.student_view()
        spec = _spec(inst.type)
        nb = student_notebook(spec, "ada", [inst])
        nb_text = "\n".join(c.source for c in nb.cells if c.cell_type == "markdown")
        exam = "\n".join(f"\\item[{c['number']}.] {c['text']}" for p in exam_problem(view, 1, "", None)["parts"]
                         for c in p["choices"])
        key = key_problem(inst.key_view(), 1, "", None)
        md = instance_markdown(inst, 1, None)
        panel, data = _pl_panel(inst)
        for part in inst.parts:
            if part.kind != Kind.CHOICE:
                continue
            right = part.choice(part.answer[0, 0])
            seen.add((len(part.choices), right.number))
            assert grade(part, str(right.number)).score == 1
            for other in part.choices:
                if other != right:
                    assert grade(part, str(other.number)).score == 0
            # the notebook, the exam and the problem set print every choice with its number
            for where, text in (("notebook", nb_text), ("exam", exam), ("problem set", md)):
                for c in part.choices:
                    assert _printed(text, c), (where, c)
            # the key names the right number and its text
            assert any(f"{right.number}\\ \\text{{({right.text}" in p["body"] for p in key["parts"])
            # PrairieLearn: the option marked correct is labelled with the accepted number, and choosing it scores 1
            els = [e for e in elements(panel) if e.name == part.name]
            assert len(els) == 1
            els[0].prepare(data)
            correct = data["correct_answers"][part.name]
            assert correct["html"].startswith(f"{right.number}. ")
            sub = {"params": data["params"], "correct_answers": data["correct_answers"], "variant_seed": 0, "options": {},
                   "submitted_answers": {part.name: correct["key"]}, "format_errors": {}, "partial_scores": {},
                   "score": 0.0, "feedback": {}, "raw_submitted_answers": {}}
            original = runtime.instance_of
            runtime.instance_of = lambda d, t, o, p: inst
            try:
                runtime.grade(sub, inst.type, inst.options, inst.points)
            finally:
                runtime.instance_of = original
            assert sub["partial_scores"][part.name]["score"] == 1.0
    assert {n for n, _ in seen} == {2, 3} and len({r for _, r in seen}) >= 3  # yes/no and reasons, several right answers


def test_the_key_view_shows_the_same_numbers(tmp_path):
    inst = next(i for i in _choice_instances() if i.part("why").answer[0, 0] != 1)
    html = key_html(_spec(inst.type), "ada", [inst])
    right = inst.part("why").choice(inst.part("why").answer[0, 0])
    assert f"<li>{right.number}. {right.text}</li>" in html.replace("&#39;", "'")
