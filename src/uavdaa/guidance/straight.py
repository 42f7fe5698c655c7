"""The law that avoids nothing: fly at the goal (the 'without DAA' reference of risk ratios)."""
from __future__ import annotations

import math

from uavdaa.geometry.angles import wrap_angle
from uavdaa.guidance.base import Command, OwnState, Perception, check_params


class Straight:
    """u = K W(theta_way - phi), ignoring everything; limited to ``turn_rate_limit`` if given."""

    name = "straight"

    def __init__(self, **params):
        self.params = check_params(type(self).__name__, params, dict(K=1.0, turn_rate_limit=None))

    @classmethod
    def from_parameters(cls, p, **overrides):
        kw = dict(K=p.K, turn_rate_limit=p.turn_rate_limit)
        kw.update(overrides)
        return cls(**kw)

    def command(self, own: OwnState, world: Perception, memory=None) -> Command:
        d = own.goal - own.position
        u = self.params["K"] * wrap_angle(math.atan2(d[1], d[0]) - own.heading)
        r = self.params["turn_rate_limit"]
        if r is not None:
            u = max(-r, min(r, u))
        return Command(heading_rate=float(u))
