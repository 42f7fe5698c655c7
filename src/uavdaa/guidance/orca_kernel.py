"""A compiled port of RVO2's ORCA velocity for one agent among agents and obstacles, shared by both engines.

RVO2 (``Agent::computeNewVelocity``, ``linearProgram1/2/3`` of ``Agent.cc``; ``addObstacle`` of
``RVOSimulator.cc``; the obstacle k-d tree of ``KdTree.cc``; RVO2 2.0.3 as ``pyrvo`` ships it)
computes in single precision; this port does too, operation for operation in RVO2's order (a
vector divided by a scalar is multiplied by its inverse, as ``Vector2::operator/`` does;
``std::min``/``std::max`` keep their first argument on ties), so it gives RVO2's new velocity to
the bit (tests/guidance/test_orca_kernel.py holds it to pyrvo on random cases). The neighbours
are RVO2's: the agents within the neighbour distance (in single precision), the
``max_neighbors`` nearest, nearest first; the obstacle edges within timeHorizonObst * maxSpeed +
radius that the agent sees from outside, nearest first with ties in the order of RVO2's obstacle
k-d tree, which is built as RVO2 builds it (`rvo2_obstacles`: the tree splits the edges that cross
a splitting edge's line, adding vertices, so the tree and not only the polygons decides the
obstacle lines) and walked as RVO2 walks it (`obstacle_neighbors`).

The zones are the obstacles (`zone_obstacles`): those the own ship recognises, in its frame,
counter-clockwise, without a margin (the own ship's radius R0 / 2 is RVO2's distance to them).

Reference: J. van den Berg, S. J. Guy, M. Lin and D. Manocha, "Reciprocal n-body collision
avoidance", Robotics Research, Springer STAR 70, 2011, 3-19; RVO2 https://gamma.cs.unc.edu/RVO2/.
"""
from __future__ import annotations

import math

import numba
import numpy as np

from uavdaa.geometry.angles import wrap_scalar
from uavdaa.geometry.polygon import distance_kernel

F = np.float32
# layout of the parameter vector of `orca_decide`
(O_R0, O_RC, O_TAU, O_TAU_OBST, O_MAXN, O_DT, O_RMAX, O_CAPTURE) = range(8)
O_SIZE = 8
ORCA_CLEAR, ORCA_RESOLVING = 0, 1
STATUSES = ("clear", "resolving")


@numba.njit(cache=True, error_model="numpy")
def _sqrt(x):
    # sqrt in double rounded to single is sqrtf (53 >= 2 x 24 + 2: no double-rounding error)
    return np.float32(math.sqrt(np.float64(x)))


@numba.njit(cache=True, error_model="numpy")
def _lp1(lp, ld, no, radius, ox, oy, direction_opt):
    """linearProgram1: (ok, x, y) on line ``no`` subject to lines 0..no-1 and the speed circle."""
    zero = np.float32(0.0)
    dot = lp[no, 0] * ld[no, 0] + lp[no, 1] * ld[no, 1]
    disc = dot * dot + radius * radius - (lp[no, 0] * lp[no, 0] + lp[no, 1] * lp[no, 1])
    if disc < zero:
        return False, zero, zero
    sq = _sqrt(disc)
    t_left = -dot - sq
    t_right = -dot + sq
    eps = np.float32(0.00001)
    for i in range(no):
        denom = ld[no, 0] * ld[i, 1] - ld[no, 1] * ld[i, 0]
        numer = ld[i, 0] * (lp[no, 1] - lp[i, 1]) - ld[i, 1] * (lp[no, 0] - lp[i, 0])
        if abs(denom) <= eps:
            if numer < zero:
                return False, zero, zero
            continue
        t = numer / denom
        if denom >= zero:
            if t < t_right:
                t_right = t
        else:
            if t_left < t:
                t_left = t
        if t_left > t_right:
            return False, zero, zero
    if direction_opt:
        if ox * ld[no, 0] + oy * ld[no, 1] > zero:
            return True, lp[no, 0] + t_right * ld[no, 0], lp[no, 1] + t_right * ld[no, 1]
        return True, lp[no, 0] + t_left * ld[no, 0], lp[no, 1] + t_left * ld[no, 1]
    t = ld[no, 0] * (ox - lp[no, 0]) + ld[no, 1] * (oy - lp[no, 1])
    if t < t_left:
        t = t_left
    elif t > t_right:
        t = t_right
    return True, lp[no, 0] + t * ld[no, 0], lp[no, 1] + t * ld[no, 1]


@numba.njit(cache=True, error_model="numpy")
def _lp2(lp, ld, L, radius, ox, oy, direction_opt, rx, ry):
    """linearProgram2 over lines 0..L-1: (index of the first line that fails, or L; x, y)."""
    zero = np.float32(0.0)
    one = np.float32(1.0)
    if direction_opt:
        rx = ox * radius
        ry = oy * radius
    elif ox * ox + oy * oy > radius * radius:
        inv = one / _sqrt(ox * ox + oy * oy)
        rx = (ox * inv) * radius
        ry = (oy * inv) * radius
    else:
        rx = ox
        ry = oy
    for i in range(L):
        if ld[i, 0] * (lp[i, 1] - ry) - ld[i, 1] * (lp[i, 0] - rx) > zero:
            ok, x, y = _lp1(lp, ld, i, radius, ox, oy, direction_opt)
            if not ok:
                return i, rx, ry
            rx = x
            ry = y
    return L, rx, ry


@numba.njit(cache=True, error_model="numpy")
def _lp3(lp, ld, L, n_obst, begin, radius, rx, ry):
    """linearProgram3: the least-violation velocity when the ORCA half-planes do not intersect."""
    eps = np.float32(0.00001)
    half = np.float32(0.5)
    one = np.float32(1.0)
    zero = np.float32(0.0)
    distance = zero
    pp = np.empty((L, 2), dtype=np.float32)
    pd = np.empty((L, 2), dtype=np.float32)
    for i in range(begin, L):
        if ld[i, 0] * (lp[i, 1] - ry) - ld[i, 1] * (lp[i, 0] - rx) > distance:
            k = 0
            for j in range(n_obst):
                pp[k, 0] = lp[j, 0]
                pp[k, 1] = lp[j, 1]
                pd[k, 0] = ld[j, 0]
                pd[k, 1] = ld[j, 1]
                k += 1
            for j in range(n_obst, i):
                det = ld[i, 0] * ld[j, 1] - ld[i, 1] * ld[j, 0]
                if abs(det) <= eps:
                    if ld[i, 0] * ld[j, 0] + ld[i, 1] * ld[j, 1] > zero:
                        continue
                    px = half * (lp[i, 0] + lp[j, 0])
                    py = half * (lp[i, 1] + lp[j, 1])
                else:
                    s = (ld[j, 0] * (lp[i, 1] - lp[j, 1]) - ld[j, 1] * (lp[i, 0] - lp[j, 0])) / det
                    px = lp[i, 0] + s * ld[i, 0]
                    py = lp[i, 1] + s * ld[i, 1]
                dx = ld[j, 0] - ld[i, 0]
                dy = ld[j, 1] - ld[i, 1]
                inv = one / _sqrt(dx * dx + dy * dy)
                pp[k, 0] = px
                pp[k, 1] = py
                pd[k, 0] = dx * inv
                pd[k, 1] = dy * inv
                k += 1
            fail, x, y = _lp2(pp, pd, k, radius, -ld[i, 1], ld[i, 0], True, rx, ry)
            if fail >= k:
                rx = x
                ry = y
            distance = ld[i, 0] * (lp[i, 1] - ry) - ld[i, 1] * (lp[i, 0] - rx)
    return rx, ry


# ----------------------------------------------------------------------------- RVO2's obstacles
@numba.njit(cache=True, error_model="numpy")
def _left_of(ax, ay, bx, by, cx, cy):
    """RVO2's leftOf(a, b, c) = det(a - c, b - a), in single precision."""
    return (ax - cx) * (by - ay) - (ay - cy) * (bx - ax)


@numba.njit(cache=True, error_model="numpy")
def _grow(a, size):
    if a.shape[0] >= size:
        return a
    b = np.empty((max(size, 2 * a.shape[0]),) + a.shape[1:], dtype=a.dtype)
    b[:a.shape[0]] = a
    return b


@numba.njit(cache=True, error_model="numpy")
def _edge_side(pt, i1, i2, j1, j2):
    """Where edge j1 -> j2 lies from the line of edge i1 -> i2 (the k-d tree's build): 0 left, 1 right,
    2 across; and j1's leftOf."""
    eps = np.float32(0.00001)
    a = _left_of(pt[i1, 0], pt[i1, 1], pt[i2, 0], pt[i2, 1], pt[j1, 0], pt[j1, 1])
    b = _left_of(pt[i1, 0], pt[i1, 1], pt[i2, 0], pt[i2, 1], pt[j2, 0], pt[j2, 1])
    if a >= -eps and b >= -eps:
        return a, 0
    if a <= eps and b <= eps:
        return a, 1
    return a, 2


@numba.njit(cache=True, error_model="numpy")
def rvo2_obstacles(vx, vy, off):
    """RVO2's obstacles (``RVOSimulator::addObstacle``, then ``processObstacles``) from polygons.

    ``vx``, ``vy`` (float32) hold the vertices of polygon p at ``off[p]:off[p + 1]`` in RVO2's
    order (counter-clockwise). Returns the obstacle vertices (point (k, 2), unit direction to the
    next (k, 2), next, previous, convex; the first ``off[-1]`` are addObstacle's, the rest the
    vertices the obstacle k-d tree's build adds where it splits an edge) and the tree (per node its
    vertex, left and right child, -1 for none; node 0 the root, none when there are no vertices).
    """
    n0 = vx.shape[0]
    cap = max(8, 2 * n0)
    pt = np.empty((cap, 2), dtype=np.float32)
    dr = np.empty((cap, 2), dtype=np.float32)
    nxt = np.empty(cap, dtype=np.int64)
    prv = np.empty(cap, dtype=np.int64)
    cvx = np.empty(cap, dtype=np.bool_)
    one = np.float32(1.0)
    zero = np.float32(0.0)
    for p in range(off.shape[0] - 1):
        lo = off[p]
        hi = off[p + 1]
        m = hi - lo
        if m < 2:  # RVO2 ignores a single vertex (RVO_ERROR)
            continue
        for i in range(m):
            k = lo + i
            j = lo + (i + 1 if i + 1 < m else 0)
            h = lo + (i - 1 if i > 0 else m - 1)
            pt[k, 0] = vx[k]
            pt[k, 1] = vy[k]
            nxt[k] = j
            prv[k] = h
            dx = vx[j] - vx[k]
            dy = vy[j] - vy[k]
            inv = one / _sqrt(dx * dx + dy * dy)
            dr[k, 0] = dx * inv
            dr[k, 1] = dy * inv
            cvx[k] = True if m == 2 else _left_of(vx[h], vy[h], vx[k], vy[k], vx[j], vy[j]) >= zero
    count = n0
    # the obstacle k-d tree (KdTree::buildObstacleTreeRecursive) with an explicit stack of lists;
    # a split changes only the edge it splits, which lies in one list, so the order the lists are
    # built in does not change the tree
    node_v = np.full(max(1, cap), -1, dtype=np.int64)
    node_l = np.full(max(1, cap), -1, dtype=np.int64)
    node_r = np.full(max(1, cap), -1, dtype=np.int64)
    n_nodes = 0
    buf = np.empty(max(8, 4 * n0), dtype=np.int64)
    used = 0
    for p in range(off.shape[0] - 1):
        if off[p + 1] - off[p] >= 2:
            for k in range(off[p], off[p + 1]):
                buf[used] = k
                used += 1
    # tasks: (start in buf, length, parent node, 0 left / 1 right, -1 root)
    tasks = np.empty((max(8, 2 * n0 + 2), 4), dtype=np.int64)
    tasks[0, 0] = 0
    tasks[0, 1] = used
    tasks[0, 2] = -1
    tasks[0, 3] = -1
    nt = 1
    while nt > 0:
        nt -= 1
        start = tasks[nt, 0]
        size = tasks[nt, 1]
        parent = tasks[nt, 2]
        side = tasks[nt, 3]
        if size == 0:
            continue
        lst = buf[start:start + size].copy()
        optimal = 0
        min_l = size
        min_r = size
        for i in range(size):
            ls = 0
            rs = 0
            i1 = lst[i]
            i2 = nxt[i1]
            for j in range(size):
                if i == j:
                    continue
                _, where = _edge_side(pt, i1, i2, lst[j], nxt[lst[j]])
                if where != 1:
                    ls += 1
                if where != 0:
                    rs += 1
                if _pair_ge(max(ls, rs), min(ls, rs), max(min_l, min_r), min(min_l, min_r)):
                    break
            if not _pair_ge(max(ls, rs), min(ls, rs), max(min_l, min_r), min(min_l, min_r)):
                min_l = ls
                min_r = rs
                optimal = i
        node = n_nodes
        n_nodes += 1
        if node >= node_v.shape[0]:
            node_v = _grow(node_v, node + 1)
            node_l = _grow(node_l, node + 1)
            node_r = _grow(node_r, node + 1)
            node_v[node:] = -1
            node_l[node:] = -1
            node_r[node:] = -1
        if parent >= 0:
            if side == 0:
                node_l[parent] = node
            else:
                node_r[parent] = node
        i1 = lst[optimal]
        i2 = nxt[i1]
        node_v[node] = i1
        buf = _grow(buf, used + min_l + min_r)
        left_at = used
        right_at = used + min_l
        lc = 0
        rc = 0
        for j in range(size):
            if j == optimal:
                continue
            j1 = lst[j]
            j2 = nxt[j1]
            a, where = _edge_side(pt, i1, i2, j1, j2)
            if where == 0:
                buf[left_at + lc] = j1
                lc += 1
            elif where == 1:
                buf[right_at + rc] = j1
                rc += 1
            else:  # split edge j at the line of edge i
                ix = pt[i2, 0] - pt[i1, 0]
                iy = pt[i2, 1] - pt[i1, 1]
                t = (ix * (pt[j1, 1] - pt[i1, 1]) - iy * (pt[j1, 0] - pt[i1, 0])) / \
                    (ix * (pt[j1, 1] - pt[j2, 1]) - iy * (pt[j1, 0] - pt[j2, 0]))
                if count >= pt.shape[0]:
                    pt = _grow(pt, count + 1)
                    dr = _grow(dr, count + 1)
                    nxt = _grow(nxt, count + 1)
                    prv = _grow(prv, count + 1)
                    cvx = _grow(cvx, count + 1)
                q = count
                count += 1
                pt[q, 0] = pt[j1, 0] + t * (pt[j2, 0] - pt[j1, 0])
                pt[q, 1] = pt[j1, 1] + t * (pt[j2, 1] - pt[j1, 1])
                dr[q, 0] = dr[j1, 0]
                dr[q, 1] = dr[j1, 1]
                nxt[q] = j2
                prv[q] = j1
                cvx[q] = True
                nxt[j1] = q
                prv[j2] = q
                if a > zero:
                    buf[left_at + lc] = j1
                    buf[right_at + rc] = q
                else:
                    buf[right_at + rc] = j1
                    buf[left_at + lc] = q
                lc += 1
                rc += 1
        used += min_l + min_r
        tasks = _grow(tasks, nt + 2)
        tasks[nt, 0] = right_at
        tasks[nt, 1] = min_r
        tasks[nt, 2] = node
        tasks[nt, 3] = 1
        tasks[nt + 1, 0] = left_at
        tasks[nt + 1, 1] = min_l
        tasks[nt + 1, 2] = node
        tasks[nt + 1, 3] = 0
        nt += 2
    return pt[:count], dr[:count], nxt[:count], prv[:count], cvx[:count], node_v[:n_nodes], node_l[:n_nodes], \
        node_r[:n_nodes]


@numba.njit(cache=True)
def _insert_nearest(dist, items, i, d2, item):
    """RVO2's insertion of a neighbour at distance squared d2 into the list sorted nearest first, from
    slot i down (a tie goes after the neighbours already there)."""
    while i != 0 and d2 < dist[i - 1]:
        dist[i] = dist[i - 1]
        items[i] = items[i - 1]
        i -= 1
    dist[i] = d2
    items[i] = item


@numba.njit(cache=True)
def _pair_ge(a1, b1, a2, b2):
    """std::make_pair(a1, b1) >= std::make_pair(a2, b2)."""
    return a1 > a2 or (a1 == a2 and b1 >= b2)


@numba.njit(cache=True, error_model="numpy")
def obstacle_neighbors(pt, nxt, node_v, node_l, node_r, range_sq):
    """The obstacle neighbours of an agent at the origin, in RVO2's order (``KdTree::computeObstacleNeighbors``
    and ``Agent::insertObstacleNeighbor``): the edges it sees from their right side whose distance (squared,
    single precision) is below ``range_sq``, nearest first, ties in the tree's order. Returns their vertex
    indices."""
    zero = np.float32(0.0)
    one = np.float32(1.0)
    nn = node_v.shape[0]
    out = np.empty(max(1, nn), dtype=np.int64)
    dist = np.empty(max(1, nn), dtype=np.float32)
    cnt = 0
    if nn == 0:
        return out[:0]
    # the in-order walk of queryObstacleTreeRecursive: (node, 0) goes to the near side first, (node, 1)
    # tries the node's edge and then the far side
    stack = np.empty((2 * nn + 2, 2), dtype=np.int64)
    stack[0, 0] = 0
    stack[0, 1] = 0
    ns = 1
    while ns > 0:
        ns -= 1
        node = stack[ns, 0]
        phase = stack[ns, 1]
        if node < 0:
            continue
        o1 = node_v[node]
        o2 = nxt[o1]
        left = _left_of(pt[o1, 0], pt[o1, 1], pt[o2, 0], pt[o2, 1], zero, zero)
        if phase == 0:
            stack[ns, 0] = node
            stack[ns, 1] = 1
            stack[ns + 1, 0] = node_l[node] if left >= zero else node_r[node]
            stack[ns + 1, 1] = 0
            ns += 2
            continue
        ex = pt[o2, 0] - pt[o1, 0]
        ey = pt[o2, 1] - pt[o1, 1]
        dsl = left * left / (ex * ex + ey * ey)
        if dsl < range_sq:
            if left < zero:  # Agent::insertObstacleNeighbor
                ax = zero - pt[o1, 0]
                ay = zero - pt[o1, 1]
                r = (ax * ex + ay * ey) / (ex * ex + ey * ey)
                if r < zero:
                    d2 = ax * ax + ay * ay
                elif r > one:
                    bx = zero - pt[o2, 0]
                    by = zero - pt[o2, 1]
                    d2 = bx * bx + by * by
                else:
                    bx = zero - (pt[o1, 0] + r * ex)
                    by = zero - (pt[o1, 1] + r * ey)
                    d2 = bx * bx + by * by
                if d2 < range_sq:
                    cnt += 1
                    _insert_nearest(dist, out, cnt - 1, d2, o1)
            stack[ns, 0] = node_r[node] if left >= zero else node_l[node]
            stack[ns, 1] = 0
            ns += 1
    return out[:cnt]


@numba.njit(cache=True, error_model="numpy")
def _legs(rx, ry, dist_sq, radius_sq, radius):
    """The left and right legs (unit directions) of the velocity obstacle of a vertex at (rx, ry)."""
    leg = _sqrt(dist_sq - radius_sq)
    inv = np.float32(1.0) / dist_sq
    return ((rx * leg - ry * radius) * inv, (rx * radius + ry * leg) * inv,
            (rx * leg + ry * radius) * inv, (-rx * radius + ry * leg) * inv)


@numba.njit(cache=True, error_model="numpy")
def _put(lp, ld, n, px, py, dx, dy):
    lp[n, 0] = px
    lp[n, 1] = py
    ld[n, 0] = dx
    ld[n, 1] = dy
    return n + 1


@numba.njit(cache=True, error_model="numpy")
def _put_collision(lp, ld, n, rx, ry):
    """The line through the origin along normalize(-ry, rx): a collision with the vertex (rx, ry)."""
    zero = np.float32(0.0)
    inv = np.float32(1.0) / _sqrt(ry * ry + rx * rx)
    return _put(lp, ld, n, zero, zero, -ry * inv, rx * inv)


@numba.njit(cache=True, error_model="numpy")
def _put_cutoff_circle(lp, ld, n, cx, cy, vx, vy, r_inv_t):
    """The line tangent to the cut-off circle at (cx, cy) where the velocity projects on it."""
    wx = vx - cx
    wy = vy - cy
    inv = np.float32(1.0) / _sqrt(wx * wx + wy * wy)
    ux = wx * inv
    uy = wy * inv
    return _put(lp, ld, n, cx + r_inv_t * ux, cy + r_inv_t * uy, uy, -ux)


@numba.njit(cache=True, error_model="numpy")
def _put_offset(lp, ld, n, cx, cy, dx, dy, r_inv_t):
    """The line of direction (dx, dy) through (cx, cy) + r_inv_t (-dy, dx): a leg or the cut-off line."""
    return _put(lp, ld, n, cx + r_inv_t * (-dy), cy + r_inv_t * dx, dx, dy)


@numba.njit(cache=True, error_model="numpy")
def _dist_sq_on(vx, vy, cx, cy, t, dx, dy):
    """absSq(v - (c + t d)); infinity for t < 0 (RVO2's distSqLeft, distSqRight)."""
    if t < np.float32(0.0):
        return np.float32(np.inf)
    wx = vx - (cx + t * dx)
    wy = vy - (cy + t * dy)
    return wx * wx + wy * wy


@numba.njit(cache=True, error_model="numpy")
def _obstacle_lines(pt, dr, nxt, prv, cvx, nbrs, vx, vy, radius, time_horizon_obst, lp, ld):
    """The obstacle ORCA lines of ``Agent::computeNewVelocity`` for an agent at the origin with velocity
    (vx, vy) and radius ``radius``, over the obstacle neighbours ``nbrs`` in order, written to lp, ld;
    returns their number (RVO2's numObstLines)."""
    zero = np.float32(0.0)
    one = np.float32(1.0)
    eps = np.float32(0.00001)
    inf = np.float32(np.inf)
    inv_t = one / time_horizon_obst
    r_inv_t = radius * inv_t
    radius_sq = radius * radius
    n = 0
    for k in range(nbrs.shape[0]):
        o1 = nbrs[k]
        o2 = nxt[o1]
        r1x = pt[o1, 0]
        r1y = pt[o1, 1]
        r2x = pt[o2, 0]
        r2y = pt[o2, 1]
        covered = False  # by the obstacle lines so far
        for j in range(n):
            d1 = (inv_t * r1x - lp[j, 0]) * ld[j, 1] - (inv_t * r1y - lp[j, 1]) * ld[j, 0]
            d2 = (inv_t * r2x - lp[j, 0]) * ld[j, 1] - (inv_t * r2y - lp[j, 1]) * ld[j, 0]
            if d1 - r_inv_t >= -eps and d2 - r_inv_t >= -eps:
                covered = True
                break
        if covered:
            continue
        dist_sq1 = r1x * r1x + r1y * r1y
        dist_sq2 = r2x * r2x + r2y * r2y
        ovx = pt[o2, 0] - pt[o1, 0]
        ovy = pt[o2, 1] - pt[o1, 1]
        s = ((-r1x) * ovx + (-r1y) * ovy) / (ovx * ovx + ovy * ovy)
        wx = -r1x - s * ovx
        wy = -r1y - s * ovy
        dist_sq_line = wx * wx + wy * wy
        if s < zero and dist_sq1 <= radius_sq:  # collision with the left vertex
            if cvx[o1]:
                n = _put_collision(lp, ld, n, r1x, r1y)
            continue
        if s > one and dist_sq2 <= radius_sq:  # collision with the right vertex
            if cvx[o2] and r2x * dr[o2, 1] - r2y * dr[o2, 0] >= zero:
                n = _put_collision(lp, ld, n, r2x, r2y)
            continue
        if s >= zero and s <= one and dist_sq_line <= radius_sq:  # collision with the segment
            n = _put(lp, ld, n, zero, zero, -dr[o1, 0], -dr[o1, 1])
            continue
        # no collision: the legs
        if s < zero and dist_sq_line <= radius_sq:  # seen obliquely: the left vertex defines it
            if not cvx[o1]:
                continue
            o2 = o1
            llx, lly, rlx, rly = _legs(r1x, r1y, dist_sq1, radius_sq, radius)
        elif s > one and dist_sq_line <= radius_sq:  # seen obliquely: the right vertex defines it
            if not cvx[o2]:
                continue
            o1 = o2
            llx, lly, rlx, rly = _legs(r2x, r2y, dist_sq2, radius_sq, radius)
        else:
            if cvx[o1]:
                llx, lly, _, _ = _legs(r1x, r1y, dist_sq1, radius_sq, radius)
            else:  # the left vertex is not convex: the left leg extends the cut-off line
                llx = -dr[o1, 0]
                lly = -dr[o1, 1]
            if cvx[o2]:
                _, _, rlx, rly = _legs(r2x, r2y, dist_sq2, radius_sq, radius)
            else:
                rlx = dr[o1, 0]
                rly = dr[o1, 1]
        # a leg pointing into the neighbouring edge is replaced by that edge's cut-off line (foreign)
        left_nb = prv[o1]
        left_foreign = False
        right_foreign = False
        if cvx[o1] and llx * (-dr[left_nb, 1]) - lly * (-dr[left_nb, 0]) >= zero:
            llx = -dr[left_nb, 0]
            lly = -dr[left_nb, 1]
            left_foreign = True
        if cvx[o2] and rlx * dr[o2, 1] - rly * dr[o2, 0] <= zero:
            rlx = dr[o2, 0]
            rly = dr[o2, 1]
            right_foreign = True
        lcx = inv_t * (pt[o1, 0] - zero)
        lcy = inv_t * (pt[o1, 1] - zero)
        rcx = inv_t * (pt[o2, 0] - zero)
        rcy = inv_t * (pt[o2, 1] - zero)
        cvx_ = rcx - lcx
        cvy_ = rcy - lcy
        same = o1 == o2
        if same:
            t = np.float32(0.5)
        else:
            t = ((vx - lcx) * cvx_ + (vy - lcy) * cvy_) / (cvx_ * cvx_ + cvy_ * cvy_)
        t_left = (vx - lcx) * llx + (vy - lcy) * lly
        t_right = (vx - rcx) * rlx + (vy - rcy) * rly
        if (t < zero and t_left < zero) or (same and t_left < zero and t_right < zero):  # the left cut-off circle
            n = _put_cutoff_circle(lp, ld, n, lcx, lcy, vx, vy, r_inv_t)
            continue
        if t > one and t_right < zero:  # the right cut-off circle
            n = _put_cutoff_circle(lp, ld, n, rcx, rcy, vx, vy, r_inv_t)
            continue
        # the nearest of the left leg, the right leg and the cut-off line
        d_cut = inf if t < zero or t > one or same else _dist_sq_on(vx, vy, lcx, lcy, t, cvx_, cvy_)
        d_left = _dist_sq_on(vx, vy, lcx, lcy, t_left, llx, lly)
        d_right = _dist_sq_on(vx, vy, rcx, rcy, t_right, rlx, rly)
        if d_cut <= d_left and d_cut <= d_right:  # the cut-off line
            n = _put_offset(lp, ld, n, lcx, lcy, -dr[o1, 0], -dr[o1, 1], r_inv_t)
        elif d_left <= d_right:  # the left leg
            if not left_foreign:
                n = _put_offset(lp, ld, n, lcx, lcy, llx, lly, r_inv_t)
        elif not right_foreign:  # the right leg
            n = _put_offset(lp, ld, n, rcx, rcy, -rlx, -rly, r_inv_t)
    return n


@numba.njit(cache=True, error_model="numpy")
def orca_new_velocity_among(vx, vy, pref_x, pref_y, max_speed, radius, others_pos, others_vel, others_radius,
                            neighbor_dist, max_neighbors, time_horizon, time_step, obst_x, obst_y, obst_off,
                            time_horizon_obst):
    """RVO2's new velocity of an agent at the origin among others and obstacles (single precision throughout).

    Parameters are as RVO2's agent: its velocity and preferred velocity, its maximum speed and radius;
    the others' positions relative to it and velocities ((m, 2), rounded to single precision as
    pyrvo rounds them), their radius; the neighbour distance, maximum neighbours, time horizon and the
    simulation's time step; the obstacles as RVO2's ``addObstacle`` takes them (polygon p's vertices,
    counter-clockwise, relative to the agent, at ``obst_off[p]:obst_off[p + 1]`` of the float32
    ``obst_x``, ``obst_y``), and the time horizon for obstacles. Returns the new velocity (x, y) as
    float32 and whether the half-planes did not intersect (RVO2's linearProgram3 decided).
    """
    m = others_pos.shape[0]
    zero = np.float32(0.0)
    one = np.float32(1.0)
    half = np.float32(0.5)
    # RVO2's obstacle neighbours: the edges within timeHorizonObst * maxSpeed + radius (the obstacle
    # k-d tree's query, in its order)
    pt, dr, nxt, prv, cvx, node_v, node_l, node_r = rvo2_obstacles(obst_x, obst_y, obst_off)
    reach = time_horizon_obst * max_speed + radius
    nbrs = obstacle_neighbors(pt, nxt, node_v, node_l, node_r, reach * reach)
    # RVO2's neighbours: within the neighbour distance, the max_neighbors nearest, nearest first
    range_sq = neighbor_dist * neighbor_dist
    order = np.empty(m, dtype=np.int64)
    dist = np.empty(m, dtype=np.float32)
    cnt = 0
    for q in range(m):
        x = zero - others_pos[q, 0]
        y = zero - others_pos[q, 1]
        d2 = x * x + y * y
        if d2 < range_sq:
            if cnt < max_neighbors:
                cnt += 1
            _insert_nearest(dist, order, cnt - 1, d2, q)
            if cnt == max_neighbors:
                range_sq = dist[cnt - 1]
    lp = np.empty((nbrs.shape[0] + cnt, 2), dtype=np.float32)
    ld = np.empty((nbrs.shape[0] + cnt, 2), dtype=np.float32)
    n_obst = _obstacle_lines(pt, dr, nxt, prv, cvx, nbrs, vx, vy, radius, time_horizon_obst, lp, ld)
    inv_th = one / time_horizon
    for k in range(cnt):
        q = order[k]
        rpx = others_pos[q, 0] - zero
        rpy = others_pos[q, 1] - zero
        rvx = vx - others_vel[q, 0]
        rvy = vy - others_vel[q, 1]
        dist_sq = rpx * rpx + rpy * rpy
        cr = radius + others_radius
        cr_sq = cr * cr
        if dist_sq > cr_sq:
            wx = rvx - inv_th * rpx
            wy = rvy - inv_th * rpy
            w_len_sq = wx * wx + wy * wy
            dot = wx * rpx + wy * rpy
            if dot < zero and dot * dot > cr_sq * w_len_sq:
                w_len = _sqrt(w_len_sq)
                inv = one / w_len
                ux = wx * inv
                uy = wy * inv
                dx = uy
                dy = -ux
                c = cr * inv_th - w_len
                ux = c * ux
                uy = c * uy
            else:
                leg = _sqrt(dist_sq - cr_sq)
                inv = one / dist_sq
                if rpx * wy - rpy * wx > zero:
                    dx = (rpx * leg - rpy * cr) * inv
                    dy = (rpx * cr + rpy * leg) * inv
                else:
                    dx = -((rpx * leg + rpy * cr) * inv)
                    dy = -((-rpx * cr + rpy * leg) * inv)
                s = rvx * dx + rvy * dy
                ux = s * dx - rvx
                uy = s * dy - rvy
        else:
            inv_ts = one / time_step
            wx = rvx - inv_ts * rpx
            wy = rvy - inv_ts * rpy
            w_len = _sqrt(wx * wx + wy * wy)
            inv = one / w_len
            ex = wx * inv
            ey = wy * inv
            dx = ey
            dy = -ex
            c = cr * inv_ts - w_len
            ux = c * ex
            uy = c * ey
        lp[n_obst + k, 0] = vx + half * ux
        lp[n_obst + k, 1] = vy + half * uy
        ld[n_obst + k, 0] = dx
        ld[n_obst + k, 1] = dy
    L = n_obst + cnt
    fail, rx, ry = _lp2(lp, ld, L, max_speed, pref_x, pref_y, False, zero, zero)
    if fail < L:
        rx, ry = _lp3(lp, ld, L, n_obst, fail, max_speed, rx, ry)
    return rx, ry, fail < L


@numba.njit(cache=True, error_model="numpy")
def orca_new_velocity(vx, vy, pref_x, pref_y, max_speed, radius, others_pos, others_vel, others_radius, neighbor_dist,
                      max_neighbors, time_horizon, time_step):
    """`orca_new_velocity_among` without obstacles."""
    no = np.empty(0, dtype=np.float32)
    return orca_new_velocity_among(vx, vy, pref_x, pref_y, max_speed, radius, others_pos, others_vel, others_radius,
                                   neighbor_dist, max_neighbors, time_horizon, time_step, no, no,
                                   np.zeros(1, dtype=np.int64), np.float32(1.0))


@numba.njit(cache=True, error_model="numpy")
def zone_obstacles(px, py, poly_x, poly_y, poly_off, poly_rc, rc):
    """The zones an ORCA own ship at (px, py) hands RVO2 as obstacles (`ORCA.zone_obstacles`): those whose
    boundary is nearer than max(their recognition range, ``rc``), in their order, each in the own
    ship's frame (in double precision, then rounded to single as pyrvo rounds them) and counter-clockwise
    (a clockwise polygon, by its signed area in double precision, is taken in reverse order).
    Returns (x, y, offsets) as `orca_new_velocity_among` takes them."""
    J = poly_off.shape[0] - 1
    n = 0
    take = np.zeros(J, dtype=np.bool_)
    for j in range(J):
        lo = poly_off[j]
        hi = poly_off[j + 1]
        d, _, _ = distance_kernel(px, py, poly_x[lo:hi], poly_y[lo:hi])
        if d < max(poly_rc[j], rc):
            take[j] = True
            n += hi - lo
    ox = np.empty(n, dtype=np.float32)
    oy = np.empty(n, dtype=np.float32)
    off = np.zeros(1 + int(np.count_nonzero(take)), dtype=np.int64)
    w = 0
    p = 0
    for j in range(J):
        if not take[j]:
            continue
        lo = poly_off[j]
        hi = poly_off[j + 1]
        m = hi - lo
        area = 0.0  # the signed area's sum, term by term as ORCA's _signed_area adds it
        for i in range(m):
            k = lo + (i + 1 if i + 1 < m else 0)
            x0 = poly_x[lo + i] - px
            y0 = poly_y[lo + i] - py
            x1 = poly_x[k] - px
            y1 = poly_y[k] - py
            area += x0 * y1 - x1 * y0
        for i in range(m):
            q = lo + (m - 1 - i if area < 0.0 else i)
            ox[w] = np.float32(poly_x[q] - px)
            oy[w] = np.float32(poly_y[q] - py)
            w += 1
        p += 1
        off[p] = w
    return ox, oy, off


@numba.njit(cache=True, error_model="numpy")
def orca_decide(px, py, heading, speed, gx, gy, nb_pos, nb_vel, poly_x, poly_y, poly_off, poly_rc, cfg):
    """`ORCA.command`'s decision: (u, target, ORCA's velocity x, y, status code, neighbours handed).

    As the law builds its RVO2 simulation: the own ship at the origin of its frame with radius R0 / 2,
    velocity V u(heading) and preferred velocity V towards the waypoint (zero inside the capture
    radius); the intruders within the neighbour distance (in double precision) at their relative
    positions, with their velocities (zero when not finite); the zones it recognises as obstacles
    (`zone_obstacles`, the polygons ``poly_x``, ``poly_y`` at ``poly_off`` with their recognition
    ranges ``poly_rc``); RVO2's velocity, then the heading rate u = W(theta - phi) / dt towards its
    direction, within the turn-rate limit.
    """
    rc = cfg[O_RC]
    m = nb_pos.shape[0]
    rel = np.empty((m, 2), dtype=np.float32)
    vel = np.empty((m, 2), dtype=np.float32)
    cnt = 0
    for q in range(m):
        dx = nb_pos[q, 0] - px
        dy = nb_pos[q, 1] - py
        if math.hypot(dx, dy) < rc:
            rel[cnt, 0] = np.float32(dx)
            rel[cnt, 1] = np.float32(dy)
            ivx = nb_vel[q, 0]
            ivy = nb_vel[q, 1]
            if not (math.isfinite(ivx) and math.isfinite(ivy)):
                ivx = 0.0
                ivy = 0.0
            vel[cnt, 0] = np.float32(ivx)
            vel[cnt, 1] = np.float32(ivy)
            cnt += 1
    V = speed
    gdx = gx - px
    gdy = gy - py
    dg = math.hypot(gdx, gdy)
    if dg > cfg[O_CAPTURE]:
        prx = V * gdx / dg
        pry = V * gdy / dg
    else:
        prx = 0.0
        pry = 0.0
    r = np.float32(0.5 * cfg[O_R0])
    ox, oy, off = zone_obstacles(px, py, poly_x, poly_y, poly_off, poly_rc, rc)
    nx, ny, _ = orca_new_velocity_among(
        np.float32(V * math.cos(heading)), np.float32(V * math.sin(heading)), np.float32(prx), np.float32(pry),
        np.float32(V), r, rel[:cnt], vel[:cnt], r, np.float32(rc), int(cfg[O_MAXN]), np.float32(cfg[O_TAU]),
        np.float32(cfg[O_DT]), ox, oy, off, np.float32(cfg[O_TAU_OBST]))
    nvx = np.float64(nx)
    nvy = np.float64(ny)
    s = math.hypot(nvx, nvy)
    target = math.atan2(nvy, nvx) if s > 1e-6 else heading
    u = wrap_scalar(target - heading) / cfg[O_DT]
    rm = cfg[O_RMAX]
    if rm > 0.0:
        u = max(-rm, min(rm, u))
    status = ORCA_RESOLVING if math.hypot(nvx - prx, nvy - pry) > 1e-3 * max(V, 1.0) else ORCA_CLEAR
    return u, target, nvx, nvy, status, cnt


def orca_config(params) -> np.ndarray:
    """The parameter vector of `orca_decide` from an `ORCA`'s parameters."""
    c = np.zeros(O_SIZE)
    c[O_R0] = params["R0"]
    c[O_RC] = params["recognition_range_intruder"]
    c[O_TAU] = params["time_horizon"]
    c[O_TAU_OBST] = params["time_horizon_obstacles"]
    c[O_MAXN] = params["max_neighbors"]
    c[O_DT] = params["dt"]
    r = params["turn_rate_limit"]
    c[O_RMAX] = float(r) if r is not None else 0.0
    c[O_CAPTURE] = params["capture_radius"]
    return c
