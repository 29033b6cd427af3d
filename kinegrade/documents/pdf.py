"""Building PDFs from LaTeX with latexmk, reproducibly (fixed dates, no trailer id)."""

from __future__ import annotations

import os
import re
import shutil
import subprocess
from dataclasses import dataclass
from pathlib import Path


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
