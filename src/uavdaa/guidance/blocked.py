"""Blocked headings, eqs. (5)-(10): the set I of own headings that lose separation."""
from __future__ import annotations

import math

import numpy as np

from uavdaa.geometry.arcs import arcs_from_lengths as _to_public
from uavdaa.geometry.arcs import union_kernel
from uavdaa.guidance._kernel import intruder_band, intruder_band_window, miss_distance_scalar, polygon_band, vertical_window
from uavdaa.risk.probability import pc_isotropic_scalar as _pc_isotropic_scalar


def _check_point(name, p):
    a = np.asarray(p, dtype=float).reshape(-1)
    if a.shape != (2,) or not np.all(np.isfinite(a)):
        raise ValueError(f"{name}: expected two finite coordinates, got {p!r}")
    return a


def polygon_blocked_arc(position, vertices, R0=50.0):
    """Blocked arc of one polygon (eqs. 7-8) as ``(start, end)``, the whole circle, or None."""
    p = _check_point("position", position)
    v = np.asarray(vertices, dtype=float)
    s, L, _, _, _, _ = polygon_band(p[0], p[1], np.ascontiguousarray(v[:, 0]), np.ascontiguousarray(v[:, 1]), float(R0))
    return _to_public([s], [L])


def blocked_headings(position, speed, *, polygons=(), intruders=(), R0=50.0, sigma=0.0, heading=None):
    """The merged set I of own headings that lose separation (eq. 9).

    Parameters
    ----------
    position : (2,) array_like
        Own position (m).
    speed : float
        Own ground speed V (m/s), > 0.
    polygons : sequence of (n, 2) array_like
        Obstacles' vertices (m), either orientation. No recognition range is applied.
    intruders : sequence of (position, velocity)
        Each intruder's estimated position (m) and velocity (m/s).
    R0 : float
        Minimum separation (m).
    sigma : float
        Isotropic standard deviation sqrt(sigma_x sigma_y) of the relative position (m), for the
        collision probability (eq. 3) and the protected radius Rp (eq. 6).
    heading : float, optional
        Current own heading (rad), which sets the miss distance rho of eq. (4). When omitted,
        rho = 0, the largest P and so the most conservative Rp.

    Returns
    -------
    list of (start, end)
        Sorted counter-clockwise arcs in [-pi, pi); ``[(-pi, pi)]`` for the whole circle, ``[]``
        for none.

    Notes
    -----
    A heading is blocked when holding it brings the straight-line track within R0 of a polygon,
    or within Rp of an intruder flying straight at its velocity (a velocity obstacle with
    infinite look-ahead). Exact for convex polygons and any intruder; conservative for concave
    polygons. See ``docs/algorithm.md``.

    Examples
    --------
    A still intruder 100 m ahead blocks asin(R0 / 100) = pi / 6 either side of its bearing:

    >>> blocked_headings((0, 0), 10.0, intruders=[((100.0, 0.0), (0.0, 0.0))], R0=50.0)  # doctest: +NUMBER
    [(-0.523599, 0.523599)]
    >>> blocked_headings((0, 0), 10.0)
    []
    """
    p = _check_point("position", position)
    V = float(speed)
    if not (V > 0.0 and math.isfinite(V)):
        raise ValueError(f"speed: must be positive and finite, got {speed!r}")
    if not (R0 >= 0.0 and math.isfinite(R0)):
        raise ValueError(f"R0: must be non-negative and finite, got {R0!r}")
    if not (sigma >= 0.0 and math.isfinite(sigma)):
        raise ValueError(f"sigma: must be non-negative and finite, got {sigma!r}")
    starts, lengths = [], []
    tmp_s = np.empty(2)
    tmp_l = np.empty(2)
    for pos, vel in intruders:
        q = _check_point("intruder position", pos)
        v = _check_point("intruder velocity", vel)
        rx, ry = q - p
        if heading is None:
            rho = 0.0
        else:
            rho = miss_distance_scalar(rx, ry, v[0] - V * math.cos(heading), v[1] - V * math.sin(heading))
        P = _pc_isotropic_scalar(rho, float(sigma), float(R0))
        Rp = R0 + 3.0 * sigma * P
        k = intruder_band(rx, ry, v[0], v[1], V, Rp, tmp_s, tmp_l)
        starts.extend(tmp_s[:k])
        lengths.extend(tmp_l[:k])
    return _with_polygons(p, polygons, R0, starts, lengths)


def _with_polygons(p, polygons, R0, starts, lengths):
    """The union of the intruder arcs (``starts``, ``lengths``) and the polygons' blocked arcs seen from
    ``p``, as the public (start, length) arcs."""
    for j, poly in enumerate(polygons):
        vert = np.asarray(poly, dtype=float)
        if vert.ndim != 2 or vert.shape[1] != 2 or len(vert) < 3 or not np.all(np.isfinite(vert)):
            raise ValueError(f"polygons[{j}]: expected an (n >= 3, 2) array of finite vertices")
        s, L, _, _, _, _ = polygon_band(p[0], p[1], np.ascontiguousarray(vert[:, 0]), np.ascontiguousarray(vert[:, 1]), float(R0))
        starts.append(s)
        lengths.append(L)
    n = len(starts)
    own = np.zeros(n, dtype=np.int64)
    ms, ml, _, _ = union_kernel(np.array(starts, float), np.array(lengths, float), own, own, n)
    return _to_public(ms, ml)


def blocked_headings_3d(position, speed, *, altitude, vertical_speed=0.0, intruders=(), R0=50.0, h0=30.0,
                        lookahead=math.inf, polygons=()):
    """The headings that lose separation on the cylinder R0 x h0 within the look-ahead (the 3-D extension).

    A heading is blocked by an intruder when, holding it (and ``vertical_speed``), the horizontal
    distance is under R0 at some time at which the vertical distance is under h0, within
    [0, ``lookahead``] (the horizontal conflict interval meets the vertical one): DAIDALUS's
    horizontal direction bands for a well-clear volume of DTHR = R0, ZTHR = h0 and no time thresholds.
    No uncertainty (sigma 0); ``polygons`` block as in `blocked_headings` (no vertical limits here).

    Parameters
    ----------
    position : (2,) array_like
        Own position (m).
    speed : float
        Own ground speed (m/s), > 0.
    altitude, vertical_speed : float
        Own altitude (m) and vertical speed (m/s, up positive).
    intruders : sequence of (position, velocity, altitude, vertical_speed)
        Each intruder's horizontal position (m) and velocity (m/s), altitude (m) and vertical speed (m/s).
    R0, h0 : float
        Horizontal and vertical separation (m).
    lookahead : float
        Look-ahead time (s); inf for none.

    Returns
    -------
    list of (start, end)
        As `blocked_headings`.

    Examples
    --------
    An intruder 100 m ahead but 60 m above, level, blocks nothing with h0 = 30 m; co-altitude it
    blocks what the 2-D law blocks:

    >>> blocked_headings_3d((0, 0), 10.0, altitude=0.0, intruders=[((100.0, 0.0), (0.0, 0.0), 60.0, 0.0)], h0=30.0)
    []
    >>> blocked_headings_3d((0, 0), 10.0, altitude=0.0, intruders=[((100.0, 0.0), (0.0, 0.0), 0.0, 0.0)], h0=30.0)  # doctest: +NUMBER
    [(-0.523599, 0.523599)]
    """
    p = _check_point("position", position)
    V = float(speed)
    if not (V > 0.0 and math.isfinite(V)):
        raise ValueError(f"speed: must be positive and finite, got {speed!r}")
    for name, x in (("R0", R0), ("h0", h0)):
        if not (x >= 0.0 and math.isfinite(x)):
            raise ValueError(f"{name}: must be non-negative and finite, got {x!r}")
    if not lookahead > 0.0:
        raise ValueError(f"lookahead: must be positive, got {lookahead!r}")
    starts, lengths = [], []
    tmp_s = np.empty(4)
    tmp_l = np.empty(4)
    for pos, vel, z, w in intruders:
        q = _check_point("intruder position", pos)
        v = _check_point("intruder velocity", vel)
        rx, ry = q - p
        ta, tb = vertical_window(float(z) - float(altitude), float(w) - float(vertical_speed), float(h0), float(lookahead))
        k = intruder_band_window(rx, ry, v[0], v[1], V, float(R0), ta, tb, tmp_s, tmp_l)
        starts.extend(tmp_s[:k])
        lengths.extend(tmp_l[:k])
    return _with_polygons(p, polygons, R0, starts, lengths)


def in_conflict_3d(relative_position, relative_velocity, dz, dvz, R0, h0, lookahead=math.inf) -> bool:
    """Whether the straight relative tracks lose separation on the cylinder within the look-ahead.

    True when some t in [0, lookahead] has horizontal distance |r + v t| < R0 and vertical distance
    |dz + dvz t| < h0 (intruder minus own; m, m/s): DAIDALUS's conflict for DTHR = R0, ZTHR = h0, no
    time thresholds.

    Examples
    --------
    >>> in_conflict_3d((1000.0, 0.0), (-20.0, 0.0), 100.0, -2.0, 50.0, 30.0)  # dz = 0 at 50 s, the CPA
    True
    >>> in_conflict_3d((1000.0, 0.0), (-20.0, 0.0), 100.0, -2.0, 50.0, 30.0, lookahead=30.0)
    False
    """
    from uavdaa.guidance._kernel import _closest_between

    r = _check_point("relative_position", relative_position)
    v = _check_point("relative_velocity", relative_velocity)
    ta, tb = vertical_window(float(dz), float(dvz), float(h0), float(lookahead))
    if ta > tb:
        return False
    return bool(_closest_between(r[0], r[1], v[0], v[1], ta, tb) < R0)
