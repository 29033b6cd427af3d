"""Jupyter assignments and the sandboxed notebook autograder.

A pipeline of single-purpose steps: :mod:`.assign` (workbooks, solutions, the private key),
:mod:`.run` (one notebook in one sandboxed kernel, :mod:`.sandbox`), :mod:`.answers`
(decoding what came back), :mod:`.batch` (the class, in parallel, resumable) and
:mod:`.gradebook` (grades.csv, feedback, the class report).
"""
