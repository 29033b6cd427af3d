"""Package data: the Jinja templates of every output, one folder per product.

- ``prairielearn/``: ``question.html.j2``, ``server.py.j2`` (a question's files);
- ``problemset/``: ``problem.md.j2`` (one problem of a Markdown problem set or key);
- ``exam/``: ``preamble.tex``, ``document.tex.j2`` (exams, LaTeX keys and handouts);
- ``keys/``: ``key.html.j2``, ``index.html.j2``, ``key.css`` (standalone HTML keys);
- ``notebooks/``: ``intro.md.j2``, ``ikin_api.py`` (the workbook's first cell, the IK helpers);
- ``gradebook/``: ``report.html.j2``, ``feedback.md.j2`` (class report and per-student feedback).
"""
