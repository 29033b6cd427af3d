"""The one rendering layer: statements, math, answers, steps and shape help, for every writer.

- :mod:`.html`: the statement dialect as HTML, math left for MathJax (PrairieLearn) or made
  into MathML here (standalone keys, feedback);
- :mod:`.latex`: the dialect as LaTeX (exams, keys);
- :mod:`.markdown`: the dialect as Markdown for Jupyter and ``.md`` files;
- :mod:`.answers`: how an answer is written (typed PrairieLearn form, a numpy literal,
  LaTeX) and how its shape is described to a student.

Each writer walks :func:`kinegrade.problems.text.blocks` / :func:`~kinegrade.problems.text.spans`,
the dialect's one reader. This package imports nothing at import time, so the
PrairieLearn runtime can ship :mod:`.html` and :mod:`.answers` alone.
"""
