"""Printed and standalone documents: problem sets, exams, answer keys.

- :mod:`.problemset`: instructor problem sets (JSON instances, figures, Markdown with answers);
- :mod:`.exam`: exam versions from student views, with their LaTeX/PDF keys;
- :mod:`.keys`: per-student answer keys as HTML (MathML), Markdown and LaTeX;
- :mod:`.pdf`: LaTeX to PDF with latexmk.
"""
