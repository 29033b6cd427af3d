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
from kinegrade.problems.spec import example_spec_path, exam_instances, load_spec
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
    return spec, out, write_exam(spec, 2, out)


def test_every_problem_type_compiles_without_errors_or_overfull_boxes(exam):
    spec, out, result = exam
    assert result["pdf"] and result["message"] == "ok"
    assert result["overfull"] == []
    for v in (1, 2):
        for name in ("exam", "key"):
            assert (out / f"version-{v}" / f"{name}.pdf").stat().st_size > 10_000
            assert (out / f"version-{v}" / f"{name}.tex").is_file()


def _pdf_text(path):
    return subprocess.run(["pdftotext", "-layout", str(path), "-"], capture_output=True, text=True, check=True).stdout.replace("−", "-")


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


def test_versions_differ_and_are_mapped_to_seeds(exam):
    spec, out, _ = exam
    with open(out / "versions.csv", newline="") as fh:
        rows = list(csv.DictReader(fh))
    assert len(rows) == 2 * len(spec.problems) and {r["version"] for r in rows} == {"1", "2"}
    seeds = {(r["version"], r["id"]): r["seed"] for r in rows}
    assert all(seeds[("1", p.id)] != seeds[("2", p.id)] for p in spec.problems)
    assert (out / "version-1" / "exam.tex").read_text() != (out / "version-2" / "exam.tex").read_text()
    assert "figure-7.pdf" in (out / "version-1" / "exam.tex").read_text()


def test_answer_boxes_are_shaped_like_the_answer(exam):
    spec, out, _ = exam
    tex = (out / "version-1" / "exam.tex").read_text()
    inst = exam_instances(spec, 1)[9]  # jacobian-space
    n, m = inst.part("J_s").answer.shape
    section = tex.split("Problem 10:")[1].split("\\newpage")[0]
    grid = section.split("\\begin{tabular}")[1].split("\\end{tabular}")[0]
    assert grid.count("\\\\[0.55cm]") == n and grid.split("\n")[0].count("p{") == m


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


@pytest.mark.parametrize("topic", TOPICS)
def test_html_key_renders_in_headless_chromium(tmp_path, topic):
    assert shutil.which("chromium"), ".ci/run installs Debian's chromium"
    spec = load_spec(example_spec_path(topic))
    write_keys(spec, ["ada", "bob"], tmp_path)
    page = tmp_path / "ada.html"
    html = page.read_text()
    assert "<math" in html and "<script" not in html and "Content-Security-Policy" in html
    assert not re.search(r"(src|href)\s*=\s*[\"']?https?:", html)  # nothing to fetch: it renders offline
    profile = tmp_path / "profile"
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
