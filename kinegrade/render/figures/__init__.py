"""The figure back ends: :mod:`.svg` (numpy only; the PrairieLearn runtime ships it) and :mod:`.mpl` (PNG and PDF).

Both paint a :class:`~kinegrade.problems.figures.scene.Scene` in its canvas pixels, so every output shows the
same picture. This package imports nothing at import time.
"""
