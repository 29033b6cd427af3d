"""kinegrade: randomized kinematics problems, a reference solver and a grader.

The package is one tree when installed (``kinegrade.reference``, ``kinegrade.problems``,
``kinegrade.grader``, ``kinegrade.templates``) and four folders side by side in a source
checkout (``reference/``, ``problems/``, ``grader/``, ``templates/`` next to ``kinegrade/``).
In a checkout the repository root is added to this package's search path, so
``import kinegrade.reference`` from the repository root finds ``reference/`` exactly as an
installed copy finds ``kinegrade/reference/``.
"""

from pathlib import Path as _Path

__version__ = "0.2.0"

from ._layout import FLOORS as _FLOORS

_here = _Path(__file__).resolve().parent
if not (_here / _FLOORS[0]).is_dir() and (_here.parent / "pyproject.toml").is_file() \
        and all((_here.parent / floor / "__init__.py").is_file() for floor in _FLOORS):
    __path__.append(str(_here.parent))  # noqa: F821  (a package's __path__)
