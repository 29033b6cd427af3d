"""What a figure prints gives nothing away (issue 27): for types where the geometry is asked or the forward
kinematics at the drawn pose is a step, the legend prints no coordinate; the one-step routes a student would take
from a full legend (axes and points → S, a printed home position → M's p or a radius, positions at θ → the FK
step) are written out, and shown to reach the key from the old legend, so the test can fail."""

import re

import numpy as np
import pytest

from kinegrade import problems
from kinegrade import reference as ref
from kinegrade.problems.figures.scene import scene
from kinegrade.problems.model import Figure

SCHEMATIC = ("dh-to-poe", "workspace-planar", "joint-rates", "max-tip-speed", "manipulability")
NUMBERS = re.compile(r"\((-?[\d.e+-]+(?:, -?[\d.e+-]+)*)\)")


def printed(figure) -> list:
    """Every coordinate tuple the figure's title, labels and legend print."""
    sc = scene(figure)
    text = " ".join([sc.title, *sc.key, *(label.text for label in sc.labels)])
    return [tuple(float(x) for x in m.split(", ")) for m in NUMBERS.findall(text)]


def _full(figure):
    return Figure(figure.robot, figure.q, figure.force, figure.force_frame, coordinates=True)


def routes(inst, tuples) -> bool:
    """Whether a one-step route from printed tuples reaches an answer of ``inst``."""
    pts = [np.array(t) for t in tuples if len(t) == 3]
    answers = [p.answer for p in inst.parts]
    if inst.type == "dh-to-poe":  # the joints' axes and points give S; a printed home position gives M's p
        axes_points = list(zip(pts[0::2], pts[1::2]))
        if len(axes_points) >= inst.part("S").answer.shape[1]:
            S = np.column_stack([ref.revolute_screw(a, q) for a, q in axes_points[:inst.part("S").answer.shape[1]]])
            if np.allclose(S, inst.part("S").answer, atol=1e-3):
                return True
        return any(np.allclose(p, inst.part("M").answer[:3, 3], atol=1e-3) for p in pts)
    if inst.type == "workspace-planar":  # a printed home position of the tip is the outer radius
        return any(np.isclose(np.linalg.norm(p), a, atol=1e-3) for p in pts for a in np.ravel(answers[0]))
    return bool(pts)  # the positions at the drawn θ are the forward-kinematics step itself


@pytest.mark.parametrize("type_id", SCHEMATIC)
def test_schematic_figures_print_no_coordinate_and_the_old_legend_gave_the_answer_away(type_id):
    reached = 0
    for seed in range(12):
        inst = problems.generate(type_id, seed)
        fig = inst.student_view().figure
        assert fig is not None and not fig.coordinates
        assert printed(fig) == [], printed(fig)
        legend = re.sub(r"J\d+|frame \d+|\{\w+\}", "", " ".join(scene(fig).key))
        assert not re.search(r"\d", legend), scene(fig).key  # joints and frames named, nothing measured
        reached += routes(inst, printed(_full(fig)))
    assert reached > 0, f"{type_id}: the routes never reached the key from a full legend (the test could not fail)"


def test_other_types_keep_their_coordinates():
    inst = problems.generate("poe-fk", 1)
    assert inst.student_view().figure.coordinates and printed(inst.student_view().figure)


def test_the_feedback_page_shows_a_workbook_figure_as_its_image_never_as_markdown_source():
    import nbformat

    from kinegrade.notebooks.feedback import feedback
    from kinegrade.notebooks.results import Status, StudentResult
    from kinegrade.render.sheet import problem_sheet
    from kinegrade.render.workbook import workbook

    view = problems.generate("poe-fk", 1).student_view()
    png = "iVBORw0KGgoAAAANSUhEUgAAAAEAAAABCAYAAAAfFcSJAAAADUlEQVR42mNk+M9QDwADhgGAWjR9awAAAABJRU5ErkJggg=="
    nb = nbformat.from_dict(workbook([problem_sheet(view, 1, "FK")], intro="# FK", figure_png=lambda figure: png))
    markdown = "".join(c["source"] for c in nb.cells if c["cell_type"] == "markdown")
    assert f"![{problem_sheet(view, 1).figure_alt}](attachment:figure.png)" in markdown  # its alt text says what it shows
    page, _ = feedback(nb, StudentResult("x", Status.OK, max=1.0), "t")
    assert "attachment:figure.png" not in page and f"base64,{png}" in page


def test_the_puma_statement_writes_theta3_the_same_way_whichever_reason_is_asked():
    """It printed θ3 as atan2(−d4, a3) only when the elbow singularity was the answer."""
    forms = {}
    for seed in range(40):
        inst = problems.generate("singularities", seed, robot="puma-560")
        reason = int(inst.part("why").answer[0, 0])
        assert r"where $\theta_e = \operatorname{atan2}(-d_4, a_3)$" in inst.statement
        assert re.search(r"\\theta_3 = \\theta_e( [+-] \d+\^\\circ)?,", inst.statement)
        forms.setdefault(reason, set()).add("atan2" in inst.statement)
    assert len(forms) == 3 and all(f == {True} for f in forms.values())


def test_alt_text_says_what_the_figure_shows_and_no_more_than_it_prints():
    from kinegrade.render.sheet import problem_sheet

    for type_id in problems.types():
        view = problems.generate(type_id, 3).student_view()
        if view.figure is None:
            continue
        alt = problem_sheet(view, 1).figure_alt
        assert alt.startswith("Figure: ") and "J1: " in alt and "drawn with their labelled axes" in alt, (type_id, alt)
        assert all(f"({t[0]:g}" in alt for t in printed(view.figure)[:1])  # the legend's numbers, as printed
        if type_id in SCHEMATIC:
            assert not NUMBERS.search(alt), (type_id, alt)


def test_html_keys_name_each_inline_figure_for_a_screen_reader():
    from kinegrade.documents.keys import key_html
    from kinegrade.problems.spec import example_spec_path, instances_for, load_spec

    spec = load_spec(example_spec_path("demo"))
    instances = instances_for(spec, "sample-student")
    page = key_html(spec, "sample-student", instances)
    assert page.count('<svg role="img" aria-label="Figure: ') == sum(i.figure is not None for i in instances) > 10


def test_displayed_math_on_a_feedback_page_scrolls_sideways_only():
    """overflow-x alone makes the other axis auto: a matrix a pixel taller than its box got a stray scrollbar."""
    from kinegrade.notebooks.feedback import CSS

    assert "math[display=block]{overflow-x:auto;overflow-y:hidden}" in CSS
