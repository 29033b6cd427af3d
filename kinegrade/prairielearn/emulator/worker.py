"""One question under test, in its own process: ``python -m kinegrade.prairielearn.emulator.worker COURSE QID VARIANTS SEED``.

Runs a question's ``server.py`` the way PrairieLearn does: ``serverFilesCourse`` on ``sys.path``, the
question folder as working directory, N variants through :func:`.scenario.check_variant`; prints one
JSON report line. Only the standard library and numpy are used, so questions not written with
kinegrade can be tested too.
"""

from __future__ import annotations

import importlib.util
import json
import os
import random
import sys
import traceback

from .phases import Failure
from .scenario import check_variant


def main(argv=None):
    course, qid, variants, seed0 = (argv or sys.argv[1:])[:4]
    variants, seed0 = int(variants), int(seed0)
    qdir = os.path.join(course, "questions", qid)
    report = {"qid": qid, "variants": 0, "checks": 0, "failures": []}
    try:
        sys.path.insert(0, os.path.join(os.path.abspath(course), "serverFilesCourse"))
        os.chdir(qdir)
        with open("question.html", encoding="utf-8") as fh:
            question_html = fh.read()
        server = None
        if os.path.exists("server.py"):
            spec = importlib.util.spec_from_file_location("server", os.path.abspath("server.py"))
            server = importlib.util.module_from_spec(spec)
            spec.loader.exec_module(server)
        if server is None:
            raise Failure("no server.py (only questions with a server.py are exercised)")
        try:
            with open("info.json", encoding="utf-8") as fh:
                info = json.load(fh)
            options = info.get("workspaceOptions")
            external = info.get("externalGradingOptions") if info.get("gradingMethod") == "External" else None
        except (OSError, ValueError, TypeError, AttributeError):
            options = external = None
        workspace = (os.path.abspath(course), os.path.abspath("."), options if isinstance(options, dict) else None)
        rng = random.Random(seed0)
        for _ in range(variants):
            seed = rng.randrange(2 ** 32)
            try:
                check_variant(server, question_html, seed, report, workspace, external)
            except Failure as exc:
                report["failures"].append(f"variant {seed}: {exc}")
            except Exception:
                report["failures"].append(f"variant {seed}: exception\n" + traceback.format_exc(limit=4))
            report["variants"] += 1
            if len(report["failures"]) >= 3:
                break
    except Failure as exc:
        report["failures"].append(str(exc))
    except Exception:
        report["failures"].append("could not load the question:\n" + traceback.format_exc(limit=4))
    sys.stdout.write(json.dumps(report) + "\n")
    return 0


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
