"""Gradescope: :mod:`.build` writes ``autograder.zip``; :mod:`.runner` is what runs inside Gradescope's container."""

from .build import FIELDS, VISIBILITY, autograder_zip, gradescope_config, write_autograder, write_gradescope
from .matching import match_student, roster_index, roster_problems
from .runner import find_notebook, main, results_json, run

__all__ = ["FIELDS", "VISIBILITY", "autograder_zip", "gradescope_config", "write_autograder", "write_gradescope",
           "find_notebook", "main", "match_student", "roster_index", "roster_problems", "results_json", "run"]
