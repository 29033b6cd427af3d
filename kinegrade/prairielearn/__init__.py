"""PrairieLearn: the exporter, the runtime exported questions run, and the local question tester.

- :mod:`.export`: ``kinegrade export prairielearn`` (questions, and the runtime as an explicit manifest);
- :mod:`.runtime`: ``server.py``'s phases (shipped to the course as ``kinegrade_pl.prairielearn.runtime``);
- :mod:`.tester` and :mod:`.worker`: ``kinegrade pl-test``, which runs questions as PrairieLearn does.

This file imports nothing, so the runtime can ship it as it is.
"""
