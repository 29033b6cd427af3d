"""`kinegrade demo`: the layout it promises, byte-identical across runs (two demos at once, in two processes).

Not collected by the suite (about a minute of both cores, half the suite's budget): `.ci/run` runs it beside the
README walk-through, which runs the demo again, from a fresh install.
"""

import json
import subprocess
import sys

from kinegrade import problems


def test_demo_layout_and_determinism(tmp_path):
    runs = [subprocess.Popen([sys.executable, "-m", "kinegrade", "demo", str(tmp_path / d)], stdout=subprocess.DEVNULL,
                             stderr=subprocess.DEVNULL) for d in ("a", "b")]  # two demos at once, on two cores
    assert [p.wait(timeout=600) for p in runs] == [0, 0]
    base = tmp_path / "a" / "problems"
    assert (base / "problem-set.md").is_file() and (base / "all.json").is_file()
    instances = json.loads((base / "all.json").read_text())
    assert sorted(i["type"] for i in instances) == sorted(problems.types())
    md = (base / "problem-set.md").read_text()
    assert md.count("## Problem") == len(problems.types()) and "figures/" in md and "### Worked solution" in md
    for sub in ("prairielearn/infoCourse.json", "notebooks/students/ada.ipynb", "notebooks/key/key.json",
                "exam/version-2/key.pdf", "exam/versions.csv", "keys/index.html", "keys/sample-student.html",
                "handouts/sample-student.pdf", "handouts/sample-student.md", "notebooks/autograder.zip", "moodle/quiz.xml"):
        assert (tmp_path / "a" / sub).is_file(), sub
    files_a = sorted(p.relative_to(tmp_path / "a") for p in (tmp_path / "a").rglob("*") if p.is_file())
    files_b = sorted(p.relative_to(tmp_path / "b") for p in (tmp_path / "b").rglob("*") if p.is_file())
    assert files_a == files_b
    for rel in files_a:
        assert (tmp_path / "a" / rel).read_bytes() == (tmp_path / "b" / rel).read_bytes(), rel
