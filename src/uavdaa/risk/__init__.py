"""Collision probability (Lee, Shin & Tsourdos, section 3.1): eq. (3), the general 2-D case, eqs. (4), (6)."""

from uavdaa.risk.probability import (
    collision_probability,
    collision_probability_isotropic,
    miss_distance,
    protected_radius,
)

__all__ = [
    "collision_probability",
    "collision_probability_isotropic",
    "miss_distance",
    "protected_radius",
]
