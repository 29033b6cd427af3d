"""Every docstring example runs and prints what it says."""

import doctest
import importlib

import numpy as np
import pytest

MODULES = [f"kinegrade.reference.{m}" for m in ("se3", "poe", "ik", "dh", "analytic_ik", "velocity", "statics")]
MODULES += [f"kinegrade.grader.{m}" for m in ("parse", "compare", "grading", "analytics")] + ["kinegrade.grader"]
MODULES += [f"kinegrade.problems.{m}" for m in ("registry", "robots.model", "robots.exact", "robots.random", "robots.named",
                                                 "spec", "figures.scene", "steps", "text", "model", "instance", "tolerance",
                                                 "points", "plain", "mistakes", "closed_form_steps", "solution_sets")]
MODULES += ["kinegrade.problems", "kinegrade.solve", "kinegrade.grader.records", "kinegrade.notebooks.lms",
            "kinegrade.documents.exam", "kinegrade.parallel", "kinegrade.progress", "kinegrade.prairielearn.runtime", "kinegrade.prairielearn.workspace",
            "kinegrade.prairielearn.export"]
MODULES += [f"kinegrade.render.{m}" for m in ("html", "latex", "markdown", "answers", "sheet", "workbook", "plain", "figures.svg",
                                              "figures.mpl")]


@pytest.mark.parametrize("name", MODULES)
def test_docstring_examples(name):
    module = importlib.import_module(name)
    result = doctest.testmod(
        module, extraglobs={"np": np}, optionflags=doctest.NORMALIZE_WHITESPACE, verbose=False
    )
    assert result.attempted > 0, f"{name} has no examples"
    assert result.failed == 0
