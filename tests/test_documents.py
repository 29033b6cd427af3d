"""Exams and answer keys: LaTeX compiles cleanly for every type, PDFs hold the answers, HTML keys render."""

import csv
import re
import shutil
import subprocess

import pytest

from kinegrade.cli import main
from kinegrade.documents.exam import write_exam
from kinegrade.documents.keys import write_keys
from kinegrade.problems.model import Kind
from kinegrade.problems.spec import example_spec_path, exam_instances, load_spec, spec_from_dict
from kinegrade.problems.text import num as latex_number
from kinegrade.render.latex import markdown_latex

TOPICS = ("screws", "poe", "jacobians", "dh", "velocity", "statics", "ik")
CHROMIUM = ["chromium", "--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
            "--disable-background-networking", "--disable-component-update", "--disable-sync"]
RAW_LATEX = re.compile(r"\\[A-Za-z]+|\$|\\\\")


@pytest.fixture(scope="module")
def exam(tmp_path_factory):
    assert shutil.which("latexmk") and shutil.which("pdftotext"), ".ci/run installs latexmk, TeX Live and poppler-utils"
    out = tmp_path_factory.mktemp("exam")
    spec = load_spec(example_spec_path("demo"))
    return spec, out, write_exam(spec, 1, out)  # every type, built to PDF once (versions: see below, without PDFs)


@pytest.mark.xdist_group("exam-pdf")  # the module's exam fixture, built once
def test_every_problem_type_compiles_without_errors_or_overfull_boxes(exam):
    spec, out, result = exam
    assert result["pdf"] and result["message"] == "ok"
    assert result["overfull"] == []
    for name in ("exam", "key"):
        assert (out / "version-1" / f"{name}.pdf").stat().st_size > 10_000
        assert (out / "version-1" / f"{name}.tex").is_file()


def _pdf_text(path):
    return subprocess.run(["pdftotext", "-layout", str(path), "-"], capture_output=True, text=True, check=True).stdout.replace("−", "-")


@pytest.mark.xdist_group("exam-pdf")  # the module's exam fixture, built once
def test_the_key_pdf_contains_the_answers_and_the_exam_does_not(exam):
    spec, out, _ = exam
    key_text = _pdf_text(out / "version-1" / "key.pdf")
    exam_text = _pdf_text(out / "version-1" / "exam.pdf")
    assert "Name:" in exam_text and "Total" in exam_text and "Worked solution" in key_text
    found = 0
    for inst in exam_instances(spec, 1):
        for part in inst.parts:
            if part.kind == Kind.CHOICE:
                continue
            values = [latex_number(x) for x in part.answer.ravel() if abs(x) > 0.05 and not float(x).is_integer()]
            if values:
                assert values[0] in key_text, (inst.type, part.name, values[0])
                found += 1
    assert found > 20


def test_versions_differ_and_are_mapped_to_seeds(tmp_path):
    spec = spec_from_dict({"title": "Versions", "secret": "versions-secret-1",  # a figure each: 4 PDFs to draw, not 40
                           "problems": [{"type": "jacobian-space"}, {"type": "static-torques"}]})
    out = tmp_path / "two"
    write_exam(spec, 2, out, pdf=False)
    with open(out / "versions.csv", newline="") as fh:
        rows = list(csv.DictReader(fh))
    assert len(rows) == 2 * len(spec.problems) and {r["version"] for r in rows} == {"1", "2"}
    seeds = {(r["version"], r["id"]): r["seed"] for r in rows}
    assert all(seeds[("1", p.id)] != seeds[("2", p.id)] for p in spec.problems)
    assert (out / "version-1" / "exam.tex").read_text() != (out / "version-2" / "exam.tex").read_text()
    figures = [(out / f"version-{v}" / "exam.tex").read_text().split("\\begin{tikzpicture}")[1:] for v in (1, 2)]
    assert len(figures[0]) == len(figures[1]) == 2 and figures[0] != figures[1]  # each version draws its own robots


@pytest.mark.xdist_group("exam-pdf")  # the module's exam fixture, built once
def test_answer_boxes_are_shaped_like_the_answer(exam):
    spec, out, _ = exam
    tex = (out / "version-1" / "exam.tex").read_text()
    inst = exam_instances(spec, 1)[9]  # jacobian-space
    n, m = inst.part("J_s").answer.shape
    section = tex.split("Problem 10:")[1].split("Problem 11:")[0]
    grid = section.split("\\begin{tabular}")[1].split("\\end{tabular}")[0]
    assert grid.count("\\\\[0.25cm]") == n and grid.split("\n")[0].count("p{") == m


def test_markdown_to_latex():
    assert markdown_latex("a_b & 50% # $x_1$") == r"a\_b \& 50\% \# $x_1$"
    table = markdown_latex("| $i$ | $a$ |\n|---|---|\n| 1 | 2 |")
    assert "\\begin{tabular}{|c|c|}" in table and "1 & 2" in table
    assert "adjustbox" in markdown_latex("Let $M = \\begin{bmatrix} 1 & 0 \\\\ 0 & 1 \\end{bmatrix}$.")


def test_without_latexmk_the_tex_is_still_written(tmp_path, monkeypatch):
    import kinegrade.documents.pdf as pdf

    monkeypatch.setattr(pdf.shutil, "which", lambda name: None)
    spec = load_spec(example_spec_path("statics"))
    r = write_exam(spec, 1, tmp_path)
    assert not r["pdf"] and "latexmk is not installed" in r["message"]
    assert (tmp_path / "version-1" / "exam.tex").is_file() and not (tmp_path / "version-1" / "exam.pdf").exists()


#: The topics printed in Chromium (a launch each); every topic's key is checked for unconverted math without it.
PRINTED = ("jacobians", "dh", "ik")


@pytest.mark.parametrize("topic", TOPICS)
def test_html_key_renders_in_headless_chromium(tmp_path, topic):
    assert shutil.which("chromium"), ".ci/run installs Debian's chromium"
    spec = load_spec(example_spec_path(topic))
    write_keys(spec, ["ada", "bob"], tmp_path)
    page = tmp_path / "ada.html"
    html = page.read_text()
    assert "<math" in html and "<script" not in html and "Content-Security-Policy" in html
    assert not re.search(r"(src|href)\s*=\s*[\"']?https?:", html)  # nothing to fetch: it renders offline
    assert not re.search(r"<code>[^<]*[\\^_{}][^<]*</code>", html)  # no math left as source (mathml()'s fallback)
    if topic not in PRINTED:
        return
    profile = tmp_path / "profile"
    if topic == "jacobians":  # one screenshot (a launch of Chromium each); every topic is printed below
        shot = tmp_path / f"{topic}.png"
        subprocess.run(CHROMIUM + [f"--user-data-dir={profile}", f"--screenshot={shot}", "--window-size=1000,1400", page.as_uri()],
                       capture_output=True, timeout=120, check=True)
        assert shot.stat().st_size > 20_000  # a rendered page, not a blank one
    pdf = tmp_path / f"{topic}.pdf"
    subprocess.run(CHROMIUM + [f"--user-data-dir={profile}", f"--print-to-pdf={pdf}", "--no-pdf-header-footer", page.as_uri()],
                   capture_output=True, timeout=120, check=True)
    text = _pdf_text(pdf)
    assert "Problem 1" in text and "Worked solution" in text
    assert not RAW_LATEX.search(text), RAW_LATEX.search(text).group(0)
    index = (tmp_path / "index.html").read_text()
    assert "ada.html" in index and "bob.md" in index and (tmp_path / "bob.tex").is_file()


def test_exam_and_key_commands(tmp_path, capsys):
    assert main(["exam", str(example_spec_path("poe")), "--versions", "1", "--out", str(tmp_path / "e"), "--no-pdf"]) == 0
    assert "No PDFs" in capsys.readouterr().out
    (tmp_path / "roster.csv").write_text("student\nada\ngrace\n")
    assert main(["key", str(example_spec_path("ik")), "--roster", str(tmp_path / "roster.csv"), "--out", str(tmp_path / "k")]) == 0
    assert (tmp_path / "k" / "grace.html").is_file()
    # a second run for fewer students leaves no stale keys behind (and touches nothing it did not write)
    (tmp_path / "k" / "notes.md").write_text("mine")
    (tmp_path / "roster.csv").write_text("student\nada\n")
    assert main(["key", str(example_spec_path("ik")), "--roster", str(tmp_path / "roster.csv"), "--out", str(tmp_path / "k")]) == 0
    assert not (tmp_path / "k" / "grace.html").exists() and (tmp_path / "k" / "ada.html").is_file()
    assert (tmp_path / "k" / "notes.md").read_text() == "mine"
    assert "grace" not in (tmp_path / "k" / "index.html").read_text()
    assert main(["exam", str(example_spec_path("poe")), "--versions", "0", "--out", str(tmp_path / "e")]) == 2


# --- Paper a department would print: the text layer, fonts, points, part and box together -------------------------

_LEADING_PUNCTUATION = re.compile(r"^[.,;:?!)]")
_TYPING = re.compile(r"typed|\[\[|\[a; ?b|\[a b|pi/2|sqrt\(")
_POINTS = re.compile(r"\[(\d+(?:\.\d+)?) pt\]|\((\d+(?:\.\d+)?) points\)")


def _pages(path):
    """The text of each page (pdftotext, layout kept)."""
    return _pdf_text(path).split("\f")


@pytest.mark.xdist_group("exam-pdf")  # the module's exam fixture, built once
@pytest.mark.parametrize("name", ["exam", "key"])
def test_the_text_layer_reads_as_printed(exam, name):
    spec, out, _ = exam
    pdf = out / "version-1" / f"{name}.pdf"
    text = _pdf_text(pdf)
    lines = [line.strip() for line in text.splitlines() if line.strip()]
    starts = [line for line in lines if _LEADING_PUNCTUATION.match(line)]
    assert not starts, starts[:5]  # no orphaned punctuation: small vectors inline, a display keeps its period
    assert not _TYPING.search(text), _TYPING.search(text).group(0)  # no online typing rules on paper
    names = {p.name for inst in exam_instances(spec, 1) for p in inst.parts}
    ids = [n for n in names if "_" in n or re.search(r"[a-z][0-9]|[a-z][A-Z]", n)]
    assert len(ids) > 10
    for n in ids:  # internal part ids (T_sb, theta1, V_mat) never reach the page, not even split as "T _sb"
        assert not re.search(re.escape(n).replace("_", r"\s*_\s*") + r"(?![A-Za-z])", text), n
    assert "_" not in text and "theta" not in text and "T_space" not in text
    printed = [float(a or b) for a, b in _POINTS.findall(text)]
    assert len(printed) > 40 and all(round(x, 1) == x for x in printed)  # at most one decimal
    fonts = subprocess.run(["pdffonts", str(pdf)], capture_output=True, text=True, check=True).stdout
    assert "Type 3" not in fonts and ("Type 1" in fonts or "TrueType" in fonts)  # vector fonts, figures included
    assert "DejaVu" not in fonts and "LMMono" in fonts  # figures drawn in the document (TikZ), in its own fonts
    assert text.count(" at home") + text.count("at the given joint values") >= 20  # each figure's title, as text


@pytest.mark.xdist_group("exam-pdf")  # the module's exam fixture, built once
def test_each_part_label_sits_on_the_page_of_its_answer_box(exam):
    spec, out, _ = exam
    pages = _pages(out / "version-1" / "exam.pdf")
    slots = sum(len(i.parts) for i in exam_instances(spec, 1))
    seen = 0
    for page in pages:
        for tag in re.findall(r"Answer (\d+(?:\([a-z]\))?)", page):
            seen += 1
            heads = [line for line in page.splitlines() if re.match(re.escape(tag) + r"\s", line.strip())]
            assert heads, (tag, page[:300])
    assert seen == slots
    tex = (out / "version-1" / "exam.tex").read_text()
    assert "\\newpage" not in tex.split("\\section*", 1)[1]  # problems flow by default (a midterm)
    assert "\\vspace{4cm}" in tex and "\\rule{0pt}{4cm}" in tex and "\\rule{0pt}{2cm}" in tex  # sized by each answer


@pytest.mark.xdist_group("exam-pdf")  # the module's exam fixture, built once
def test_the_demo_exam_reads_as_pages_a_course_would_hand_out(exam):
    """Issue 27: the cover fits its page, page numbers are unique, a statement is kept with its first part,
    and every problem type fits in under 30 pages."""
    spec, out, _ = exam
    pages = [p for p in _pages(out / "version-1" / "exam.pdf") if p.strip()]
    assert len(pages) < 30, len(pages)
    assert "Total" in pages[0] and "Give numbers to at least three significant figures" in pages[0]  # the whole cover
    assert "Problem 1:" in pages[1]
    numbers = [int(p.strip().splitlines()[-1]) for p in pages[1:]]
    assert numbers == list(range(2, len(pages) + 1))  # the cover is page 1, unnumbered; no number twice
    for k, inst in enumerate(exam_instances(spec, 1), 1):
        page = next(p for p in pages if f"Problem {k}:" in p)
        first = f"{k}(a)" if len(inst.parts) > 1 else f"{k}"
        assert f"Answer {first}" in page, (k, "the statement is on a page without its first part")


def test_points_split_into_printable_amounts():
    from kinegrade.problems.points import split_points
    from kinegrade import problems

    for total, n in [(5, 3), (10, 3), (1, 3), (7, 2), (2.5, 4), (3, 8)]:
        shares = split_points(total, n)
        assert abs(sum(shares) - total) < 1e-9 and all(round(x, 1) == x for x in shares) and min(shares) > 0
        assert max(shares) - min(shares) <= 0.5 + 1e-9
    assert split_points(5, 3) == [2.0, 1.5, 1.5]
    inst = problems.generate("singularities", seed=1).with_points(5)
    assert [p.points for p in inst.parts] == [2.0, 1.5, 1.5]


def test_page_breaks_and_working_space_are_the_spec_s_to_choose(tmp_path):
    base = {"title": "Midterm", "secret": "paper-secret-1", "problems": [{"type": "screw-axis", "working_space": 7},
                                                                         {"type": "poe-fk"}]}
    r = write_exam(spec_from_dict(base | {"paper": {"page_break": "problem", "working_space": 3}}), 1, tmp_path / "a")
    tex = (tmp_path / "a" / "version-1" / "exam.tex").read_text()
    assert tex.split("\\section*", 1)[1].count("\\newpage") == 1 and "\\rule{0pt}{7cm}" in tex and "{3cm}" in tex
    pages = _pages(tmp_path / "a" / "version-1" / "exam.pdf")
    assert r["pdf"] and [i for i, p in enumerate(pages) if "Problem 2:" in p] != [i for i, p in enumerate(pages) if "Problem 1:" in p]
    for bad, said in [({"page_break": "part"}, "paper.page_break"), ({"working_space": "lots"}, "paper.working_space"),
                      ({"margins": 1}, "unknown key 'margins'")]:
        with pytest.raises(ValueError, match=re.escape(said)):
            spec_from_dict(base | {"paper": bad})
    with pytest.raises(ValueError, match=r"problems\[0\]\.working_space"):
        spec_from_dict(base | {"problems": [{"type": "screw-axis", "working_space": -1}]})


def test_handouts_are_per_student_without_answers(tmp_path, capsys):
    (tmp_path / "roster.csv").write_text("student\nada\ngrace\n")
    spec_path = tmp_path / "ik.toml"
    spec_path.write_text('title = "IK handout"\nsecret = "handout-secret-1"\n[[problems]]\ntype = "ik-planar-2r"\n'
                         '[[problems]]\ntype = "ik-spherical-wrist"\n[[problems]]\ntype = "poe-fk"\n')
    assert main(["handout", str(spec_path), "--roster", str(tmp_path / "roster.csv"), "--out", str(tmp_path / "h")]) == 0
    assert "PDFs built." in capsys.readouterr().out
    spec = load_spec(spec_path)
    from kinegrade.problems.spec import instances_for

    for sid in ("ada", "grace"):
        md = (tmp_path / "h" / f"{sid}.md").read_text()
        text = _pdf_text(tmp_path / "h" / f"{sid}.pdf")
        assert md.count("## Problem") == len(spec.problems) and "Answer 1" in text and "Worked solution" not in text
        for inst in instances_for(spec, sid):
            for part in inst.parts:  # the statement data is there, the answers are not
                if part.kind == Kind.JOINT_ANGLE_SET:
                    for x in part.answer.ravel():
                        if abs(x) > 0.1 and not float(x).is_integer():
                            assert latex_number(x) not in md and latex_number(x) not in text, (sid, inst.type, x)
        assert "figures/" in md and all((tmp_path / "h" / f).is_file() for f in re.findall(r"\((figures/[^)]+)\)", md))
        assert text.count("J1: revolute") == 3  # each problem's figure, drawn in the document
        assert all(f.endswith(".svg") for f in re.findall(r"\((figures/[^)]+)\)", md))  # the Markdown's own pictures
    assert (tmp_path / "h" / "ada.md").read_text() != (tmp_path / "h" / "grace.md").read_text()
    assert main(["handout", str(spec_path), "--out", str(tmp_path / "s"), "--no-pdf"]) == 0
    assert (tmp_path / "s" / "sample-student.md").is_file() and not (tmp_path / "s" / "sample-student.pdf").exists()


def test_progress_bars_go_to_standard_error_only_when_asked(tmp_path, capsys):
    spec = load_spec(example_spec_path("statics"))
    write_exam(spec, 1, tmp_path / "quiet", pdf=False)
    assert capsys.readouterr().err == ""
    write_exam(spec, 1, tmp_path / "bar", pdf=False, progress=True)
    write_keys(spec, ["ada"], tmp_path / "keys", progress=True)
    err = capsys.readouterr().err
    assert "exam [" in err and "2/2" in err and "key [" in err and "1/1" in err
    assert (tmp_path / "quiet" / "version-1" / "exam.tex").read_text() == (tmp_path / "bar" / "version-1" / "exam.tex").read_text()


def test_a_document_states_the_conventions_once_not_under_every_problem(tmp_path):
    """The cover (or header) states them; each statement used to repeat "Twists and screws are written [ω; v]..."."""
    from kinegrade.documents.keys import key_html, key_latex, key_markdown
    from kinegrade.documents.problemset import write_problem_set
    from kinegrade.problems.spec import instances_for
    from kinegrade.problems.text import CONVENTION_NOTE
    from kinegrade.render.sheet import CONVENTIONS

    spec = load_spec(example_spec_path("demo"))
    instances = instances_for(spec, "sample-student")
    carrying = [i.type for i in instances if CONVENTION_NOTE in i.statement]
    assert len(carrying) > 5  # the problems themselves still carry it (a PL question or a Moodle item stands alone)
    md = key_markdown(spec, "sample-student", instances)
    assert CONVENTION_NOTE not in md and md.count("angular part first") == 1
    html = key_html(spec, "sample-student", instances)
    assert html.count("angular part first") == 1
    problem_set = write_problem_set(instances, tmp_path / "ps").read_text()
    assert CONVENTION_NOTE not in problem_set and problem_set.count("angular part first") == 1
    latex = key_latex(spec, "sample-student", instances)  # the exam's layout: the cover says it
    assert latex.count("angular part first") == 1 and "angular part first" in CONVENTIONS


def test_a_class_s_handouts_share_one_compiled_preamble_and_build_the_same_bytes_again(tmp_path, monkeypatch):
    """Issue 27 (class scale): one pdfTeX format for the class, one pdflatex run a student; latexmk for one document."""
    import kinegrade.documents.pdf as pdf
    from kinegrade.documents.handout import write_handouts

    spec = spec_from_dict({"title": "Scale", "secret": "scale-secret-1", "problems": [{"type": "jacobian-space"}]})
    made = []
    real = pdf._format
    monkeypatch.setattr(pdf, "_format", lambda preamble, where: made.append(where) or real(preamble, where))
    for run in ("one", "two"):
        assert write_handouts(spec, ["ada", "grace"], tmp_path / run)["pdf"]
    assert len(made) == 2  # once per run, for both students
    for sid in ("ada", "grace"):
        assert (tmp_path / "one" / f"{sid}.pdf").read_bytes() == (tmp_path / "two" / f"{sid}.pdf").read_bytes()
        assert not (tmp_path / "one" / f"{sid}.aux").exists() and not (tmp_path / "one" / f"{sid}.log").exists()
    assert write_handouts(spec, ["ada"], tmp_path / "latexmk")["pdf"] and len(made) == 2  # one document: latexmk
    assert "Answer 1" in _pdf_text(tmp_path / "latexmk" / "ada.pdf")


def test_html_keys_show_script_letters_and_primes_as_chromium_draws_them_and_print_wide_steps_whole(tmp_path):
    """Issue 27: 𝒱′ read as V́ (mathvariant="script" is drawn upright, and a prime in a superscript is raised twice);
    a 4×4 and a 6×6 matrix side by side in one display were cut at the printed page's edge."""
    from kinegrade.documents.keys import key_html
    from kinegrade.render.html import display_pieces, mathml

    assert "<mi>𝒱&#x02032;</mi>" in mathml(r"\mathcal V'") and "mathvariant" not in mathml(r"[\mathcal V'] + \mathcal{B}_b")
    spec = spec_from_dict({"title": "Wide", "secret": "wide-secret-1",
                           "problems": [{"type": "jacobian-space", "options": {"n": 6, "robot": "general"}}, {"type": "twist-matrix"}]})
    from kinegrade.problems.spec import instances_for

    instances = instances_for(spec, "ada")
    page = key_html(spec, "ada", instances)
    assert 'mathvariant="script"' not in page and "𝒱&#x02032;" in page
    wide = next(s for s in instances[0].steps if "Ad" in s.latex)
    assert len(display_pieces(wide.latex)) == 2  # T_k and [Ad_T] are blocks of their own, stacked when printed
    css = page.split("<style>")[1].split("</style>")[0]
    assert "@media print" in css and ".answer,math[display=block]{overflow:visible}" in css
