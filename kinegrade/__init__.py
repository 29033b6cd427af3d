"""kinegrade: randomized kinematics problems, a reference solver and a grader."""

__version__ = "0.1.0"
