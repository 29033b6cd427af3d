"""What a figure prints gives nothing away (issue 27): for types where the geometry is asked or the forward
kinematics at the drawn pose is a step, the legend prints no coordinate; the one-step routes a student would take
from a full legend (axes and points → S, a printed home position → M's p or a radius, positions at θ → the FK
step) are in figure_routes.py and run in the stress test over every type and option set; here they are shown
to reach the key from the legends the schematic types refuse, so that check can fail."""

import re

import pytest

from kinegrade import problems
from kinegrade.problems.model import Figure
from figure_routes import NUMBERS, SCHEMATIC, leaked, printed

def _full(figure):
    """The figure as it would be drawn had the type allowed coordinates (for showing the routes can fail)."""
    full = Figure(figure.robot, None, figure.force, figure.force_frame, coordinates=True, tool_name=figure.tool_name)
    object.__setattr__(full, "q", figure.q)  # Figure refuses coordinates at q: this is the legend it refuses
    return full


#: Where a full legend gave an answer away (a one-joint DH arm's tip does not move with θ1). The DH types
#: draw schematically beside them because their data is the table: a second description of the geometry
#: would let a student skip the DH work the problem is about.
LEAKED_WITH_COORDINATES = [(t, {}) for t in SCHEMATIC if t not in ("dh-fk", "ik-spherical-wrist")] + [("dh-fk", {"n": 1})]


@pytest.mark.parametrize("type_id, options", LEAKED_WITH_COORDINATES, ids=[t for t, _ in LEAKED_WITH_COORDINATES])
def test_the_routes_reach_the_key_from_the_legend_a_schematic_type_refuses(type_id, options):
    """So the test above can fail: with coordinates printed, a one-step route gives an answer away."""
    insts = [problems.generate(type_id, s, **options) for s in range(12)]
    reached = sum(bool(leaked(inst, _full(inst.figure))) for inst in insts)
    assert reached > 0, f"{type_id}: the routes never reached the key from a full legend"


def test_other_types_keep_their_coordinates():
    inst = problems.generate("poe-fk", 1)
    assert inst.figure.coordinates and printed(inst.student_view().figure)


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


def test_a_figure_at_given_joint_values_refuses_to_print_positions():
    rb = problems.generate("joint-rates", 1).figure.robot
    with pytest.raises(ValueError, match="coordinates: a figure drawn at given joint values prints no position"):
        Figure(rb, (0.1, 0.2, 0.3))


def test_a_key_written_before_figures_at_q_stopped_printing_positions_still_loads():
    """Courses grade against keys made by an earlier kinegrade: their figure at θ said coordinates=True."""
    inst = problems.generate("static-torques", 2)
    old = inst.to_dict()
    old["figure"]["coordinates"] = True
    again = problems.Instance.from_dict(old)
    assert again.figure.q is not None and not again.figure.coordinates and again.to_json() == inst.to_json()
