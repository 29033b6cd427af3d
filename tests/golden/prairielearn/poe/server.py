"""Home pose M of the tool frame: kinegrade problem type poe-home, exported by kinegrade 0.2.0.

Each variant is drawn from data["variant_seed"]; grading uses the kinegrade
grader in serverFilesCourse/kinegrade_pl (numpy and scipy only).
Regenerate with `kinegrade export prairielearn` rather than editing.
"""

from kinegrade_pl.prairielearn import runtime

RUNTIME = "<the runtime id>"  # the runtime this question was exported with
TYPE = "poe-home"
OPTIONS = {'joints': '', 'n': 3, 'robot': 'random'}
GRADING = {'points': 4.0, 'credit': {'missing-home': 0.25, 'transposed': 0.5, 'twist-order-swapped': 0.5}, 'tolerance': {}, 'parts': {}}  # the problem's points and the course's policy, applied as in every output
WORKSPACE = False  # a Jupyter workspace question: each variant's workbook and ikin_api.py
VARIABLES = False  # graded by the workbook's answer variables (external grader), not boxes


def generate(data):
    runtime.generate(data, TYPE, OPTIONS, GRADING, workspace=WORKSPACE, variables=VARIABLES)


def parse(data):
    runtime.parse(data, TYPE, OPTIONS, GRADING)


def grade(data):
    runtime.grade(data, TYPE, OPTIONS, GRADING)


def test(data):
    runtime.test(data, TYPE, OPTIONS, GRADING)


def file(data):
    return runtime.file(data, TYPE, OPTIONS, GRADING)
