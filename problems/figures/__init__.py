"""What each problem's figure shows: :mod:`.scene` (the picture in canvas pixels, labels placed).

The back ends that paint a scene (SVG, PNG, PDF) are in ``kinegrade.render.figures``.
"""

from .scene import Arrow, Label, Line, Marker, Scene, geometry, scene

__all__ = ["Scene", "Line", "Arrow", "Marker", "Label", "scene", "geometry"]
