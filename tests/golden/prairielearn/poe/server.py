"""Home pose M of the tool frame: kinegrade problem type poe-home, exported by kinegrade 0.1.0.

Each variant is drawn from data["variant_seed"]; grading uses the kinegrade
grader in serverFilesCourse/kinegrade_pl (numpy and scipy only).
Regenerate with `kinegrade export prairielearn` rather than editing.
"""

from kinegrade_pl import pl

TYPE = "poe-home"
OPTIONS = {'joints': '', 'n': 3, 'robot': 'random'}


def generate(data):
    pl.generate(data, TYPE, OPTIONS)


def parse(data):
    pl.parse(data)


def grade(data):
    pl.grade(data)


def test(data):
    pl.test(data)


def file(data):
    return pl.file(data)
