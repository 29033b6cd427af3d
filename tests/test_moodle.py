"""The Moodle XML question bank: it parses, it has Moodle's structure, and every blank is the key.

Each variant is regenerated here from its quiz seed (not read back from the exporter), and
every Cloze blank is checked against that key: the value, the 100% mark, the tolerance the
part states, and our own grader's verdict on either side of that tolerance.
"""

import base64
import re
import xml.etree.ElementTree as ET

import numpy as np
import pytest

from kinegrade.cli import main
from kinegrade.grader import grade
from kinegrade.moodle.export import number_text, quiz_xml, write_moodle
from kinegrade.problems import generate
from kinegrade.problems.model import Kind
from kinegrade.problems.spec import example_spec_path, load_spec, quiz_seed, spec_from_dict

VARIANTS = 2
MARKER = re.compile(r"\{(\d+):([A-Z]+):([^}]*)\}")


@pytest.fixture(scope="module")
def demo():
    spec = load_spec(example_spec_path("demo"))
    text, skipped = quiz_xml(spec, VARIANTS)
    return spec, text, skipped, ET.fromstring(text.split("\n", 1)[1])


def _key_instance(spec, k, v):
    p = spec.problems[k]
    return generate(p.type, quiz_seed(spec.secret, spec.slug, v, p.id), **p.options).with_points(p.points)


def _questions(root):
    """(category path, [cloze questions]) in file order."""
    out = []
    for q in root.findall("question"):
        if q.get("type") == "category":
            out.append((q.find("category/text").text, []))
        else:
            out[-1][1].append(q)
    return out


@pytest.mark.xdist_group("moodle-demo")  # the module's bank, built once
def test_the_bank_has_moodles_structure(demo):
    spec, text, skipped, root = demo
    assert text.startswith('<?xml version="1.0" encoding="UTF-8"?>\n<quiz>')
    assert {q.get("type") for q in root.findall("question")} == {"category", "cloze"}
    cats = _questions(root)
    assert len(cats) == len(spec.problems) - len(skipped) > 20
    for path, questions in cats:
        assert path.startswith("$course$/top/") and path.count("/") == 3
        assert len(questions) == VARIANTS
        for q in questions:
            assert q.find("name/text").text.strip()
            qt = q.find("questiontext")
            assert qt.get("format") == "html" and qt.find("text").text
            assert q.find("generalfeedback").get("format") == "html"
            assert q.find("penalty").text == "0"
    ids = [q.find("idnumber").text for _, qs in cats for q in qs]
    assert len(set(ids)) == len(ids)


@pytest.mark.xdist_group("moodle-demo")  # the module's bank, built once
def test_joint_angle_problems_are_left_out_and_named(demo):
    spec, _, skipped, _ = demo
    left = {t for _, t, _ in skipped}
    assert left and all(t.startswith("ik-") for t in left)
    for k, t, reason in skipped:
        assert spec.problems[k - 1].type == t and "forward kinematics" in reason
        inst = _key_instance(spec, k - 1, 1)
        assert any(p.kind.is_angles for p in inst.parts)


@pytest.mark.xdist_group("moodle-demo")  # the module's bank, built once
def test_every_blank_is_the_key_with_the_stated_tolerance(demo):
    spec, _, skipped, root = demo
    left = {k - 1 for k, _, _ in skipped}
    cats = iter(_questions(root))
    checked = {"number": 0, "entry": 0, "choice": 0, "count": 0}
    for k in range(len(spec.problems)):
        if k in left:
            continue
        _, questions = next(cats)
        for v, q in enumerate(questions, start=1):
            inst = _key_instance(spec, k, v)
            text = q.find("questiontext/text").text
            markers = MARKER.findall(text)
            # a transform's constant bottom row [0, 0, 0, 1] is printed, not asked (it would be points for nothing)
            asked = {p.name: p.answer[:3] if p.kind == Kind.TRANSFORM else p.answer for p in inst.parts}
            assert len(markers) == sum(a.size for a in asked.values()), (k, v)
            if any(p.kind == Kind.TRANSFORM for p in inst.parts):
                assert ">0</td>" in text and ">1</td>" in text
            it = iter(markers)
            weight_of = {}
            for part in inst.parts:
                key = asked[part.name]
                got = [next(it) for _ in range(key.size)]
                weight_of[part.name] = sum(int(w) for w, _, _ in got)
                if part.kind == Kind.CHOICE:
                    (w, kind, body), = got
                    assert kind == "MULTICHOICE"
                    options = body.split("~")
                    assert sorted(options) == sorted(f"%{'100' if c.number == key[0, 0] else '0'}%{c.number}"
                                                     for c in part.choices)
                    checked["choice"] += 1
                    continue
                values = []
                for (w, kind, body), want in zip(got, key.ravel()):
                    assert kind == "NUMERICAL"
                    m = re.fullmatch(r"=(-?[0-9.]+):([0-9.]+)", body)
                    assert m, body  # '=' is Moodle's 100%; plain decimals, no exponent
                    value, tol = float(m.group(1)), float(m.group(2))
                    assert abs(value - want) <= 1e-9 * max(1.0, abs(want))
                    if part.kind == Kind.COUNT:
                        assert tol == 0.0
                        checked["count"] += 1
                    else:
                        t = part.tolerance
                        assert t.mode == "relabs"
                        assert tol == pytest.approx(t.atol + t.rtol * abs(want), rel=1e-9, abs=1e-12)
                        checked["entry" if key.size > 1 else "number"] += 1
                    values.append((value, tol))
                if part.kind == Kind.COUNT:
                    continue
                inside = np.array([x + 0.9 * tol for x, tol in values]).reshape(key.shape)
                if part.kind == Kind.TRANSFORM:
                    inside = np.vstack([inside, part.answer[3:]])
                assert grade(part, inside).score == 1.0, (k, v, part.name)
                outside = inside.copy()
                outside.flat[0] = values[0][0] + 1.1 * values[0][1] + 1e-9
                assert grade(part, outside).score < 1.0, (k, v, part.name)
            # Cloze marks blanks on their own: each part's weights are in proportion to its points.
            total_w = sum(weight_of.values())
            for part in inst.parts:
                assert weight_of[part.name] / total_w == pytest.approx(part.points / inst.points, rel=1e-9)
    assert all(n > 0 for n in checked.values()), checked


@pytest.mark.xdist_group("moodle-demo")  # the module's bank, built once
def test_figures_are_embedded_as_files_of_the_question(demo):
    _, _, _, root = demo
    with_figure = 0
    for q in root.findall("question[@type='cloze']"):
        qt = q.find("questiontext")
        files = qt.findall("file")
        if "@@PLUGINFILE@@/figure.png" in qt.find("text").text:
            (f,) = files
            assert f.get("name") == "figure.png" and f.get("encoding") == "base64" and f.get("path") == "/"
            assert base64.b64decode(f.text)[:4] == b"\x89PNG"
            with_figure += 1
        else:
            assert not files
    assert with_figure > 10


@pytest.mark.xdist_group("moodle-demo")  # the module's bank, built once
def test_math_is_for_moodles_filters_and_text_is_escaped(demo):
    _, text, _, root = demo
    html = "".join(q.find("questiontext/text").text for q in root.findall("question[@type='cloze']"))
    assert r"\(" in html and "$" not in html.replace("$course$", "")
    assert "<script" not in html.lower()
    assert all(t in html for t in ("<p>", "<table", "<ol>"))


def test_the_same_spec_gives_the_same_bytes():
    spec = spec_from_dict({"title": "M", "secret": "moodle-test-secret-1", "problems": [
        {"type": "jacobian-space", "points": 3}, {"type": "singularities", "points": 5}]})
    assert quiz_xml(spec, 2)[0] == quiz_xml(spec, 2)[0]
    assert quiz_xml(spec, 2)[0] != quiz_xml(spec, 3)[0]


def test_bad_arguments_are_named(tmp_path):
    spec = spec_from_dict({"title": "M", "secret": "moodle-test-secret-1", "problems": [{"type": "ik-planar-2r"}]})
    with pytest.raises(ValueError, match="no problem can be a Moodle Cloze question: problem 1 \\(ik-planar-2r\\)"):
        write_moodle(spec, 2, tmp_path / "q.xml")
    ok = spec_from_dict({"title": "M", "secret": "moodle-test-secret-1", "problems": [{"type": "singularities"}]})
    with pytest.raises(ValueError, match="--variants: expected a whole number from 1 to 500; got 0"):
        write_moodle(ok, 0, tmp_path / "q.xml")
    with pytest.raises(ValueError, match="--out: expected a file name ending in .xml"):
        write_moodle(ok, 1, tmp_path / "q.txt")


def test_cli_writes_the_bank_and_says_what_it_left_out(tmp_path, capsys):
    spec = tmp_path / "s.toml"
    spec.write_text('title = "M"\nsecret = "moodle-test-secret-1"\n[[problems]]\ntype = "singularities"\n'
                    '[[problems]]\ntype = "ik-planar-2r"\n')
    assert main(["export", "moodle", str(spec), "--variants", "3", "--out", str(tmp_path / "quiz.xml")]) == 0
    out = capsys.readouterr().out
    assert "1 question categories, 3 Cloze questions" in out and "left out problem 2 (ik-planar-2r)" in out
    assert (tmp_path / "quiz.xml").stat().st_mode & 0o077 == 0  # it holds the answers
    root = ET.parse(tmp_path / "quiz.xml").getroot()
    assert len(root.findall("question[@type='cloze']")) == 3


def test_numbers_are_plain_decimals():
    assert [number_text(x) for x in (1e-8, -2.5, 0.0, -0.0, 123456.789)] == ["0.00000001", "-2.5", "0", "0", "123456.789"]
    from kinegrade.problems.model import Tolerance

    assert float(Tolerance("relabs", 1e-2, 1e-3).bound(-3.0)) == pytest.approx(0.031)
    assert float(Tolerance("sigfig", 0, 0, 2).bound(0.0123)) == pytest.approx(0.51e-3)
    assert float(Tolerance("decdig", 0, 0, 3).bound(12.5)) == pytest.approx(0.51e-3)
