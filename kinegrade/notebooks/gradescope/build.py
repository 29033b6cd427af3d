"""Gradescope's notebook autograder, built: ``kinegrade notebooks gradescope SPEC --roster R.csv --out DIR``.

The command assigns the notebooks (``DIR/students``, ``solutions``, ``key``, as
``notebooks assign`` does) and writes ``DIR/autograder.zip`` in Gradescope's layout:

    setup.sh            installs Python ≥ 3.11, bubblewrap and the pinned requirements once, into a venv
    run_autograder      runs :func:`.runner.main` on the submission
    requirements.txt    kinegrade's dependencies, pinned to the versions that made the key
    vendor/kinegrade/   this kinegrade, as an installed package
    key/                key.json and ikin_api.py (the answer key: it never enters the student's sandbox)
    config.json         how Gradescope's users are matched to roster ids, limits, visibility

``setup.sh`` and ``run_autograder`` are files of ``templates/gradescope/``; the zip has fixed
dates, so the same inputs give the same bytes. What runs inside Gradescope is :mod:`.runner`.
"""

from __future__ import annotations

import importlib
import io
import json
import os
import re
import zipfile
from importlib import metadata
from importlib.resources import files
from pathlib import Path

from ..._layout import FLOORS
from ...files import atomic_write
from .matching import roster_problems

#: Gradescope user fields that may hold the roster id.
FIELDS = ("email", "sid", "id", "name")
VISIBILITY = ("visible", "hidden", "after_due_date", "after_published")
#: The shell files of the zip (templates/gradescope/), executable.
SCRIPTS = ("setup.sh", "run_autograder")


def vendored_files() -> dict:
    """This kinegrade's package files as an installed tree: ``vendor/kinegrade/...`` → bytes (no caches)."""
    import kinegrade

    out = {}

    def add(src: Path, dest: str, skip=()):
        for dirpath, dirnames, filenames in os.walk(src):
            rel_dir = Path(dirpath).relative_to(src)
            dirnames[:] = sorted(d for d in dirnames if d != "__pycache__" and not d.startswith(".")
                                 and not (rel_dir == Path(".") and d in skip))
            for name in sorted(filenames):
                if not name.endswith((".pyc", ".pyo")) and not name.startswith("."):
                    out[f"vendor/{dest}/{(rel_dir / name).as_posix()}"] = (Path(dirpath) / name).read_bytes()

    add(Path(kinegrade.__file__).resolve().parent, "kinegrade", skip=FLOORS)
    for floor in FLOORS:
        module = importlib.import_module(f"kinegrade.{floor}")
        add(Path(list(module.__path__)[0]).resolve(), f"kinegrade/{floor}")
    return out


def requirements() -> str:
    """kinegrade's own dependencies, pinned to the versions installed here (the ones that made the key)."""
    lines = []
    for req in metadata.requires("kinegrade") or []:
        if "extra ==" in req:
            continue
        name = re.split(r"[<>=!~;\[ ]", req, maxsplit=1)[0]
        lines.append(f"{name}=={metadata.version(name)}")
    return "\n".join(sorted(lines, key=str.lower)) + "\n"


def autograder_zip(key_dir, config: dict) -> bytes:
    """The bytes of ``autograder.zip`` for the key in ``key_dir`` (fixed dates: the same inputs give the same bytes)."""
    key_dir = Path(key_dir)
    scripts = {name: files("kinegrade.templates").joinpath("gradescope", name).read_bytes() for name in SCRIPTS}
    entries = {**scripts, "requirements.txt": requirements().encode(),
               "config.json": (json.dumps(config, indent=2, sort_keys=True) + "\n").encode(),
               "key/key.json": (key_dir / "key.json").read_bytes(), "key/ikin_api.py": (key_dir / "ikin_api.py").read_bytes(),
               **vendored_files()}
    buf = io.BytesIO()
    with zipfile.ZipFile(buf, "w", zipfile.ZIP_DEFLATED) as z:
        for name in sorted(entries):
            info = zipfile.ZipInfo(name, date_time=(2020, 1, 1, 0, 0, 0))
            info.external_attr = (0o755 if name in SCRIPTS else 0o644) << 16
            info.compress_type = zipfile.ZIP_DEFLATED
            z.writestr(info, entries[name])
    return buf.getvalue()


def gradescope_config(match: str = "email", allow_weak_sandbox: bool = False, timeout: float = 180.0,
                      cell_timeout: float = 30.0, visibility: str = "visible", allow_name_match: bool = False) -> dict:
    """The runner's settings, checked: which Gradescope user field is the roster id, limits, visibility.

    Matching on ``name`` is refused unless ``allow_name_match``: students edit their own names, so one could
    take another's roster row (and their workbook's key)."""
    if match not in FIELDS:
        raise ValueError(f"--match: expected one of {', '.join(FIELDS)} (a Gradescope user field); got {match!r}")
    if match == "name" and not allow_name_match:
        raise ValueError("--match: 'name' is a field students can edit, so one could be graded as another; match on "
                         "email, sid or id, or pass --allow-name-match if your roster ids really are names")
    if visibility not in VISIBILITY:
        raise ValueError(f"--visibility: expected one of {', '.join(VISIBILITY)}; got {visibility!r}")
    for name, value in (("timeout", timeout), ("cell-timeout", cell_timeout)):
        if not value > 0:
            raise ValueError(f"--{name}: expected a positive number of seconds; got {value}")
    return {"match": match, "allow_weak_sandbox": bool(allow_weak_sandbox), "timeout": float(timeout),
            "cell_timeout": float(cell_timeout), "visibility": visibility}


def write_autograder(key_dir, path, config: dict) -> Path:
    """``autograder.zip`` for the key in ``key_dir``, written to ``path`` (mode 0600: it holds the key)."""
    path = Path(path)
    atomic_write(path, autograder_zip(key_dir, config), mode=0o600)
    return path


def write_gradescope(spec, roster, out_dir, config: dict, execute_solutions=True, force=False, progress=False,
                     jobs: int = 1) -> dict:
    """Assign the notebooks under ``out_dir`` and write ``out_dir/autograder.zip``; returns the paths."""
    from ..assign import assign

    ids, rows = (list(roster), dict(roster)) if isinstance(roster, dict) else (list(roster), {})
    columns = sorted({c for row in rows.values() for c in row})
    problems = roster_problems(ids, rows, columns, config["match"])
    if problems:  # refused here, not as a 0 for every student on Gradescope
        raise ValueError(f"--match {config['match']}: this roster cannot be matched to Gradescope's users:\n  "
                         + "\n  ".join(problems))
    paths = assign(spec, roster, out_dir, execute_solutions=execute_solutions, force=force, progress=progress, jobs=jobs)
    paths["autograder"] = write_autograder(paths["key"], Path(out_dir) / "autograder.zip", config)
    return paths
