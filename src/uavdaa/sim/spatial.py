"""Neighbour search for fleets: who is within range of whom, without looking at every pair.

A uniform grid of square cells as wide as the search radius, hashed so that only occupied cells
cost memory: every point within ``radius`` of a query lies in the query's cell or one of its eight
neighbours. Building the grid sorts the points by cell (O(N log N)); a query visits nine cells.
For fleets of bounded density a whole neighbour search therefore costs O(N log N), against the
O(N^2) of testing every pair.

The compiled kernels (``grid_*``) serve `uavdaa.sim.fleet`; `neighbours` and `min_pair_distance`
are their Python face, with a `scipy.spatial.cKDTree` and a brute-force method to check against.

Neighbour lists are CSR arrays: the neighbours of query ``i`` are
``indices[indptr[i]:indptr[i + 1]]``, in increasing index order.
"""
from __future__ import annotations

import math

import numba
import numpy as np

_OFF = np.int64(1 << 30)
_MUL = np.int64(1 << 31)


@numba.njit(cache=True)
def _cell(v, h):
    return np.int64(math.floor(v / h))


@numba.njit(cache=True)
def _key(cx, cy):
    return (cx + _OFF) * _MUL + (cy + _OFF)


@numba.njit(cache=True)
def grid_build(x, y, mask, h):
    """Hash the points with ``mask`` into cells of width ``h``.

    Returns ``(cell_keys, cell_start, members)``: the sorted keys of the occupied cells, where each
    cell's members start in ``members`` (length cells + 1), and the point indices sorted by cell.
    """
    n = x.shape[0]
    m = 0
    for i in range(n):
        if mask[i]:
            m += 1
    keys = np.empty(m, dtype=np.int64)
    pts = np.empty(m, dtype=np.int64)
    q = 0
    for i in range(n):
        if mask[i]:
            keys[q] = _key(_cell(x[i], h), _cell(y[i], h))
            pts[q] = i
            q += 1
    order = np.argsort(keys, kind="mergesort")
    skeys = keys[order]
    members = pts[order]
    ncell = 0
    for q in range(m):
        if q == 0 or skeys[q] != skeys[q - 1]:
            ncell += 1
    cell_keys = np.empty(ncell, dtype=np.int64)
    cell_start = np.empty(ncell + 1, dtype=np.int64)
    c = 0
    for q in range(m):
        if q == 0 or skeys[q] != skeys[q - 1]:
            cell_keys[c] = skeys[q]
            cell_start[c] = q
            c += 1
    cell_start[ncell] = m
    return cell_keys, cell_start, members


@numba.njit(cache=True)
def _scan_to(cell_keys, c, key):
    """From index ``c`` on, the first index of the sorted ``cell_keys`` whose key is at least ``key``."""
    n = cell_keys.shape[0]
    while c < n and cell_keys[c] < key:
        c += 1
    return c


@numba.njit(cache=True)
def grid_neighbours(qx, qy, qmask, x, y, mask, radius, exclude_same):
    """CSR lists of the points (x, y)[mask] within ``radius`` (inclusive) of each query with qmask.

    The distance is ``hypot(x[j] - qx[i], y[j] - qy[i])``, the same floating-point expression as
    the guidance kernel's range, so a test against it agrees bit for bit. ``exclude_same`` drops
    j == i (queries and points indexed alike). Rows are sorted by index. Returns (indptr, indices).
    """
    nq = qx.shape[0]
    cell_keys, cell_start, members = grid_build(x, y, mask, radius)
    indptr = np.zeros(nq + 1, dtype=np.int64)
    cap = max(16, 8 * nq)
    buf = np.empty(cap, dtype=np.int64)
    m = 0
    for i in range(nq):
        indptr[i] = m
        if not qmask[i]:
            continue
        px = qx[i]
        py = qy[i]
        cx = _cell(px, radius)
        cy = _cell(py, radius)
        for dx in range(-1, 2):
            c = np.searchsorted(cell_keys, _key(cx + dx, cy - 1))  # a column's three cells have consecutive keys
            for dy in range(-1, 2):
                key = _key(cx + dx, cy + dy)
                c = _scan_to(cell_keys, c, key)
                if c >= cell_keys.shape[0] or cell_keys[c] != key:
                    continue
                for q in range(cell_start[c], cell_start[c + 1]):
                    j = members[q]
                    if exclude_same and j == i:
                        continue
                    if math.hypot(x[j] - px, y[j] - py) <= radius:
                        if m == cap:
                            cap *= 2
                            nb = np.empty(cap, dtype=np.int64)
                            nb[:m] = buf[:m]
                            buf = nb
                        buf[m] = j
                        m += 1
        s = indptr[i]
        for q in range(s + 1, m):  # sort the row in place (insertion sort: rows are short, indices distinct)
            v = buf[q]
            r = q
            while r > s and buf[r - 1] > v:
                buf[r] = buf[r - 1]
                r -= 1
            buf[r] = v
    indptr[nq] = m
    return indptr, buf[:m].copy()


@numba.njit(cache=True)
def grid_min_pair(x, y, mask, h):
    """Smallest distance between two masked points if it is at most ``h``, else inf."""
    cell_keys, cell_start, members = grid_build(x, y, mask, h)
    best = np.inf
    n = x.shape[0]
    for i in range(n):
        if not mask[i]:
            continue
        px = x[i]
        py = y[i]
        cx = _cell(px, h)
        cy = _cell(py, h)
        for dx in range(-1, 2):
            c = np.searchsorted(cell_keys, _key(cx + dx, cy - 1))  # a column's three cells have consecutive keys
            for dy in range(-1, 2):
                key = _key(cx + dx, cy + dy)
                c = _scan_to(cell_keys, c, key)
                if c >= cell_keys.shape[0] or cell_keys[c] != key:
                    continue
                for q in range(cell_start[c], cell_start[c + 1]):
                    j = members[q]
                    if j <= i:
                        continue
                    d = math.hypot(px - x[j], py - y[j])
                    best = min(best, d)
    if best > h:
        return np.inf
    return best


@numba.njit(cache=True)
def grid_min_pair_below(x, y, mask, h, upper):
    """Smallest pair distance, searched with cells of width h, 2h, 4h, ... up to ``upper``.

    Exact whenever the answer is below ``upper``; inf when no pair is closer than ``upper``
    (pass the running minimum of a campaign: a step whose closest pair is farther cannot lower it).
    The search starts at cells of ``min(h, max(upper, h / 1000))``.
    Fewer than two points give inf.
    """
    cnt = 0
    for i in range(mask.shape[0]):
        if mask[i]:
            cnt += 1
    if cnt < 2 or not (upper > 0.0):
        return np.inf
    if upper < h:
        # only a pair closer than ``upper`` counts: cells at least that wide find every such pair, and
        # the closest of them is the same pair at the same distance (cells of ``h`` visit more pairs);
        # not below h / 1000, so that cell indices stay far inside the keys' range
        h = max(upper, 1e-3 * h)
    while True:
        d = grid_min_pair(x, y, mask, h)
        if d < np.inf:
            return d if d < upper else np.inf
        if h >= upper:
            return np.inf
        h *= 2.0


def _as_points(points, name):
    p = np.ascontiguousarray(np.asarray(points, dtype=float))
    if p.ndim != 2 or p.shape[1] != 2:
        raise ValueError(f"{name}: expected an (n, 2) array, got shape {p.shape}")
    return p


def neighbours(points, radius, queries=None, *, method="grid", exclude_self=None, mask=None):
    """Neighbour lists: the points within ``radius`` (inclusive) of each query, as CSR arrays.

    Parameters
    ----------
    points : (n, 2) array_like
    radius : float
        Search radius (m), e.g. the recognition range 250 m.
    queries : (q, 2) array_like, optional
        Query positions; default the points themselves.
    method : {'grid', 'kdtree', 'brute'}
        The compiled uniform grid, `scipy.spatial.cKDTree.query_ball_point`, or every pair.
    exclude_self : bool, optional
        Drop index j == i from row i (default: True when ``queries`` is None).
    mask : (n,) bool array_like, optional
        Only these points take part (as points and as queries).

    Returns
    -------
    indptr : (q + 1,) int64
    indices : (m,) int64
        Row i is ``indices[indptr[i]:indptr[i + 1]]``, sorted.
    """
    p = _as_points(points, "points")
    q = p if queries is None else _as_points(queries, "queries")
    if exclude_self is None:
        exclude_self = queries is None
    if not (radius > 0 and math.isfinite(radius)):
        raise ValueError(f"radius: must be a positive number, got {radius!r}")
    pm = np.ones(len(p), dtype=bool) if mask is None else np.asarray(mask, dtype=bool)
    qm = pm if (queries is None) else np.ones(len(q), dtype=bool)
    if method == "grid":
        return grid_neighbours(q[:, 0].copy(), q[:, 1].copy(), qm, p[:, 0].copy(), p[:, 1].copy(), pm,
                               float(radius), bool(exclude_self))
    if method == "kdtree":
        from scipy.spatial import cKDTree

        idx = np.flatnonzero(pm)
        tree = cKDTree(p[idx])
        lists = tree.query_ball_point(q, radius, return_sorted=True)
        rows = []
        for i, row in enumerate(lists):
            r = idx[np.asarray(row, dtype=np.int64)] if len(row) else np.empty(0, dtype=np.int64)
            if not qm[i]:
                r = r[:0]
            if exclude_self:
                r = r[r != i]
            rows.append(r)
        indptr = np.concatenate([[0], np.cumsum([len(r) for r in rows])]).astype(np.int64)
        return indptr, (np.concatenate(rows) if rows else np.empty(0)).astype(np.int64)
    if method == "brute":
        d = np.hypot(p[None, :, 0] - q[:, None, 0], p[None, :, 1] - q[:, None, 1])
        ok = (d <= radius) & pm[None, :] & qm[:, None]
        if exclude_self:
            np.fill_diagonal(ok, False)
        rows = [np.flatnonzero(r) for r in ok]
        indptr = np.concatenate([[0], np.cumsum([len(r) for r in rows])]).astype(np.int64)
        return indptr, (np.concatenate(rows) if rows else np.empty(0)).astype(np.int64)
    raise ValueError(f"method: must be 'grid', 'kdtree' or 'brute', got {method!r}")


def min_pair_distance(points, *, mask=None, radius=250.0):
    """Smallest distance between two of the points (inf for fewer than two), in O(N log N)."""
    p = _as_points(points, "points")
    pm = np.ones(len(p), dtype=bool) if mask is None else np.asarray(mask, dtype=bool)
    return float(grid_min_pair_below(p[:, 0].copy(), p[:, 1].copy(), pm, float(radius), np.inf))
