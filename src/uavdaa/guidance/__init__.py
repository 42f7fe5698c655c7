"""Guidance laws: DGC (the paper) and baselines, behind one protocol."""
from uavdaa.guidance.base import Command, GuidanceLaw, OwnState, Perception, PolygonSet
from uavdaa.guidance.blocked import blocked_headings, polygon_blocked_arc
from uavdaa.guidance.dgc import DGC, DGCRecord

__all__ = [
    "Command",
    "GuidanceLaw",
    "OwnState",
    "Perception",
    "PolygonSet",
    "blocked_headings",
    "polygon_blocked_arc",
    "DGC",
    "DGCRecord",
]
