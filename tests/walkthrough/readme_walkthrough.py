"""The README's set-up, typed as written, in a fresh copy of the repository and fresh virtual environments.

Not part of the suite (pytest does not collect this file by name: it takes minutes, installing from
the package index); ``.ci/run`` runs it after the suite with
``python -m pytest -q tests/walkthrough/readme_walkthrough.py``.
"""

import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
SKIP = {".git", ".venv", "kinegrade-demo", "__pycache__", ".pytest_cache", ".hypothesis", "build", "dist"}


def setup_commands() -> list:
    """The two commands of the README's "Set-up on a fresh machine" section, as written there."""
    text = (ROOT / "README.md").read_text(encoding="utf-8")
    section = text.split("## Set-up on a fresh machine", 1)[1].split("\n## ", 1)[0]
    return [block.strip() for block in re.findall(r"```bash\n(.*?)```", section, re.S)]


def _fresh_copy(tmp_path) -> Path:
    """The repository's files (no venv, no demo output, no caches), as a clean clone would have them."""
    dest = tmp_path / "kinegrade"
    shutil.copytree(ROOT, dest, ignore=lambda d, names: [n for n in names if n in SKIP or n.endswith(".egg-info")])
    return dest


def _shell(command: str, cwd: Path, timeout: int):
    """``command`` in bash as a user would type it: this test's virtual environment is not on PATH."""
    venv_bin = str(Path(sys.prefix) / "bin")
    env = {k: v for k, v in os.environ.items() if k not in ("VIRTUAL_ENV", "PYTHONPATH", "PYTHONHOME")
           and not k.startswith(("PYTEST", "KINEGRADE"))}
    env["PATH"] = os.pathsep.join(p for p in os.environ.get("PATH", "").split(os.pathsep) if p != venv_bin)
    return subprocess.run(["bash", "-c", command], cwd=cwd, env=env, capture_output=True, text=True, timeout=timeout)


def test_the_readme_has_two_set_up_commands_that_start_with_a_venv():
    commands = setup_commands()
    assert len(commands) == 2
    for c in commands:
        assert c.startswith("python3 -m venv .venv && . .venv/bin/activate && ")
    assert commands[0].endswith("kinegrade demo")
    assert "pytest" in commands[1] and '".[test]"' in commands[1]


def test_command_one_installs_and_writes_the_demo_course_without_warnings(tmp_path):
    repo = _fresh_copy(tmp_path)
    r = _shell(setup_commands()[0], repo, timeout=1500)
    assert r.returncode == 0, r.stdout[-3000:] + r.stderr[-3000:]
    demo = repo / "kinegrade-demo"
    assert {"problems", "prairielearn", "notebooks", "moodle", "exam", "handouts", "keys"} <= {p.name for p in demo.iterdir()}
    assert list(demo.rglob("*.pdf")) and list(demo.rglob("*.ipynb")) and list(demo.rglob("info.json"))
    assert (demo / "notebooks" / "autograder.zip").is_file() and (demo / "moodle" / "quiz.xml").is_file()
    warnings = [line for line in (r.stdout + r.stderr).splitlines() if re.search(r"\b[A-Z][A-Za-z]*Warning: ", line)]
    assert not warnings, warnings


def test_command_two_installs_the_test_extras_and_runs_pytest(tmp_path):
    repo = _fresh_copy(tmp_path)
    command = setup_commands()[1]
    install, run = command.rsplit(" && ", 1)
    assert run == "python -m pytest -q"
    # The whole suite is what CI runs with this command; here the install as written, then a part of the suite
    # through the same interpreter, so this stays minutes, not a second suite.
    r = _shell(f"{install} && python -m pytest -q -p no:cacheprovider tests/test_se3.py tests/test_architecture.py",
               repo, timeout=1500)
    assert r.returncode == 0, r.stdout[-3000:] + r.stderr[-3000:]
    assert re.search(r"\d+ passed", r.stdout) and "failed" not in r.stdout
    assert (repo / ".venv" / "bin" / "kinegrade").exists()


if __name__ == "__main__":
    sys.exit(pytest.main([__file__, "-q"]))
