"""How the source tree maps onto the installed package, named once.

The design card keeps ``reference/``, ``problems/``, ``grader/`` and ``templates/`` at the top of a
checkout, beside ``kinegrade/``; installed, they are ``kinegrade.reference``, ``kinegrade.problems``,
``kinegrade.grader`` and ``kinegrade.templates``. ``pyproject.toml``'s ``package-dir`` says the
same (a test checks that the two agree), and the Gradescope vendoring and the import tests read it here.
"""

#: The folders that sit beside ``kinegrade/`` in a checkout, in floor order (templates are package data).
FLOORS = ("reference", "problems", "grader", "templates")
