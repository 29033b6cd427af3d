"""The catalogue: one module per topic, each registering its problem types.

``CATALOGUE`` is the explicit, ordered list of topic modules. Importing this package
registers every type, topic by topic in that order (the order of ``kinegrade list``).
"""

from . import screws, poe, jacobians, dh, velocity, statics, ik  # noqa: I001  (registration order)

CATALOGUE = (screws, poe, jacobians, dh, velocity, statics, ik)
