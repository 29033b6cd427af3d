"""Every docstring example in the reference solver runs and prints what it says."""

import doctest
import importlib

import numpy as np
import pytest

MODULES = ["se3", "poe", "ik", "dh", "analytic_ik", "velocity", "statics", "steps"]


@pytest.mark.parametrize("name", MODULES)
def test_docstring_examples(name):
    module = importlib.import_module(f"kinegrade.reference.{name}")
    result = doctest.testmod(
        module, extraglobs={"np": np}, optionflags=doctest.NORMALIZE_WHITESPACE, verbose=False
    )
    assert result.attempted > 0, f"{name} has no examples"
    assert result.failed == 0
