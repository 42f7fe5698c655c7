"""Constant-speed, heading-rate kinematics integrated exactly along the arc.

x' = V cos(phi), y' = V sin(phi), phi' = u with u constant over a step dt.
"""
from __future__ import annotations

import numpy as np


def arc_step(x, y, heading, speed, heading_rate, dt):
    """Advance states by one step of constant heading rate, exactly along the circular arc.

    Parameters
    ----------
    x, y, heading, speed, heading_rate : float or array_like
        Positions (m), headings (rad), ground speeds (m/s) and heading rates (rad/s); broadcast.
    dt : float
        Step (s).

    Returns
    -------
    x, y, heading : ndarray
        The new states (heading not wrapped).

    Notes
    -----
    The chord of an arc of turn angle d = u dt has length V dt sin(d/2)/(d/2) and points along
    phi + d/2, which stays exact as u -> 0 (np.sinc handles the limit).
    """
    half = 0.5 * np.asarray(heading_rate, dtype=float) * dt
    chord = np.asarray(speed, dtype=float) * dt * np.sinc(half / np.pi)
    mid = np.asarray(heading, dtype=float) + half
    return x + chord * np.cos(mid), y + chord * np.sin(mid), heading + 2.0 * half
