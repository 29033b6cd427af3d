"""Gradescope: :mod:`.build` writes ``autograder.zip``; :mod:`.runner` is what runs inside Gradescope's container."""

from .build import FIELDS, VISIBILITY, autograder_zip, gradescope_config, write_autograder, write_gradescope
from .runner import find_notebook, main, match_student, results_json, run

__all__ = ["FIELDS", "VISIBILITY", "autograder_zip", "gradescope_config", "write_autograder", "write_gradescope",
           "find_notebook", "main", "match_student", "results_json", "run"]
