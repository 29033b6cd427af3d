"""kinegrade.problems: problem generators built on :mod:`kinegrade.reference`."""
