"""Angle wrapping, W(.) of eq. (5)."""
from __future__ import annotations

import math

import numba
import numpy as np

TWO_PI = 2.0 * math.pi


def wrap_angle(angle):
    """Wrap angles to [-pi, pi), the paper's W(.) (eq. 5).

    Parameters
    ----------
    angle : float or array_like
        Angles in radians, any shape.

    Returns
    -------
    float or ndarray
        The same angles in [-pi, pi). NaN stays NaN.

    Examples
    --------
    >>> float(wrap_angle(3 * np.pi / 2))
    -1.5707963267948966
    >>> float(wrap_angle(np.pi))
    -3.141592653589793
    """
    a = np.asarray(angle, dtype=float)
    out = np.mod(a + np.pi, TWO_PI) - np.pi
    # np.mod can return exactly 2*pi - eps rounding to 2*pi; keep the half-open interval.
    out = np.where(out >= np.pi, out - TWO_PI, out)
    return out if out.ndim else float(out)


def angle_difference(a, b):
    """Signed smallest difference ``W(a - b)`` in [-pi, pi), broadcasting."""
    return wrap_angle(np.asarray(a, dtype=float) - np.asarray(b, dtype=float))


@numba.njit(cache=True)
def wrap_scalar(a):
    """Scalar W(.) for compiled code: the result lies in [-pi, pi)."""
    r = (a + math.pi) % TWO_PI
    if r < 0.0:
        r += TWO_PI
    r -= math.pi
    if r >= math.pi:
        r -= TWO_PI
    return r
