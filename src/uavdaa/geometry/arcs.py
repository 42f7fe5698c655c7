"""Arcs on the circle of headings.

An arc is the counter-clockwise set of angles from ``start`` to ``end``. Internally arcs are
``(start, length)`` pairs with ``start`` in [-pi, pi) and ``0 < length <= 2 pi``; the public form
is a sorted list of ``(start, end)`` tuples with both ends in [-pi, pi), an arc that passes
through pi having ``end < start``, the whole circle as ``[(-pi, pi)]`` and nothing as ``[]``.

The union (eq. 9) merges arcs that overlap or touch, wrap-around included. The compiled kernel
`union_kernel` is what the guidance law calls; the functions without a leading underscore are its
documented Python face.
"""
from __future__ import annotations

import math

import numba
import numpy as np

from uavdaa.geometry.angles import TWO_PI, wrap_scalar

FULL = TWO_PI


@numba.njit(cache=True)
def union_kernel(starts, lengths, owners_lo, owners_hi, n):
    """Merge ``n`` arcs given as (start, length); return merged (start, length, owner_lo, owner_hi).

    ``owners_lo[i]`` / ``owners_hi[i]`` name the object whose band defines the clockwise (right) and
    counter-clockwise (left) end of arc i; the merged arcs carry the owners of their own ends.
    A merged arc of length >= 2 pi is the whole circle (start -pi, length 2 pi, owners -1).
    """
    # the eight work arrays are slices of two allocations (one per dtype)
    w = 2 * n + 1
    fb = np.empty(2 * w + 4 * n)
    ib = np.empty(2 * w + 4 * n, dtype=np.int64)
    out_s = fb[:w]
    out_l = fb[w:2 * w]
    out_olo = ib[:w]
    out_ohi = ib[w:2 * w]
    if n == 0:
        return out_s[:0], out_l[:0], out_olo[:0], out_ohi[:0]
    # Split every arc into linear pieces on [-pi, pi).
    m = 0
    ps = fb[2 * w:2 * w + 2 * n]
    pe = fb[2 * w + 2 * n:]
    plo = ib[2 * w:2 * w + 2 * n]
    phi = ib[2 * w + 2 * n:]
    for i in range(n):
        L = lengths[i]
        if not (L > 0.0):
            continue
        if L >= TWO_PI:
            out_s[0] = -math.pi
            out_l[0] = TWO_PI
            out_olo[0] = -1
            out_ohi[0] = -1
            return out_s[:1], out_l[:1], out_olo[:1], out_ohi[:1]
        s = wrap_scalar(starts[i])
        e = s + L
        if e <= math.pi:
            ps[m] = s
            pe[m] = e
            plo[m] = owners_lo[i]
            phi[m] = owners_hi[i]
            m += 1
        else:
            ps[m] = s
            pe[m] = math.pi
            plo[m] = owners_lo[i]
            phi[m] = -2  # continues past pi
            m += 1
            ps[m] = -math.pi
            pe[m] = e - TWO_PI
            plo[m] = -2
            phi[m] = owners_hi[i]
            m += 1
    if m == 0:
        return out_s[:0], out_l[:0], out_olo[:0], out_ohi[:0]
    order = np.argsort(ps[:m])
    # Sweep the sorted pieces.
    k = 0
    cs = ps[order[0]]
    ce = pe[order[0]]
    clo = plo[order[0]]
    chi = phi[order[0]]
    for jj in range(1, m):
        j = order[jj]
        if ps[j] <= ce + 1e-12:  # touching arcs merge (tolerant of wrap round-off)
            if pe[j] > ce:
                ce = pe[j]
                chi = phi[j]
        else:
            out_s[k] = cs
            out_l[k] = ce - cs
            out_olo[k] = clo
            out_ohi[k] = chi
            k += 1
            cs = ps[j]
            ce = pe[j]
            clo = plo[j]
            chi = phi[j]
    out_s[k] = cs
    out_l[k] = ce - cs
    out_olo[k] = clo
    out_ohi[k] = chi
    k += 1
    # Join the piece ending at pi with the piece starting at -pi (wrap-around).
    if k >= 2 and out_s[0] <= -math.pi + 1e-12 and out_s[k - 1] + out_l[k - 1] >= math.pi - 1e-12:
        last = k - 1
        out_s[last] = out_s[last]
        out_l[last] = out_l[last] + out_l[0]
        out_ohi[last] = out_ohi[0]
        for i in range(k - 1):
            out_s[i] = out_s[i + 1]
            out_l[i] = out_l[i + 1]
            out_olo[i] = out_olo[i + 1]
            out_ohi[i] = out_ohi[i + 1]
        k -= 1
    if k == 1 and out_l[0] >= TWO_PI - 1e-15:
        out_s[0] = -math.pi
        out_l[0] = TWO_PI
        out_olo[0] = -1
        out_ohi[0] = -1
    elif k == 1 and out_s[0] <= -math.pi and out_l[0] >= TWO_PI:
        out_olo[0] = -1
        out_ohi[0] = -1
    return out_s[:k], out_l[:k], out_olo[:k], out_ohi[:k]


@numba.njit(cache=True)
def contains_kernel(start, length, angle):
    """True when ``angle`` lies on the closed arc (start, length)."""
    if length >= TWO_PI:
        return True
    d = (angle - start) % TWO_PI
    if d < 0.0:
        d += TWO_PI
    return d <= length


@numba.njit(cache=True)
def find_component(starts, lengths, angle):
    """Index of the merged arc that contains ``angle``, or -1."""
    for i in range(starts.shape[0]):
        if contains_kernel(starts[i], lengths[i], angle):
            return i
    return -1


def _to_internal(arcs):
    starts, lengths = [], []
    for a in arcs:
        s, e = float(a[0]), float(a[1])
        if not (np.isfinite(s) and np.isfinite(e)):
            raise ValueError(f"arcs: non-finite arc end in {a!r}")
        if e - s >= TWO_PI:
            L = TWO_PI
        else:
            L = (e - s) % TWO_PI
            if L == 0.0 and e != s:
                L = TWO_PI
        starts.append(s)
        lengths.append(L)
    return np.array(starts, float), np.array(lengths, float)


def arcs_from_lengths(starts, lengths):
    """Arcs given as start angles and counter-clockwise lengths, as the API's ``(start, end)`` pairs.

    The form the compiled kernels (`union_kernel` and the guidance kernels) work in, turned into
    what `arc_union` returns.

    Parameters
    ----------
    starts, lengths : sequence of float
        Radians; an arc runs counter-clockwise from ``starts[i]`` over ``lengths[i]`` (>= 0).

    Returns
    -------
    list of (start, end)
        Sorted by start, ends wrapped to [-pi, pi); ``[(-pi, pi)]`` when any length is 2 pi or more.

    Examples
    --------
    >>> arcs_from_lengths([3.0, 0.0], [1.0, 0.5])
    [(0.0, 0.5), (3.0, -2.2831853071795862)]
    >>> arcs_from_lengths([], [])
    []
    """
    out = []
    for s, L in zip(starts, lengths):
        if L >= TWO_PI:
            return [(-math.pi, math.pi)]
        out.append((float(wrap_scalar(s)), float(wrap_scalar(s + L))))
    out.sort()
    return out


def arc_union(arcs):
    """Union of counter-clockwise arcs on the circle (eq. 9).

    Parameters
    ----------
    arcs : iterable of (start, end)
        Radians; an arc runs counter-clockwise from ``start`` to ``end`` (any real values; a span of
        2 pi or more is the whole circle, ``start == end`` is empty).

    Returns
    -------
    list of (start, end)
        Disjoint arcs sorted by start, ends in [-pi, pi); ``[(-pi, pi)]`` for the whole circle.

    Examples
    --------
    >>> arc_union([(3.0, -3.0), (-3.1, -2.0)])
    [(3.0, -2.0)]
    >>> arc_union([])
    []
    """
    s, L = _to_internal(arcs)
    n = len(s)
    own = np.full(n, -1, dtype=np.int64)
    ms, ml, _, _ = union_kernel(s, L, own, own, n)
    return arcs_from_lengths(ms, ml)


def arc_contains(arc, angle) -> bool:
    """True when ``angle`` lies on the closed counter-clockwise arc ``(start, end)``."""
    s, L = _to_internal([arc])
    return bool(contains_kernel(s[0], L[0], float(angle)))


def arc_component(arcs, angle):
    """The arc of ``arc_union(arcs)`` that contains ``angle``, or None."""
    merged = arc_union(arcs)
    for a in merged:
        if arc_contains(a, angle):
            return a
    return None


def arcs_total_length(arcs) -> float:
    """Total angular length of the union of ``arcs`` (radians, in [0, 2 pi])."""
    s, L = _to_internal(arc_union(arcs))
    return float(min(TWO_PI, L.sum()))
