"""Home pose M of the tool frame: kinegrade problem type poe-home, exported by kinegrade 0.2.0.

Each variant is drawn from data["variant_seed"]; grading uses the kinegrade
grader in serverFilesCourse/kinegrade_pl (numpy and scipy only).
Regenerate with `kinegrade export prairielearn` rather than editing.
"""

from kinegrade_pl.prairielearn import runtime

RUNTIME = "<the runtime id>"  # the runtime this question was exported with
TYPE = "poe-home"
OPTIONS = {'joints': '', 'n': 3, 'robot': 'random'}
POINTS = 4.0  # the problem's points, shared among its parts as in every output (each element's weight)
WORKSPACE = False  # a Jupyter workspace question: each variant's workbook and ikin_api.py


def generate(data):
    runtime.generate(data, TYPE, OPTIONS, POINTS, workspace=WORKSPACE)


def parse(data):
    runtime.parse(data, TYPE, OPTIONS, POINTS)


def grade(data):
    runtime.grade(data, TYPE, OPTIONS, POINTS)


def test(data):
    runtime.test(data, TYPE, OPTIONS, POINTS)


def file(data):
    return runtime.file(data, TYPE, OPTIONS, POINTS)
