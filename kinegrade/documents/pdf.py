"""Building PDFs from LaTeX, reproducibly (fixed dates, no trailer id): latexmk for one document, one pdflatex run
each with their preamble compiled once for many (:func:`build_pdfs`)."""

from __future__ import annotations

import os
import re
import shutil
import subprocess
import tempfile
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from pathlib import Path


_ENV = {"SOURCE_DATE_EPOCH": "1700000000", "FORCE_SOURCE_DATE": "1"}


@dataclass(frozen=True)
class BuildResult:
    tex: Path
    pdf: Path | None
    message: str
    overfull: tuple = ()


def build_pdf(tex_path: Path) -> BuildResult:
    """latexmk → PDF next to the .tex; says why when it cannot."""
    latexmk = shutil.which("latexmk")
    if not latexmk:
        return BuildResult(tex_path, None, "latexmk is not installed: wrote the .tex only (install a TeX distribution, e.g. "
                                            "Debian's latexmk, texlive-latex-extra and lmodern, to get PDFs)")
    cmd = [latexmk, "-pdf", "-interaction=nonstopmode", "-halt-on-error", "-file-line-error", tex_path.name]
    # Reproducible PDFs: a fixed date for pdfTeX's timestamps (and no trailer ID, set in the preamble).
    env = dict(os.environ, **_ENV)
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


BEGIN = "\\begin{document}"


def _preamble(tex_path: Path) -> str:
    text = tex_path.read_text(encoding="utf-8")
    return text[:text.index(BEGIN)] if BEGIN in text else ""


def _format(preamble: str, where: Path) -> Path | None:
    """The preamble compiled once into a pdfTeX format (mylatexformat), or None where that cannot be done."""
    pdftex = shutil.which("pdftex")
    if not pdftex or not preamble:
        return None
    (where / "kgfmt.tex").write_text(preamble + BEGIN + "\n\\end{document}\n", encoding="utf-8")
    cmd = [pdftex, "-ini", "-interaction=nonstopmode", "-halt-on-error", "-jobname=kgfmt", "&pdflatex", "mylatexformat.ltx", "kgfmt.tex"]
    r = subprocess.run(cmd, cwd=where, capture_output=True, text=True, timeout=300, env=dict(os.environ, **_ENV))
    fmt = where / "kgfmt.fmt"
    return fmt.with_suffix("") if r.returncode == 0 and fmt.is_file() else None


def _build_with_format(tex_path: Path, fmt: Path) -> BuildResult:
    pdflatex = shutil.which("pdflatex")
    cmd = [pdflatex, f"-fmt={fmt}", "-interaction=nonstopmode", "-halt-on-error", "-file-line-error", tex_path.name]
    r = subprocess.run(cmd, cwd=tex_path.parent, capture_output=True, text=True, timeout=600, env=dict(os.environ, **_ENV))
    pdf, log_path = tex_path.with_suffix(".pdf"), tex_path.with_suffix(".log")
    log = log_path.read_text(errors="replace") if log_path.exists() else r.stdout
    if r.returncode != 0 or not pdf.exists():
        raise RuntimeError(f"LaTeX failed on {tex_path}:\n{log[-1500:]}")
    overfull = tuple(m.group(0) for m in re.finditer(r"Overfull \\[hv]box[^\n]*", log))
    for suffix in (".aux", ".log"):
        tex_path.with_suffix(suffix).unlink(missing_ok=True)
    return BuildResult(tex_path, pdf, "ok", overfull)


def build_pdfs(tex_paths, jobs: int | None = None, on_done=None) -> list:
    """:func:`build_pdf` for many documents, in order; the ones sharing a preamble share it compiled once.

    A class's handouts (or an exam's versions) have one preamble: it is compiled into a pdfTeX format once
    (mylatexformat), and each document is then one pdflatex run with it, about half the time of latexmk's
    (the documents have no cross-references, so one run is the whole build). Where no format can be made
    (no pdftex, no mylatexformat), each document is built by latexmk as before. ``on_done`` is called after
    each document.
    """
    tex_paths = [Path(t) for t in tex_paths]
    if not shutil.which("latexmk") and not shutil.which("pdflatex"):
        return [build_pdf(t) for t in tex_paths]
    groups = {}
    for t in tex_paths:
        groups.setdefault(_preamble(t), []).append(t)
    with tempfile.TemporaryDirectory(prefix="kinegrade-fmt-") as tmp:
        formats = {}
        for k, (preamble, members) in enumerate(groups.items()):
            where = Path(tmp, str(k))
            where.mkdir()
            formats[preamble] = _format(preamble, where) if len(members) > 1 and shutil.which("pdflatex") else None

        def one(t):
            fmt = formats[_preamble(t)]
            return _build_with_format(t, fmt) if fmt is not None else build_pdf(t)

        results = []
        with ThreadPoolExecutor(max_workers=jobs or min(4, os.cpu_count() or 1)) as pool:
            for result in pool.map(one, tex_paths):  # in order, on this thread (a progress bar is not thread-safe)
                results.append(result)
                if on_done is not None:
                    on_done()
        return results
