"""Constant-speed, heading-rate kinematics integrated exactly along the arc.

x' = V cos(phi), y' = V sin(phi), phi' = u with u constant over a step dt. This is maths (no I/O):
the guidance laws (PSO's rollouts) and both simulation engines use it.
"""
from __future__ import annotations

import math

import numba
import numpy as np

from uavdaa.geometry.angles import wrap_scalar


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


@numba.njit(cache=True)
def arc_step_kernel(x, y, heading, speed, heading_rate, dt):
    """Scalar `arc_step` for compiled loops, with np.sinc's arithmetic; returns (x, y, heading wrapped).

    The one step of both engines (the readable loop calls it through `arc_step_inplace`, the fleet
    stepper directly), so they move vehicles with the same floating-point operations.
    """
    half = 0.5 * heading_rate * dt
    xx = np.pi * (half / np.pi)
    sinc = 1.0 if xx == 0.0 else math.sin(xx) / xx
    chord = speed * dt * sinc
    mid = heading + half
    return x + chord * math.cos(mid), y + chord * math.sin(mid), wrap_scalar(heading + 2.0 * half)


@numba.njit(cache=True)
def arc_step_inplace(pos, heading, speed, vel, heading_rate, moving, dt):
    """Advance the vehicles flagged in ``moving`` by one step, in place (positions, headings, velocities)."""
    for i in range(pos.shape[0]):
        if not moving[i]:
            continue
        nx, ny, h = arc_step_kernel(pos[i, 0], pos[i, 1], heading[i], speed[i], heading_rate[i], dt)
        pos[i, 0] = nx
        pos[i, 1] = ny
        heading[i] = h
        vel[i, 0] = speed[i] * math.cos(h)
        vel[i, 1] = speed[i] * math.sin(h)


# ---------------------------------------------------------------- the vertical (3-D scenarios)
def bounded_vertical_speed(command, climb_rate, descent_rate):
    """A vertical-speed command (m/s, up positive) limited to [-descent_rate, climb_rate].

    Parameters
    ----------
    command, climb_rate, descent_rate : float or array_like
        The commanded vertical speed and the vehicle's limits (m/s, limits >= 0); broadcast.

    Returns
    -------
    ndarray
        The vertical speed flown (m/s).
    """
    return np.minimum(np.maximum(np.asarray(command, dtype=float), -np.asarray(descent_rate, dtype=float)),
                      np.asarray(climb_rate, dtype=float))


def vertical_step(z, command, climb_rate, descent_rate, dt):
    """Advance altitudes by one step of constant, bounded vertical speed.

    z' = w with w = `bounded_vertical_speed` (command) held over the step (no vertical acceleration
    limit), so z(t + dt) = z + w dt exactly.

    Parameters
    ----------
    z : float or array_like
        Altitudes (m).
    command : float or array_like
        Commanded vertical speeds (m/s).
    climb_rate, descent_rate : float or array_like
        Limits (m/s, >= 0).
    dt : float
        Step (s).

    Returns
    -------
    z, w : ndarray
        The new altitudes (m) and the vertical speeds flown (m/s).
    """
    w = bounded_vertical_speed(command, climb_rate, descent_rate)
    return np.asarray(z, dtype=float) + w * dt, w


def altitude_capture_rate(z, z_target, gain, climb_rate, descent_rate, dt):
    """Vertical speed (m/s) that flies to ``z_target``: gain (1/s) times the altitude error, bounded
    by the limits and by |error| / dt (one step never overshoots the target)."""
    e = np.asarray(z_target, dtype=float) - np.asarray(z, dtype=float)
    rate = np.sign(e) * np.minimum(gain * np.abs(e), np.abs(e) / dt)
    return bounded_vertical_speed(rate, climb_rate, descent_rate)
