"""Assignment specs, HMAC seeds, figures, and the list/generate/demo commands."""

import json
import re

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from kinegrade import problems
from kinegrade.cli import main
from kinegrade.problems.figures import scene
from kinegrade.render.figures.mpl import render
from kinegrade.render.figures.svg import render_svg
from kinegrade.problems.model import Figure
from kinegrade.problems.robots import NAMED, named_robot
from kinegrade.problems.spec import (
    example_spec_path, exam_seed, instances_for, load_spec, spec_from_dict, student_seed,
)

MINIMAL = """
title = "Homework 3"
secret = "{secret}"
[[problems]]
type = "jacobian-space"
points = 10
[problems.options]
joints = "RRPR"
"""


def test_minimal_spec(tmp_path):
    path = tmp_path / "hw3.toml"
    path.write_text(MINIMAL.format(secret="a-long-course-secret"))
    spec = load_spec(path)
    assert spec.title == "Homework 3" and spec.total_points == 10 and "secret" not in repr(spec).replace("secret=<hidden>", "")
    a, b = instances_for(spec, "ada"), instances_for(spec, "bob")
    assert a[0].part("J_s").answer.shape == (6, 4)
    assert a[0].to_json() != b[0].to_json() and a[0].to_json() == instances_for(spec, "ada")[0].to_json()
    assert sum(p.points for p in a[0].parts) == 10


def test_secret_from_file_and_environment(tmp_path, monkeypatch):
    (tmp_path / "secret.txt").write_text("file-secret-123\n")
    base = {"title": "HW", "problems": [{"type": "poe-fk"}]}
    s1 = spec_from_dict(base | {"secret_file": "secret.txt"}, tmp_path)
    monkeypatch.setenv("KINEGRADE_SECRET", "file-secret-123")
    s2 = spec_from_dict(base | {"secret_env": "KINEGRADE_SECRET"}, tmp_path)
    assert s1.secret == s2.secret == b"file-secret-123"
    other = spec_from_dict(base | {"secret": "another-secret"})
    assert instances_for(s1, "ada")[0].seed != instances_for(other, "ada")[0].seed


def test_exam_versions_have_seeds_of_their_own():
    assert exam_seed(b"s3cret-key", "hw", 1, 0) != student_seed(b"s3cret-key", "hw", "version-1", 0)
    assert exam_seed(b"s3cret-key", "hw", 1, 0) == exam_seed(b"s3cret-key", "hw", 1, 0)


def test_the_assignment_id_pins_the_seeds_whatever_the_title():
    base = {"secret": "s3cret-key", "problems": [{"type": "poe-fk"}], "id": "hw-3"}
    a = spec_from_dict(base | {"title": "Homework 3"})
    b = spec_from_dict(base | {"title": "Homework 3 (fixed typo)"})
    assert instances_for(a, "ada")[0].to_json() == instances_for(b, "ada")[0].to_json()
    with pytest.raises(ValueError, match="'id' must be lowercase"):
        spec_from_dict(base | {"title": "x", "id": "HW 3"})


def test_hmac_seeds():
    seeds = {student_seed(b"secret-key", "hw", f"s{k}", 0) for k in range(1000)}
    assert len(seeds) == 1000 and all(0 <= s < 2**63 for s in seeds)
    assert student_seed(b"secret-key", "hw", "ada", 0) != student_seed(b"secret-key", "hw", "ada", 1)
    assert student_seed(b"secret-key", "hw", "ada", 0) != student_seed(b"secret-kez", "hw", "ada", 0)


@pytest.mark.parametrize("change, message", [
    ({"colour": 1}, "unknown key 'colour'"),
    ({"title": ""}, "'title' is required"),
    ({"secret": None}, "exactly one of 'secret'"),
    ({"secret": "short"}, "at least 8 characters"),
    ({"secret_env": "NOT_SET_ANYWHERE_42"}, "exactly one of"),
    ({"problems": []}, "non-empty list"),
    ({"problems": [{"type": "nope"}]}, r"problems\[0\]\.type: unknown problem type 'nope'"),
    ({"problems": [{"type": "poe-fk", "points": -1}]}, r"problems\[0\]\.points must be a positive number"),
    ({"problems": [{"type": "poe-fk", "options": {"robot": "r2d2"}}]}, r"problems\[0\]\.options: option 'robot'"),
    ({"problems": [{"type": "poe-fk", "flavour": 1}]}, r"problems\[0\]: unknown key 'flavour'"),
    ({"problems": [{"type": "poe-fk", "id": "a"}, {"type": "poe-fk", "id": "a"}]}, "used twice"),
])
def test_spec_errors_name_the_key(change, message):
    data = {"title": "HW", "secret": "long-enough-secret", "problems": [{"type": "poe-fk"}]} | change
    data = {k: v for k, v in data.items() if v is not None}
    with pytest.raises(ValueError, match=message):
        spec_from_dict(data)


def test_shipped_specs_cover_every_type():
    demo = load_spec(example_spec_path("demo"))
    assert sorted({p.type for p in demo.problems}) == sorted(problems.types())
    covered = set()
    for name in ("screws", "poe", "jacobians", "dh", "velocity", "statics", "ik"):
        spec = load_spec(example_spec_path(name))
        covered |= {p.type for p in spec.problems}
        assert instances_for(spec, "ada")
    assert covered == set(problems.types())


def test_figures_are_one_scene_drawn_by_two_back_ends_deterministically():
    for name in NAMED:
        fig = Figure(named_robot(name))
        svg = render_svg(fig)
        assert svg.startswith("<svg") and svg == render_svg(fig) and "<script" not in svg
        if name in sorted(NAMED)[:2]:  # a PDF takes half a second (render_pages' test checks its determinism too)
            assert render(fig, "pdf") == render(fig, "pdf")
        assert render(fig, "png")[:8] == b"\x89PNG\r\n\x1a\n"
        sc = scene(fig)
        assert sc.title == f"{named_robot(name).name} at home" and "seed" not in sc.title
        for label in sc.labels:  # what the SVG shows is what matplotlib draws: the same labels
            assert label.text in svg
    for t in problems.types():
        inst = problems.generate(t, 2)
        if inst.figure is not None:
            text = render_svg(inst.figure)
            assert "J1" in text and "random" not in text.lower() and "seed" not in text.lower()
    with pytest.raises(ValueError, match="fmt"):
        render(Figure(named_robot("ur5")), "gif")


def test_a_reused_canvas_draws_the_bytes_of_a_fresh_figure():
    """mpl.render reuses one figure per size; a picture drawn after others equals it drawn first."""
    from kinegrade.render.figures import mpl

    names = sorted(NAMED)
    figures = [Figure(named_robot(name)) for name in (names[0], names[-1])]
    figures += [i.figure for i in (problems.generate("static-torques", 4), problems.generate("singularities", 5))]
    for fmt, some in (("png", figures), ("svg", figures), ("pdf", figures[-2:])):  # a PDF takes half a second
        fresh = []
        for fig in some:
            vars(mpl._PER_THREAD).get("canvases", {}).clear()
            fresh.append(render(fig, fmt))
        again = [render(fig, fmt) for fig in reversed(some)][::-1]  # each after a different picture
        assert again == fresh, fmt
        assert len(mpl._PER_THREAD.canvases) == 1


def test_a_pdf_of_pages_draws_each_figure_as_its_own_pdf_with_each_font_once(tmp_path):
    import subprocess

    from kinegrade.render.figures.mpl import render_pages

    figures = [problems.generate("static-torques", 4).figure, problems.generate("jacobian-space", 6).figure]
    (tmp_path / "pages.pdf").write_bytes(render_pages(figures))
    assert render_pages(figures) == (tmp_path / "pages.pdf").read_bytes()
    info = subprocess.run(["pdfinfo", str(tmp_path / "pages.pdf")], capture_output=True, text=True, check=True).stdout
    assert re.search(r"Pages:\s+2\n", info)
    fonts = subprocess.run(["pdffonts", str(tmp_path / "pages.pdf")], capture_output=True, text=True, check=True).stdout
    names = [line.split()[0].split("+")[-1] for line in fonts.splitlines()[2:]]
    assert names and len(names) == len(set(names)) and "Type 3" not in fonts  # TrueType, each font once
    for page, fig in enumerate(figures, 1):
        (tmp_path / f"one-{page}.pdf").write_bytes(render(fig, "pdf"))
        shots = []
        for pdf, first in ((tmp_path / "pages.pdf", page), (tmp_path / f"one-{page}.pdf", 1)):
            subprocess.run(["pdftoppm", "-r", "50", "-png", "-f", str(first), "-l", str(first), "-singlefile", str(pdf),
                            str(tmp_path / f"shot-{len(shots)}")], check=True)
            shots.append((tmp_path / f"shot-{len(shots)}.png").read_bytes())
        assert shots[0] == shots[1], page
    with pytest.raises(ValueError, match="figures_or_scenes"):
        render_pages([])


def _draws_as_its_parent(pictures):
    from kinegrade.render.figures import mpl

    inherited = bool(vars(mpl._PER_THREAD))  # the parent's canvases or mathtext parser, with their fonts
    return not inherited and [render(sc) for sc, _ in pictures] == [png for _, png in pictures]


def test_forked_workers_draw_what_their_parent_draws():
    """assign --jobs forks workers after the parent may have drawn: they must not share its fonts.

    FreeType reads glyphs lazily through a descriptor a forked child shares with its parent,
    offset included; two children drawing with inherited fonts corrupted each other's reads.
    """
    import multiprocessing

    scenes = [scene(i.figure) for i in (problems.generate("static-torques", 4), problems.generate("singularities", 5),
                                         problems.generate("jacobian-space", 6))]
    pictures = [(sc, render(sc)) for sc in scenes]  # the parent draws first, with mathtext subscripts
    with multiprocessing.get_context("fork").Pool(2, maxtasksperchild=1) as pool:  # each task in a new child
        assert pool.map(_draws_as_its_parent, [pictures] * 6) == [True] * 6


def _place_by_the_definition(labels, obstacles, width, height):
    """Label placement as its docstring defines it, box by box (the independent route for _place)."""
    from kinegrade.problems.figures.scene import Label, _text_box

    def overlap(a, b):
        w, h = min(a[2], b[2]) - max(a[0], b[0]), min(a[3], b[3]) - max(a[1], b[1])
        return w * h if w > 0 and h > 0 else 0.0

    placed, boxes = [], list(obstacles)
    for anchor, text, colour, sub, bold, size in labels:
        best = None
        for dx, dy in ((8, -8), (8, 16), (-8, -8), (-8, 16), (12, 5), (-12, 5), (0, -14), (0, 22),
                       (18, -18), (-18, -18), (18, 26), (-18, 26)):
            x0, _, x1, _ = _text_box(Label((0, 0), text, colour, size, sub, bold))
            x = anchor[0] - (x1 - x0) / 2 if dx == 0 else anchor[0] + dx - (0 if dx > 0 else x1 - x0)
            lab = Label((x, anchor[1] + dy), text, colour, size, sub, bold)
            box = _text_box(lab)
            outside = max(0.0, -box[0]) + max(0.0, box[2] - width) + max(0.0, -box[1]) + max(0.0, box[3] - height)
            cost = 0.0
            for b in boxes:
                cost += overlap(box, b)
            cost += 50.0 * outside
            if best is None or cost < best[0] - 1e-9:
                best = (cost, lab, box)
            if cost == 0:
                break
        placed.append(best[1])
        boxes.append(best[2])
    return placed


@settings(max_examples=150, deadline=None)
@given(st.integers(0, 2**32 - 1))
def test_label_placement_is_its_definition(seed):
    from kinegrade.problems.figures.scene import _place

    rng = np.random.default_rng(seed)
    W, H = 560, 420
    labels = [((float(rng.uniform(-20, W + 20)), float(rng.uniform(-20, H + 20))), str(rng.choice(["J1", "x", "J2,J3", "F"])),
               "#000000", str(rng.choice(["", "s", "b", "3"])), bool(rng.integers(2)), float(rng.choice([12, 14])))
              for _ in range(rng.integers(1, 14))]
    centres = rng.uniform(0, [W, H], size=(rng.integers(0, 120), 2))
    if rng.integers(2):  # the drawing's samples pile up on lines, so labels must dodge crowds
        centres = np.round(centres / 40) * 40
    obstacles = [(x - 3, y - 3, x + 3, y + 3) for x, y in centres]
    assert _place(labels, obstacles, W, H) == _place_by_the_definition(labels, obstacles, W, H)


def test_figures_of_a_configuration_show_it():
    from kinegrade.problems.figures import geometry

    inst = problems.generate("singularities", 4)
    robot, q = inst.figure.robot, inst.figure.q
    *_, T = geometry(robot, q)
    l1, l2 = inst.given["link_lengths"]
    t1, t2 = q
    assert np.allclose(T[:2, 3], [l1 * np.cos(t1) + l2 * np.cos(t1 + t2), l1 * np.sin(t1) + l2 * np.sin(t1 + t2)])
    assert "at the given joint values" in scene(inst.figure).title
    statics = problems.generate("static-torques", 4)
    assert statics.figure.force is not None and "F" in [lab.text for lab in scene(statics.figure).labels]


def test_the_readme_grading_example_is_a_valid_spec():
    import tomllib
    from pathlib import Path

    readme = (Path(__file__).resolve().parents[1] / "README.md").read_text()
    block = re.search(r"```toml\n(\[grading\].*?)```", readme, re.S).group(1)
    spec = spec_from_dict(tomllib.loads('title = "x"\nsecret = "readme-secret-1"\n' + block))
    inst = spec.problems[0].instance(3)
    assert [q.points for q in inst.parts] == [6.0, 4.0]
    assert inst.parts[0].credit == {"transposed": 0.0, "degrees": 0.5, "twist-order-swapped": 0.5, "space-body-swapped": 0.25}
    assert inst.parts[0].tolerance.words() == "within 2% or ±0.01"
    for bad, said in [({"credit": {"transposd": 1}}, r"grading.credit.transposd: not a diagnosis"),
                      ({"credit": {"transposed": -0.5}}, r"grading.credit.transposed: expected a share .* from 0 to 1; got -0.5"),
                      ({"tolerance": {"sigfig": 3, "atol": 1}}, r"grading.tolerance: give rtol and atol, or sigfig, or decdig"),
                      ({"tolerance": {"digits": 3}}, r"grading.tolerance.digits: not a tolerance"),
                      ({"parts": {"V_s": 6, "V_b": 3}}, r"problems\[0\].grading.parts: the parts' points add up to 9; the problem's points are 10"),
                      ({"parts": {"V_s": 6, "V_c": 4}}, r"problems\[0\].grading: 'V_c' is not a part of this problem")]:
        with pytest.raises(ValueError, match=said):
            spec_from_dict({"title": "x", "secret": "readme-secret-1",
                            "problems": [{"type": "twist-from-rates", "points": 10, "grading": bad}]})


def test_a_figure_holds_the_robot_and_draws_it_with_the_robots_own_kinematics():
    from kinegrade.problems.figures import geometry
    from kinegrade.problems.model import Figure

    with pytest.raises(ValueError, match="robot: expected a Robot"):
        Figure(named_robot("ur5").to_dict())
    for type_id in ("poe-fk", "jacobian-space", "dh-fk", "manipulability", "ik-spherical-wrist"):
        for seed in range(5):
            fig = problems.generate(type_id, seed).figure
            q = np.zeros(fig.robot.n) if fig.q is None else np.array(fig.q)
            *_, T = geometry(fig.robot, q)
            assert np.allclose(T, fig.robot.fk(q), atol=1e-12), (type_id, seed)
            again = Figure.from_dict(json.loads(json.dumps(fig.to_dict())))
            assert again.to_dict() == fig.to_dict() and isinstance(again.robot, type(fig.robot))


def run(capsys, *argv):
    code = main([str(a) for a in argv])
    out = capsys.readouterr()
    return code, out.out, out.err


def test_list_and_generate(capsys):
    code, out, _ = run(capsys, "list")
    lines = out.strip().splitlines()
    assert code == 0 and [line.split()[0] for line in lines if not line.startswith(" ")] == problems.types()
    assert "    --option case=any|two|one|none  (default any)" in out and "--option hand=true|false  (default true)" in out
    code, out, _ = run(capsys, "list", "--json")
    assert [r["id"] for r in json.loads(out)] == problems.types()
    code, out, _ = run(capsys, "generate", "poe-fk", "--seed", "4", "--count", "2", "--option", "joints=RRPR", "--json")
    data = json.loads(out)
    assert code == 0 and len(data) == 2
    assert data[1] == problems.generate("poe-fk", 5, joints="RRPR").to_dict()
    code, out, _ = run(capsys, "generate", "dh-link-transform", "--seed", "1", "--option", "hand=false")
    assert code == 0 and "### Answer" in out


@pytest.mark.parametrize("argv, needle", [
    (["generate", "nope", "--seed", "1"], "unknown problem type 'nope'"),
    (["generate", "poe-fk", "--seed", "1", "--option", "colour=red"], "option 'colour'"),
    (["generate", "poe-fk", "--seed", "x"], "invalid int value"),
    (["generate", "poe-fk", "--seed", "-3"], "--seed: expected a non-negative integer"),
    (["generate", "poe-fk", "--seed", "1", "--option", "nonsense"], "expected key=value"),
    (["generate", "dh-fk", "--seed", "1", "--option", "hand=maybe"], "expected true or false"),
])
def test_generate_bad_input_is_one_line_exit_2(capsys, argv, needle):
    code, _, err = run(capsys, *argv)
    assert code == 2 and needle in err and err.count("\n") == 1
