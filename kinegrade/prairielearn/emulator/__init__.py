"""PrairieLearn, emulated for the local tester (``kinegrade pl-test``), from its documented behaviour.

- :mod:`.mustache`: rendering ``question.html`` with the variant's data;
- :mod:`.elements`: ``pl-matrix-input``, ``pl-number-input``, ``pl-integer-input``, ``pl-multiple-choice``, one
  class each with ``prepare``/``parse``/``grade``/``test``;
- :mod:`.phases`: server.py's phases under PrairieLearn's data contract, and one submission;
- :mod:`.scenario`: the checks a variant goes through; :mod:`.workspace`: a workspace question's files;
- :mod:`.worker`: one question in its own process.

It is independent of kinegrade's grader on purpose (standard library and numpy only): it checks
questions against PrairieLearn's rules, not against kinegrade itself, so it works on questions not
written with kinegrade.
"""
