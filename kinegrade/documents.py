"""Printable exams and instructor answer keys with worked steps.

    kinegrade exam SPEC --versions N --out DIR
        DIR/version-<k>/exam.tex, exam.pdf, key.tex, key.pdf, figures; DIR/versions.csv
    kinegrade key SPEC [--roster ROSTER.csv] --out DIR
        DIR/<id>.html (standalone, math as MathML: no network needed), <id>.md, <id>.tex; DIR/index.html

Statements are written once, in Markdown with LaTeX math, and turned into LaTeX
for print and into HTML (MathML made here by latex2mathml) for screens. PDFs
are built with latexmk when it is installed; otherwise the .tex files are
still written and the command says so.
"""

from __future__ import annotations

import csv
import html
import io
import os
import re
import shutil
import subprocess
from dataclasses import dataclass
from pathlib import Path

from .plruntime import markdown_blocks, markdown_html
from .problems.figures import render_instance
from .problems.model import Instance
from .problems.spec import Spec, instances_for
from .problemset import atomic_write
from .reference.steps import latex_matrix, latex_number

PREAMBLE = r"""\pdftrailerid{}
\documentclass[11pt]{article}
\usepackage[a4paper,margin=2cm]{geometry}
\usepackage[T1]{fontenc}
\usepackage{amsmath,amssymb}
\usepackage{graphicx}
\usepackage{adjustbox}
\usepackage{array}
\usepackage{textcomp}
\usepackage{newunicodechar}
\newunicodechar{−}{\ensuremath{-}}
\newunicodechar{×}{\ensuremath{\times}}
\newunicodechar{°}{\ensuremath{^\circ}}
\newunicodechar{θ}{\ensuremath{\theta}}
\newunicodechar{ω}{\ensuremath{\omega}}
\newunicodechar{φ}{\ensuremath{\phi}}
\newunicodechar{π}{\ensuremath{\pi}}
\newunicodechar{λ}{\ensuremath{\lambda}}
\newunicodechar{σ}{\ensuremath{\sigma}}
\newunicodechar{ᵀ}{\ensuremath{^T}}
\newunicodechar{⁻}{\ensuremath{^-}}
\newunicodechar{¹}{\ensuremath{^1}}
\newunicodechar{†}{\ensuremath{^\dagger}}
\newunicodechar{≤}{\ensuremath{\le}}
\newunicodechar{≥}{\ensuremath{\ge}}
\newunicodechar{–}{--}
\newunicodechar{…}{\ldots}
\newunicodechar{→}{\ensuremath{\to}}
\newunicodechar{‖}{\ensuremath{\|}}
\newunicodechar{∈}{\ensuremath{\in}}
\newunicodechar{√}{\ensuremath{\surd}}
\newunicodechar{Σ}{\ensuremath{\Sigma}}
\setlength{\parindent}{0pt}
\setlength{\parskip}{0.5em}
\setlength{\emergencystretch}{3em}
\sloppy
"""


@dataclass(frozen=True)
class BuildResult:
    tex: Path
    pdf: Path | None
    message: str
    overfull: tuple = ()


# --- Markdown with math → LaTeX -------------------------------------------------------

_MATH = re.compile(r"(\$\$.+?\$\$|\$[^$]+?\$)", re.S)
_TEXT_ESCAPES = {"\\": r"\textbackslash{}", "&": r"\&", "%": r"\%", "#": r"\#", "_": r"\_", "{": r"\{", "}": r"\}",
                 "~": r"\textasciitilde{}", "^": r"\textasciicircum{}"}


def _tex_text(text: str) -> str:
    text = "".join(_TEXT_ESCAPES.get(c, c) for c in text)
    text = text.replace("\u03b8\u0307", r"\ensuremath{\dot\theta}").replace("\u0307", "")  # θ̇ is θ + a combining dot
    text = re.sub(r"`([^`]+)`", r"\\texttt{\1}", text)
    text = re.sub(r"\*\*([^*]+)\*\*", r"\\textbf{\1}", text)
    return re.sub(r"(?<![*\w])\*([^*\n]+)\*(?!\w)", r"\\emph{\1}", text)


def _fit(tex: str) -> str:
    """Display math that never overflows the line."""
    return r"\[\adjustbox{max width=\linewidth}{$\displaystyle " + tex + r"$}\]"


def _tex_inline(text: str) -> str:
    out = []
    for k, chunk in enumerate(_MATH.split(text)):
        if not k % 2:
            out.append(_tex_text(chunk))
            continue
        body = chunk.strip("$")
        wide = "begin{bmatrix}" in body or chunk.startswith("$$") or len(body) > 60
        out.append(_fit(body) if wide else f"${body}$")
    return "".join(out)


def markdown_latex(md: str) -> str:
    """A statement in Markdown (paragraphs, lists, tables, code, bold; $ math) as LaTeX.

    Examples
    --------
    >>> markdown_latex("Find $T_{sb}$ for `robot_1`:\\n\\n- a\\n- b")
    'Find $T_{sb}$ for \\\\texttt{robot\\\\_1}:\\n\\n\\\\begin{itemize}\\n\\\\item a\\n\\\\item b\\n\\\\end{itemize}'
    """
    out = []
    for kind, body in markdown_blocks(md):
        if kind in ("ul", "ol"):
            env = "itemize" if kind == "ul" else "enumerate"
            out.append(f"\\begin{{{env}}}\n" + "\n".join(r"\item " + _tex_inline(item) for item in body) + f"\n\\end{{{env}}}")
        elif kind == "table":
            rows = " \\\\ \\hline\n".join(" & ".join(_tex_inline(c) for c in r) for r in body)
            out.append("\\begin{center}\\small\\begin{tabular}{|" + "c|" * len(body[0]) + "}\\hline\n" + rows + " \\\\ \\hline\n\\end{tabular}\\end{center}")
        elif kind == "math":
            out.append(_fit(body.strip("$")))
        else:
            out.append(_tex_inline(body))
    return "\n\n".join(out)


# --- answers -------------------------------------------------------------------------------

def answer_latex(part) -> str:
    a = part.answer
    if part.kind == "choice":
        choice = part.choices[int(a[0, 0])] if part.choices else ""
        return f"{int(a[0, 0])}" + (r"\ \text{(" + _tex_text(choice) + ")}" if choice else "")
    if a.size == 1:
        return latex_number(a[0, 0])
    return latex_matrix(a)


def answer_box(part) -> str:
    """An empty box shaped like the answer: one cell per entry (a line for a number)."""
    n, m = part.answer.shape
    if part.kind in ("scalar", "choice") or (n, m) == (1, 1):
        return r"\fbox{\rule{0pt}{0.9cm}\rule{4cm}{0pt}}"
    if part.kind == "joint-angle-set":
        m = max(m, 2)
    width = min(1.7, (15.5 - 0.45 * m) / m)  # cells plus their padding fit the 17 cm text width
    row = " & ".join([""] * m) + r" \\[0.55cm] \hline"
    return ("\\begin{center}\\begin{tabular}{|" + ("p{%.2fcm}|" % width) * m + "}\\hline\n" + "\n".join([row] * n) +
            "\n\\end{tabular}\\end{center}")


def _steps_latex(inst) -> str:
    items = []
    for s in inst.steps:
        items.append(r"\item " + _tex_text(s.title) + ": " + _fit(s.latex))
    return "\\begin{enumerate}\n" + "\n".join(items) + "\n\\end{enumerate}" if items else ""


def problem_latex(inst: Instance, k: int, title: str, figure: str | None, key: bool) -> str:
    points = sum(p.points for p in inst.parts)
    out = [f"\\section*{{Problem {k}: {_tex_text(title)} \\hfill ({points:g} points)}}", markdown_latex(inst.statement)]
    if figure:
        out.append(f"\\begin{{center}}\\includegraphics[width=0.62\\linewidth]{{{figure}}}\\end{{center}}")
    for p in inst.parts:
        out.append(f"\\textbf{{{_tex_text(p.name)}}} ({p.points:g} pt): {_tex_inline(p.prompt)}")
        out.append(_fit(f"{p.name.replace('_', r'_{') + ('}' if '_' in p.name else '')} = {answer_latex(p)}") if key else answer_box(p))
    if key and inst.steps:
        out.append("\\paragraph{Worked solution}\n" + _steps_latex(inst))
    return "\n\n".join(out)


def document_latex(spec: Spec, instances, figures, version: str, key: bool) -> str:
    total = sum(p.points for i in instances for p in i.parts)
    cover = [r"\begin{titlepage}\centering\vspace*{3cm}",
             f"{{\\Huge {_tex_text(spec.title)}}}\\\\[1em]",
             f"{{\\Large {_tex_text(spec.course)}}}\\\\[1em]" if spec.course else "",
             f"{{\\Large {'Answer key, ' if key else ''}version {_tex_text(version)}}}\\\\[3em]",
             r"\begin{tabular}{ll}Name: & \rule{8cm}{0.4pt}\\[1.5em] Student ID: & \rule{8cm}{0.4pt}\end{tabular}\\[3em]" if not key else "",
             r"\begin{tabular}{|l|r|r|}\hline Problem & Points & Score \\ \hline"]
    for k, (inst, p) in enumerate(zip(instances, spec.problems), 1):
        cover.append(f"{k}. {_tex_text(p.title)} & {sum(x.points for x in inst.parts):g} & \\\\ \\hline")
    cover += [f"Total & {total:g} & \\\\ \\hline", r"\end{tabular}\\[2em]",
              r"\parbox{0.8\linewidth}{Twists and screws are $[\omega; v]$; vectors are columns; angles in radians unless stated.}",
              r"\end{titlepage}"]
    body = [problem_latex(inst, k, p.title, figures.get(k), key) for k, (inst, p) in enumerate(zip(instances, spec.problems), 1)]
    return PREAMBLE + "\\begin{document}\n" + "\n".join(c for c in cover if c) + "\n" + "\n\\newpage\n".join(body) + "\n\\end{document}\n"


def _figure_pdf(inst) -> bytes | None:
    if not inst.figure:
        return None
    from .problems.figures import render_robot

    return render_robot(inst.figure["robot"], "pdf")


def build_pdf(tex_path: Path) -> BuildResult:
    """latexmk → PDF next to the .tex; says why when it cannot."""
    latexmk = shutil.which("latexmk")
    if not latexmk:
        return BuildResult(tex_path, None, "latexmk is not installed: wrote the .tex only (install a TeX distribution, e.g. "
                                            "Debian's latexmk and texlive-latex-extra, to get PDFs)")
    cmd = [latexmk, "-pdf", "-interaction=nonstopmode", "-halt-on-error", "-file-line-error", tex_path.name]
    # Reproducible PDFs: a fixed date for pdfTeX's timestamps (and no trailer ID, set in the preamble).
    env = dict(os.environ, SOURCE_DATE_EPOCH="1700000000", FORCE_SOURCE_DATE="1")
    r = subprocess.run(cmd, cwd=tex_path.parent, capture_output=True, text=True, timeout=600, env=env)
    pdf = tex_path.with_suffix(".pdf")
    if r.returncode != 0 or not pdf.exists():
        log = tex_path.with_suffix(".log")
        tail = log.read_text(errors="replace")[-1500:] if log.exists() else r.stdout[-1500:]
        raise RuntimeError(f"LaTeX failed on {tex_path}:\n{tail}")
    log = tex_path.with_suffix(".log").read_text(errors="replace")
    overfull = tuple(m.group(0) for m in re.finditer(r"Overfull \\[hv]box[^\n]*", log))
    subprocess.run([latexmk, "-c", tex_path.name], cwd=tex_path.parent, capture_output=True, timeout=120)
    return BuildResult(tex_path, pdf, "ok", overfull)


def write_exam(spec: Spec, versions: int, out_dir, pdf=True) -> dict:
    """Exam versions with answer keys, and versions.csv mapping version to seeds."""
    if versions < 1:
        raise ValueError(f"--versions: expected a positive integer; got {versions}")
    out = Path(out_dir)
    rows, messages, overfull = [], [], []
    for v in range(1, versions + 1):
        label = f"version-{v}"
        instances = instances_for(spec, label)
        vdir = out / label
        figures = {}
        for k, inst in enumerate(instances, 1):
            data = _figure_pdf(inst)
            if data is not None:
                atomic_write(vdir / f"figure-{k}.pdf", data)
                figures[k] = f"figure-{k}.pdf"
            rows.append({"version": v, "problem": k, "id": spec.problems[k - 1].id, "type": inst.type, "seed": inst.seed})
        for name, key in (("exam", False), ("key", True)):
            tex = vdir / f"{name}.tex"
            atomic_write(tex, document_latex(spec, instances, figures, str(v), key))
            if pdf:
                built = build_pdf(tex)
                messages.append(built.message)
                overfull += [f"{label}/{name}: {o}" for o in built.overfull]
    buf = io.StringIO()
    w = csv.DictWriter(buf, fieldnames=["version", "problem", "id", "type", "seed"])
    w.writeheader()
    w.writerows(rows)
    atomic_write(out / "versions.csv", buf.getvalue())
    return {"out": out, "versions": versions, "pdf": pdf and all(m == "ok" for m in messages),
            "message": next((m for m in messages if m != "ok"), "ok"), "overfull": overfull}


# --- HTML keys with MathML -------------------------------------------------------------------

def mathml(tex: str) -> str:
    """LaTeX math (with or without $ delimiters) as MathML, made here (no network, no MathJax)."""
    from latex2mathml.converter import convert

    display = tex.startswith("$$")
    body = tex.strip("$").strip()
    body = body.replace(r"\,", " ").replace(r"\quad", r"\;\;")
    return convert(body, display="block" if display else "inline")


KEY_CSS = """body{font-family:Georgia,serif;max-width:60rem;margin:2rem auto;padding:0 1rem;line-height:1.5}
h1,h2,h3{font-family:Helvetica,Arial,sans-serif} table{border-collapse:collapse} td,th{border:1px solid #999;padding:2px 8px}
.answer{background:#f3f7ff;border-left:4px solid #1f77b4;padding:.5rem 1rem;margin:.5rem 0;overflow-x:auto}
.steps li{margin:.4rem 0} math[display=block]{overflow-x:auto;overflow-y:hidden} math{font-size:1.05em} figure{text-align:center} figure svg{max-width:32rem;height:auto}"""


def key_html(spec: Spec, student: str, instances) -> str:
    parts_html = []
    for k, (inst, p) in enumerate(zip(instances, spec.problems), 1):
        points = sum(x.points for x in inst.parts)
        blocks = [f"<h2>Problem {k}: {html.escape(p.title)} ({points:g} points)</h2>",
                  f"<p><small>type <code>{inst.type}</code>, seed {inst.seed}</small></p>", markdown_html(inst.statement, mathml)]
        svg = render_instance(inst, "svg")
        if svg is not None:
            text = svg.decode()
            blocks.append("<figure>" + text[text.index("<svg"):] + "</figure>")
        for part in inst.parts:
            blocks.append(f"<div class='answer'><b>{html.escape(part.name)}</b> ({part.points:g} pt): "
                          f"{markdown_html(part.prompt, mathml)[3:-4]}<br>{mathml('$' + part.name.split('_')[0] + ('_{' + part.name.split('_', 1)[1] + '}' if '_' in part.name else '') + ' = ' + answer_latex(part) + '$')}</div>")
        if inst.steps:
            items = "".join(f"<li>{html.escape(s.title)}: {mathml('$$' + s.latex + '$$')}</li>" for s in inst.steps)
            blocks.append(f"<h3>Worked solution</h3><ol class='steps'>{items}</ol>")
        parts_html.append("\n".join(blocks))
    return (f"<!doctype html><html lang='en'><head><meta charset='utf-8'><title>{html.escape(spec.title)}: key for "
            f"{html.escape(student)}</title><style>{KEY_CSS}</style></head><body><h1>{html.escape(spec.title)}</h1>"
            f"<p>Answer key for <b>{html.escape(student)}</b>. Twists and screws are [ω; v]; vectors are columns.</p>"
            + "\n".join(parts_html) + "</body></html>\n")


def key_markdown(spec: Spec, student: str, instances) -> str:
    from .problemset import instance_markdown

    return f"# {spec.title}: key for {student}\n\n" + "\n".join(instance_markdown(i, k, None) for k, i in enumerate(instances, 1))


def write_keys(spec: Spec, students, out_dir) -> dict:
    """One key per student (or variant) as HTML, Markdown and LaTeX, and an index page."""
    out = Path(out_dir)
    links = []
    for sid in students:
        instances = instances_for(spec, sid)
        atomic_write(out / f"{sid}.html", key_html(spec, sid, instances))
        atomic_write(out / f"{sid}.md", key_markdown(spec, sid, instances))
        atomic_write(out / f"{sid}.tex", document_latex(spec, instances, {}, sid, key=True))
        links.append(f"<li><a href='{html.escape(sid)}.html'>{html.escape(sid)}</a> "
                     f"(<a href='{html.escape(sid)}.md'>Markdown</a>, <a href='{html.escape(sid)}.tex'>LaTeX</a>)</li>")
    atomic_write(out / "index.html", f"<!doctype html><html><head><meta charset='utf-8'><title>{html.escape(spec.title)}: keys</title>"
                                     f"<style>{KEY_CSS}</style></head><body><h1>{html.escape(spec.title)}: answer keys</h1>"
                                     f"<ul>{''.join(links)}</ul></body></html>\n")
    return {"out": out, "keys": len(list(students))}
