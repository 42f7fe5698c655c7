"""Planar geometry on SI floats: angle wrapping, arcs on the circle, polygons.

Pure NumPy / Numba, no I/O.
"""
from uavdaa.geometry.angles import wrap_angle, angle_difference
from uavdaa.geometry.arcs import arc_union, arc_component, arc_contains, arcs_total_length
from uavdaa.geometry.polygon import (
    point_in_polygon,
    polygon_distance,
    signed_distance,
    polygon_is_simple,
    polygon_radius,
    polygon_centroid,
)

__all__ = [
    "wrap_angle",
    "angle_difference",
    "arc_union",
    "arc_component",
    "arc_contains",
    "arcs_total_length",
    "point_in_polygon",
    "polygon_distance",
    "signed_distance",
    "polygon_is_simple",
    "polygon_radius",
    "polygon_centroid",
]
