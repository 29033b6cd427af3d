"""A folder laid out as Gradescope lays one out for a submission, and run_autograder run on it."""

import json
import os
import subprocess
import sys
import zipfile


def layout(base, paths, name, notebook_bytes, users, filename="hw.ipynb"):
    """A folder as Gradescope lays it out: source/ (the unzipped autograder), submission/, metadata, results/."""
    root = base / name
    (root / "source").mkdir(parents=True)
    with zipfile.ZipFile(paths["autograder"]) as z:
        for info in z.infolist():
            target = root / "source" / info.filename
            target.parent.mkdir(parents=True, exist_ok=True)
            target.write_bytes(z.read(info))
            os.chmod(target, (info.external_attr >> 16) & 0o777)
    (root / "submission").mkdir()
    if notebook_bytes is not None:
        (root / "submission" / filename).write_bytes(notebook_bytes)
    (root / "results").mkdir()
    (root / "submission_metadata.json").write_text(json.dumps({"id": 1, "users": users}))
    return root


def run(root):
    env = {"PATH": os.environ.get("PATH", "/usr/bin:/bin"), "KINEGRADE_GRADESCOPE_ROOT": str(root),
           "KINEGRADE_PYTHON": sys.executable}
    r = subprocess.run(["bash", str(root / "source" / "run_autograder")], capture_output=True, text=True, env=env,
                       timeout=300)
    path = root / "results" / "results.json"
    return r, (json.loads(path.read_text()) if path.exists() else None)
