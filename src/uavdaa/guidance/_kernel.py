"""Compiled core of the DGC law: blocked heading bands per object and one decision.

Everything here is scalar code on float arrays, compiled with Numba. The maths is documented in
``docs/algorithm.md`` (equation numbers of the paper and the interpretation note); the Python faces
are `uavdaa.guidance.blocked.blocked_headings` and `uavdaa.guidance.dgc.DGC`.

Object indexing inside a decision: intruders are objects ``0 .. N-1``, polygons ``N .. N+J-1``.
"""
from __future__ import annotations

import math

import numba
import numpy as np

from uavdaa.geometry.angles import TWO_PI, wrap_scalar
from uavdaa.geometry.arcs import contains_kernel, union_kernel
from uavdaa.geometry.polygon import distance_kernel, inside_kernel, segment_nearest
from uavdaa.risk.probability import PC_WORK_SIZE, pc_general_scalar as _pc_general_scalar
from uavdaa.risk.probability import pc_isotropic_scalar as _pc_isotropic_scalar
from uavdaa.risk.probability import pc_vertical_scalar as _pc_vertical_scalar

HALF_PI = 0.5 * math.pi

# status codes of a decision
CLEAR = 0  # waypoint bearing free: u = K W(theta_way - phi)
RESOLVING = 1  # waypoint bearing blocked: steer to an edge of its component (eq. 12-14)
ESCAPE = 2  # every heading blocked: escape heading of the nearest object
INSIDE = 3  # inside a polygon or inside an intruder's protected radius with no way out

NO_SIDE = 0
LEFT = 1
RIGHT = -1


@numba.njit(cache=True)
def polygon_band(px, py, xs, ys, R0):
    """Own headings that bring the straight track within R0 of a polygon (eqs. 7-8).

    Returns ``(start, length, R_lo, R_hi, dist, inside)``: the counter-clockwise arc from the right
    edge to the left edge, the ranges of the feature points that define the right and left edges,
    the distance to the polygon and whether the point is inside. The vertex bearings are unwrapped
    along the boundary, so the arc stays right from inside a concave polygon's hull; points of
    edges closer than R0 are added as feature points, so the band is conservative inside the buffer.
    """
    n = xs.shape[0]
    dist, _, _ = distance_kernel(px, py, xs, ys)
    inside = inside_kernel(px, py, xs, ys)
    if inside:
        return -math.pi, TWO_PI, dist, dist, -dist, True
    lo = np.inf
    hi = -np.inf
    R_lo = 0.0
    R_hi = 0.0
    b_prev = math.atan2(ys[0] - py, xs[0] - px)
    ub = b_prev
    for i in range(n):
        dx = xs[i] - px
        dy = ys[i] - py
        R = math.hypot(dx, dy)
        b = math.atan2(dy, dx)
        if i > 0:
            ub += wrap_scalar(b - b_prev)
            b_prev = b
        a = HALF_PI + math.asin(min(1.0, (R0 - R) / R0)) if R0 > 0.0 else HALF_PI
        if R > R0:
            a = math.asin(R0 / R)
        if ub - a < lo:
            lo = ub - a
            R_lo = R
        if ub + a > hi:
            hi = ub + a
            R_hi = R
        j = i + 1 if i + 1 < n else 0
        d, qx, qy, t = segment_nearest(px, py, xs[i], ys[i], xs[j], ys[j])
        if d < R0 and t > 0.0 and t < 1.0:
            bq = math.atan2(qy - py, qx - px)
            ub += wrap_scalar(bq - b_prev)
            b_prev = bq
            aq = HALF_PI + math.asin(min(1.0, (R0 - d) / R0))
            if ub - aq < lo:
                lo = ub - aq
                R_lo = d
            if ub + aq > hi:
                hi = ub + aq
                R_hi = d
    if hi - lo >= TWO_PI:
        return -math.pi, TWO_PI, R_lo, R_hi, dist, False
    return wrap_scalar(lo), hi - lo, R_lo, R_hi, dist, False


@numba.njit(cache=True)
def _intersect(a0, la, b0, lb, out_s, out_l):
    """Intersect two arcs; write up to two pieces into out_s/out_l and return their count."""
    if la >= TWO_PI:
        out_s[0] = b0
        out_l[0] = lb
        return 1 if lb > 0.0 else 0
    if lb >= TWO_PI:
        out_s[0] = a0
        out_l[0] = la
        return 1 if la > 0.0 else 0
    d = (b0 - a0) % TWO_PI
    if d < 0.0:
        d += TWO_PI
    k = 0
    # B as [d, d + lb] and as [d - 2 pi, d - 2 pi + lb] against A = [0, la]
    s1 = d
    e1 = min(d + lb, la)
    if e1 > s1 + 1e-12:  # pieces of zero length are the apex w = v_i (no relative motion)
        out_s[k] = wrap_scalar(a0 + s1)
        out_l[k] = e1 - s1
        k += 1
    e2 = min(d - TWO_PI + lb, la)
    if e2 > 1e-12:
        out_s[k] = a0
        out_l[k] = e2
        k += 1
    return k


@numba.njit(cache=True)
def intruder_band(rx, ry, vix, viy, V, Rp, out_s, out_l):
    """Own headings whose velocity relative to the intruder points into its collision cone.

    ``(rx, ry)``: intruder position relative to the own ship; ``(vix, viy)``: intruder velocity;
    ``V``: own speed; ``Rp``: protected radius (eq. 6). The cone of half-angle asin(Rp / R) about the
    line of sight (eq. 5) is carried into own-heading space exactly: the circle |w| = V against the
    wedge of apex v_i. Writes 0, 1 or 2 arcs and returns the count (two only when V < |v_i|).
    Inside Rp every closing heading is blocked.
    """
    R = math.hypot(rx, ry)
    if not (V > 0.0):
        return 0
    if not (R > Rp):
        if R == 0.0:
            out_s[0] = -math.pi
            out_l[0] = TWO_PI
            return 1
        beta = math.atan2(ry, rx)
        k = (vix * rx + viy * ry) / (R * V) - min(1.0, (Rp - R) / Rp)
        if k >= 1.0:
            return 0
        if k <= -1.0:
            out_s[0] = -math.pi
            out_l[0] = TWO_PI
            return 1
        c = math.acos(k)
        out_s[0] = wrap_scalar(beta - c)
        out_l[0] = 2.0 * c
        return 1
    beta = math.atan2(ry, rx)
    a = math.asin(Rp / R)
    bR = beta - a
    bL = beta + a
    # half-plane left of the right boundary: sin(theta - bR) >= k1
    k1 = (math.cos(bR) * viy - math.sin(bR) * vix) / V
    if k1 > 1.0:
        return 0
    if k1 <= -1.0:
        sA = -math.pi
        lA = TWO_PI
    else:
        s = math.asin(k1)
        sA = wrap_scalar(bR + s)
        lA = math.pi - 2.0 * s
    # half-plane right of the left boundary: sin(theta - bL) <= k2
    k2 = (math.cos(bL) * viy - math.sin(bL) * vix) / V
    if k2 < -1.0:
        return 0
    if k2 >= 1.0:
        sB = -math.pi
        lB = TWO_PI
    else:
        s = math.asin(k2)
        sB = wrap_scalar(bL + math.pi - s)
        lB = math.pi + 2.0 * s
    return _intersect(sA, lA, sB, lB, out_s, out_l)


@numba.njit(cache=True)
def _closest_within(rx, ry, wx, wy, T):
    """Minimum of |r + w t| over t in [0, T]."""
    w2 = wx * wx + wy * wy
    t = 0.0
    if w2 > 0.0:
        t = -(rx * wx + ry * wy) / w2
        if t < 0.0:
            t = 0.0
        elif t > T:
            t = T
    return math.hypot(rx + wx * t, ry + wy * t)


@numba.njit(cache=True)
def _closest_between(rx, ry, wx, wy, t0, t1):
    """Minimum of |r + w t| over t in [t0, t1] (t1 may be inf)."""
    w2 = wx * wx + wy * wy
    t = t0
    if w2 > 0.0:
        t = -(rx * wx + ry * wy) / w2
        if t < t0:
            t = t0
        elif t > t1:
            t = t1
    return math.hypot(rx + wx * t, ry + wy * t)


@numba.njit(cache=True)
def vertical_window(dz, dw, hp, T):
    """The times in [0, T] when the vertical separation |dz + dw t| is under ``hp`` (m).

    ``dz`` (m) and ``dw`` (m/s) are intruder minus own. Returns ``(ta, tb)``; ``ta > tb`` when empty.
    A constant separation under ``hp`` gives ``(0, T)``.
    """
    if dw == 0.0:
        if abs(dz) < hp:
            return 0.0, T
        return 1.0, 0.0
    t1 = (-hp - dz) / dw
    t2 = (hp - dz) / dw
    if t1 > t2:
        t1, t2 = t2, t1
    return max(t1, 0.0), min(t2, T)


@numba.njit(cache=True)
def _window_blocked(rx, ry, vix, viy, V, th, Rp, ta, tb):
    wx = vix - V * math.cos(th)
    wy = viy - V * math.sin(th)
    return _closest_between(rx, ry, wx, wy, ta, tb) < Rp


@numba.njit(cache=True)
def _circle_cuts(cx, cy, V, qx, qy, rho, cuts, n):
    """Headings th where v - V u(th) (v = (cx, cy)) is on the circle of centre q and radius rho."""
    dx = cx - qx
    dy = cy - qy
    d = math.hypot(dx, dy)
    if d == 0.0 or V == 0.0:
        return n
    k = (d * d + V * V - rho * rho) / (2.0 * V * d)
    if k > 1.0 or k < -1.0:
        return n
    a = math.acos(k)
    delta = math.atan2(dy, dx)
    cuts[n] = delta - a
    cuts[n + 1] = delta + a
    return n + 2


@numba.njit(cache=True)
def _line_cuts(cx, cy, V, ex, ey, cuts, n):
    """Headings th where v - V u(th) lies on the line through the origin along (ex, ey)."""
    nx = -ey
    ny = ex
    k = (nx * cx + ny * cy) / V
    if k > 1.0 or k < -1.0:
        return n
    a = math.acos(k)
    nu = math.atan2(ny, nx)
    cuts[n] = nu - a
    cuts[n + 1] = nu + a
    return n + 2


WINDOW_T_MIN = 1e-9  # s: `intruder_band_window` opens a window starting earlier than this now


@numba.njit(cache=True)
def intruder_band_window(rx, ry, vix, viy, V, Rp, ta, tb, out_s, out_l):
    """Own headings whose straight track comes within ``Rp`` of the intruder between times ``ta`` and ``tb``.

    The 3-D extension's band: the horizontal conflict restricted to the window of vertical conflict
    (`vertical_window`, and the look-ahead). With ``ta`` 0 and ``tb`` inf it is `intruder_band`
    (called then, so the 2-D band is unchanged). In relative-velocity space w = v_i - V u(th) the
    headings blocked in [ta, tb] are those whose w lies in the union over s in [1/tb, 1/ta] of the
    discs of centre -r s and radius Rp s: the convex hull of the two end discs, bounded by their
    circles and by the collision cone's two lines through the origin. The heading circle crosses
    that boundary at most eight times (closed forms); each piece between crossings is tested at its
    middle by the exact minimum of |r + w t| over [ta, tb]. Writes up to four arcs, returns the count.
    """
    if ta > tb or not (V > 0.0):
        return 0
    if ta < WINDOW_T_MIN:
        # a window opening within a nanosecond opens now: the end disc of centre -r / ta would
        # overflow (ta = 1e-177 gave no cuts and no blocked heading), and the track is continuous
        ta = 0.0
    R = math.hypot(rx, ry)
    if ta == 0.0 and tb == np.inf:
        return intruder_band(rx, ry, vix, viy, V, Rp, out_s, out_l)
    if ta == 0.0 and not (R > Rp):
        # inside the protected radius during a vertical conflict: the 2-D rule (closing headings)
        return intruder_band(rx, ry, vix, viy, V, Rp, out_s, out_l)
    cuts = np.empty(8)
    n = 0
    if ta > 0.0:
        n = _circle_cuts(vix, viy, V, -rx / ta, -ry / ta, Rp / ta, cuts, n)
    if tb < np.inf and tb > 0.0:
        n = _circle_cuts(vix, viy, V, -rx / tb, -ry / tb, Rp / tb, cuts, n)
    if R > Rp:
        beta = math.atan2(-ry, -rx)
        a = math.asin(Rp / R)
        n = _line_cuts(vix, viy, V, math.cos(beta - a), math.sin(beta - a), cuts, n)
        n = _line_cuts(vix, viy, V, math.cos(beta + a), math.sin(beta + a), cuts, n)
    if n == 0:
        if _window_blocked(rx, ry, vix, viy, V, 0.0, Rp, ta, tb):
            out_s[0] = -math.pi
            out_l[0] = TWO_PI
            return 1
        return 0
    c = cuts[:n]
    for q in range(n):  # wrapped, then sorted in place (insertion sort: at most eight values)
        x = wrap_scalar(c[q])
        j = q
        while j > 0 and c[j - 1] > x:
            c[j] = c[j - 1]
            j -= 1
        c[j] = x
    # pieces [c[q], c[q + 1]] and the wrap-around piece [c[n-1], c[0] + 2 pi]
    k = 0
    first_blocked = False
    start = 0.0
    open_arc = False
    for q in range(n):
        a0 = c[q]
        a1 = c[q + 1] if q + 1 < n else c[0] + TWO_PI
        if a1 - a0 <= 1e-12:
            continue
        b = _window_blocked(rx, ry, vix, viy, V, 0.5 * (a0 + a1), Rp, ta, tb)
        if b and not open_arc:
            start = a0
            open_arc = True
        elif not b and open_arc:
            if k < out_s.shape[0]:
                out_s[k] = wrap_scalar(start)
                out_l[k] = a0 - start
                k += 1
            open_arc = False
        if q == 0:
            first_blocked = b
    if open_arc:
        end = c[0] + TWO_PI
        if first_blocked and k > 0 and abs(wrap_scalar(out_s[0]) - wrap_scalar(c[0])) < 1e-15:
            # the arc that runs over the wrap joins the first one
            out_l[0] = out_l[0] + (end - start)
            out_s[0] = wrap_scalar(start)
        elif k < out_s.shape[0]:
            out_s[k] = wrap_scalar(start)
            out_l[k] = end - start
            k += 1
    if k == 1 and out_l[0] >= TWO_PI - 1e-12:
        out_s[0] = -math.pi
        out_l[0] = TWO_PI
    return k


@numba.njit(cache=True)
def miss_distance_scalar(rx, ry, wx, wy):
    """Eq. (4): closest-approach distance of the relative track if closing, else the range."""
    R = math.hypot(rx, ry)
    w2 = wx * wx + wy * wy
    closing = rx * wx + ry * wy
    if w2 == 0.0 or closing >= 0.0:
        return R
    cross = rx * wy - ry * wx
    return abs(cross) / math.sqrt(w2)


@numba.njit(cache=True)
def intruder_probability(rx, ry, wrx, wry, s, cxx, cxy, cyy, exact, R0, work):
    """P (eq. 3 or its exact form) and the sigma of eq. (6) for one intruder.

    ``(rx, ry)``: relative position, ``(wrx, wry)``: relative velocity (intruder minus own), ``s`` the
    isotropic sigma sqrt(sigma_x sigma_y), ``[[cxx, cxy], [cxy, cyy]]`` the relative-position
    covariance (read only when ``exact``; ``work`` its quadrature's scratch, ``PC_WORK_SIZE`` floats). Paper: P = 1 - Q_1(rho / s, R0 / s) at the miss distance rho of eq. (4), sigma s.
    Exact: the probability that N(m, cov) falls in the disc of radius R0, m the relative position at
    the closest approach of eq. (4) (the current one when not closing, so |m| = rho), and sigma
    det(cov)^(1/4) = sqrt(sigma_1 sigma_2) over the principal axes, which is s for an axis-aligned
    covariance. An isotropic covariance gives eq. (3) exactly; a covariance that is not finite and
    positive semi-definite falls back to the paper's P with ``s``.
    """
    if exact:
        det = cxx * cyy - cxy * cxy
        if cxx >= 0.0 and cyy >= 0.0 and det >= -1e-10 * (cxx + cyy) ** 2 and cxx + cyy < np.inf:
            se = math.sqrt(math.sqrt(max(det, 0.0)))
            w2 = wrx * wrx + wry * wry
            closing = rx * wrx + ry * wry
            if cxy == 0.0 and cxx == cyy:
                return _pc_isotropic_scalar(miss_distance_scalar(rx, ry, wrx, wry), se, R0), se
            mx = rx
            my = ry
            if w2 > 0.0 and closing < 0.0:
                t = -closing / w2
                mx = rx + wrx * t
                my = ry + wry * t
            return _pc_general_scalar(mx, my, cxx, cxy, cyy, R0, work), se
    return _pc_isotropic_scalar(miss_distance_scalar(rx, ry, wrx, wry), s, R0), s


@numba.njit(cache=True)
def yielded_radius(Rp, R0, give):
    """Intruder band radius after giving up ``give`` in [0, 2] of its margin (the squeeze rule).

    ``give`` 0 keeps Rp, 1 takes it down to R0 (the probability growth of eq. 6 given up first), 2 to 0.
    """
    if give <= 0.0:
        return Rp
    if give <= 1.0:
        return Rp - give * (Rp - R0)
    return R0 * max(0.0, 2.0 - give)


# ---------------------------------------------------------------- kinematic bands (a turn-rate limit)
# DAIDALUS's kinematic horizontal direction bands (vendor/daidalus C++/src/DaidalusDirBands.cpp,
# `trajectory`: a turn at the turn rate, or at the rate of the bank angle, `ProjectedKinematics::turn`;
# C++/src/DaidalusIntegerBands.cpp, `CD_future_traj` and `kinematic_first_los_step`): a direction is
# blocked when the path that turns at the rate limit from the current direction to it and then flies
# straight loses separation, during the turn or after it.
KIN_STEP = math.radians(0.5)  # heading grid of the kinematic bands (rad); DAIDALUS's default step is 1 deg
KIN_TURN_STEP = math.radians(0.25)  # angle turned between the samples of the turn (rad)
KIN_REFINE = 14  # bisection steps on each band edge: KIN_STEP / 2^14, about 5e-7 rad
KIN_MAX_ARCS = 4  # more pieces are merged across their smallest gaps (blocking more, never less)
# The roll-in (``a_kin`` > 0, DGC's turn_accel_limit): the turn rate ramps from 0 at a_kin (rad/s^2)
# to r_max, then holds it. The ramp's displacement has no elementary closed form (a Fresnel
# integral): composite 4-point Gauss-Legendre over panels of at most KIN_RAMP_PANEL rad of heading.
KIN_RAMP_PANEL = 0.05  # rad of heading per panel: the error is below 1e-9 m at any speed of the tests
_GL_X = np.array([-0.8611363115940526, -0.3399810435848563, 0.3399810435848563, 0.8611363115940526])
_GL_W = np.array([0.3478548451374538, 0.6521451548625461, 0.6521451548625461, 0.3478548451374538])


@numba.njit(cache=True)
def _turn_offset(V, phi, r, t):
    """Displacement (m) after turning at the signed rate ``r`` (rad/s, > 0 left) for ``t`` s from heading ``phi``."""
    if r == 0.0:
        return V * t * math.cos(phi), V * t * math.sin(phi)
    a = phi + r * t
    return V / r * (math.sin(a) - math.sin(phi)), V / r * (math.cos(phi) - math.cos(a))


@numba.njit(cache=True)
def _ramp_integral(V, phi, s, a, t0, t1, w0=0.0):
    """Displacement (m) over [t0, t1] (0 <= t0 <= t1 within the ramp) of the heading
    phi + s (w0 t + a t^2 / 2): the ramp from the rate s w0 (w0 = 0: wings level)."""
    if t1 <= t0:
        return 0.0, 0.0
    n = max(1, int(math.ceil((abs(w0) * (t1 - t0) + 0.5 * a * (t1 * t1 - t0 * t0)) / KIN_RAMP_PANEL)))
    h = (t1 - t0) / n
    dx = 0.0
    dy = 0.0
    for j in range(n):
        c = t0 + (j + 0.5) * h
        for q in range(4):
            u = c + 0.5 * h * _GL_X[q]
            th = phi + s * (w0 * u + 0.5 * a * u * u)
            dx += _GL_W[q] * math.cos(th)
            dy += _GL_W[q] * math.sin(th)
    return 0.5 * h * V * dx, 0.5 * h * V * dy


@numba.njit(cache=True)
def _kin_w0(r, r0, w):
    """The current turn rate ``r0`` (rad/s, > 0 left) along the turn of sign ``r``, clipped to [-w, w]."""
    w0 = r0 if r > 0.0 else -r0
    return min(max(w0, -w), w)


@numba.njit(cache=True)
def _kin_time(D, r_max, a, w0=0.0):
    """Time (s) the turn that ramps its rate at ``a`` (rad/s^2; 0: at once) from ``w0`` (rad/s along
    the turn, in [-r_max, r_max]; < 0 turning the other way) to ``r_max`` takes to turn by D >= 0 rad.

    From w0 < 0 the heading first swings the other way and comes back: the later root. D = 0 is
    the straight at once (0 s), as for the turn at once."""
    if not (a > 0.0):
        return D / r_max
    if w0 == 0.0:
        T = r_max / a
        if D <= 0.5 * r_max * T:
            return math.sqrt(2.0 * D / a)
        return D / r_max + 0.5 * T
    if D <= 0.0:
        return 0.0
    T = (r_max - w0) / a
    gT = w0 * T + 0.5 * a * T * T
    if D <= gT:
        return (math.sqrt(w0 * w0 + 2.0 * a * D) - w0) / a
    return T + (D - gT) / r_max


@numba.njit(cache=True)
def _ramped_offset(V, phi, r, a, t, r0=0.0):
    """Displacement (m) after ``t`` s of the turn towards the sign of ``r`` (|r| = r_max) whose rate
    ramps from the current rate ``r0`` (rad/s, > 0 left; 0 wings level) at ``a`` rad/s^2 to r_max
    (the roll-in), then holds it; `_turn_offset` for a = 0."""
    if not (a > 0.0):
        return _turn_offset(V, phi, r, t)
    s = 1.0 if r > 0.0 else -1.0
    w = abs(r)
    w0 = _kin_w0(r, r0, w)
    if w0 == 0.0:
        T = w / a
        if t <= T:
            return _ramp_integral(V, phi, s, a, 0.0, t)
        ex, ey = _ramp_integral(V, phi, s, a, 0.0, T)
        fx, fy = _turn_offset(V, phi + s * 0.5 * w * T, r, t - T)
        return ex + fx, ey + fy
    T = (w - w0) / a
    if t <= T:
        return _ramp_integral(V, phi, s, a, 0.0, t, w0)
    ex, ey = _ramp_integral(V, phi, s, a, 0.0, T, w0)
    fx, fy = _turn_offset(V, phi + s * (w0 * T + 0.5 * a * T * T), r, t - T)
    return ex + fx, ey + fy


@numba.njit(cache=True)
def _ramped_heading(phi, r, a, t, r0=0.0):
    """Heading (rad) after ``t`` s of the ramped turn of `_ramped_offset`."""
    if not (a > 0.0):
        return phi + r * t
    s = 1.0 if r > 0.0 else -1.0
    w = abs(r)
    w0 = _kin_w0(r, r0, w)
    T = (w - w0) / a
    if t <= T:
        return phi + s * (w0 * t + 0.5 * a * t * t)
    return phi + s * (w0 * T + 0.5 * a * T * T) + r * (t - T)


@numba.njit(cache=True)
def _kin_swing(D, w, a, w0):
    """(samples, duration s) of the swing the other way that a turn by D > 0 from the rate w0 < 0
    makes before its heading comes back (none: (0, 0.0)): sampled every `KIN_TURN_STEP` of heading."""
    if not (a > 0.0) or not (w0 < 0.0) or not (D > 0.0):
        return 0, 0.0
    return max(1, int(math.ceil(w0 * w0 / a / KIN_TURN_STEP))), -2.0 * w0 / a


@numba.njit(cache=True)
def _kin_separation(is_poly, rx, ry, vix, viy, Rb, px, py, xs, ys, dx, dy, t):
    """Separation left (m, < 0: lost) with the own ship displaced by (dx, dy) at time t (s): from the
    intruder predicted at constant velocity (``rx, ry`` relative, ``vix, viy`` its velocity) less Rb,
    or from the zone's boundary less Rb (negative inside)."""
    if is_poly:
        qx = px + dx
        qy = py + dy
        d, _, _ = distance_kernel(qx, qy, xs, ys)
        if inside_kernel(qx, qy, xs, ys):
            return -d - Rb
        return d - Rb
    return math.hypot(rx + vix * t - dx, ry + viy * t - dy) - Rb


@numba.njit(cache=True)
def _kin_first_los(is_poly, rx, ry, vix, viy, Rb, px, py, xs, ys, V, phi, r, a=0.0, r0=0.0):
    """First time (s) at which the turn at the signed rate ``r`` through pi loses separation (inf: never);
    with ``a`` > 0 the turn's rate ramps from the current rate ``r0`` at ``a`` (rad/s^2) to |r| first
    (`_ramped_offset`), its swing the other way (from a rate of the other sign) sampled too."""
    w = abs(r)
    n = int(math.ceil(math.pi / KIN_TURN_STEP))
    h = math.pi / n / w
    w0 = _kin_w0(r, r0, w) if a > 0.0 else 0.0
    nz, tz = _kin_swing(math.pi, w, a, w0)
    t_prev = 0.0
    for k in range(1, nz + n + 1):
        if not (a > 0.0):
            t = k * h
        elif k <= nz:
            t = tz * k / nz
        else:
            t = _kin_time((k - nz) * math.pi / n, w, a, w0)
        dx, dy = _ramped_offset(V, phi, r, a, t, r0)
        if _kin_separation(is_poly, rx, ry, vix, viy, Rb, px, py, xs, ys, dx, dy, t) < 0.0:
            lo = t - h if not (a > 0.0) else t_prev
            hi = t
            for _ in range(KIN_REFINE):
                mid = 0.5 * (lo + hi)
                dx, dy = _ramped_offset(V, phi, r, a, mid, r0)
                if _kin_separation(is_poly, rx, ry, vix, viy, Rb, px, py, xs, ys, dx, dy, mid) < 0.0:
                    hi = mid
                else:
                    lo = mid
            return hi
        t_prev = t
    return np.inf


@numba.njit(cache=True)
def _kin_blocked(is_poly, delta, rx, ry, vix, viy, Rb, px, py, xs, ys, V, phi, r_max, t_left, t_right, a=0.0,
                 r0=0.0):
    """Whether the heading phi + delta is blocked: the turn of ``delta`` (rad, > 0 left) at ``r_max``
    (its rate ramped from 0 at ``a`` rad/s^2 first when ``a`` > 0) loses separation (its first loss
    ``t_left``/``t_right``), or the straight after it does (an intruder's closest approach; a zone's
    band of eqs. 7-8 from the turned position). ``r0``: the current turn rate the ramp starts from."""
    if r0 == 0.0:
        t1 = _kin_time(abs(delta), r_max, a)
    else:
        t1 = _kin_time(abs(delta), r_max, a, _kin_w0(1.0 if delta > 0.0 else -1.0, r0, r_max) if a > 0.0 else 0.0)
    if t1 >= (t_left if delta > 0.0 else t_right):
        return True
    if r0 == 0.0:
        dx, dy = _ramped_offset(V, phi, math.copysign(r_max, delta), a, t1)
    else:
        dx, dy = _ramped_offset(V, phi, r_max if delta > 0.0 else -r_max, a, t1, r0)
    th = phi + delta
    if is_poly:
        start, length, _, _, _, inside = polygon_band(px + dx, py + dy, xs, ys, Rb)
        return inside or contains_kernel(start, length, th)
    return _closest_within(rx + vix * t1 - dx, ry + viy * t1 - dy, vix - V * math.cos(th), viy - V * math.sin(th),
                           np.inf) < Rb


@numba.njit(cache=True)
def kinematic_band(is_poly, rx, ry, vix, viy, Rb, px, py, xs, ys, V, phi, r_max, out_s, out_l, a_kin=0.0,
                   r0_kin=0.0):
    """Own headings blocked for a vehicle that turns at most at ``r_max`` (rad/s): the kinematic band.

    Heading phi + delta (delta in [-pi, pi], > 0 left) is blocked when the path that turns at r_max
    from ``phi`` by delta, the shorter way, and then flies straight loses separation, during the turn
    or after it (DAIDALUS's kinematic direction bands, `_kin_blocked`). Against an intruder
    (``is_poly`` False; ``rx, ry`` its position relative to the own ship, ``vix, viy`` its velocity,
    flown at constant velocity, ``Rb`` its band radius); against a zone (``is_poly`` True; the own
    position ``px, py``, the polygon ``xs, ys``, ``Rb`` = R0). With delta 0 the straight is the
    instantaneous band's (`intruder_band`, `polygon_band`). Sampled every `KIN_STEP` with every edge
    bisected to `KIN_STEP` / 2^`KIN_REFINE`, the turn every `KIN_TURN_STEP`: a blocked piece
    narrower than the step may be missed. Writes up to `KIN_MAX_ARCS` arcs (start, length) and
    returns the count. ``a_kin`` > 0 (rad/s^2): the roll-in, the turn's rate ramps from 0 at a_kin to
    r_max before it holds r_max (`_ramped_offset`); 0 the turn at r_max at once. ``r0_kin`` (rad/s,
    > 0 left; read with a_kin > 0): the vehicle's current turn rate, from which the ramp starts (0:
    wings level); from a rate of the other sign the ramp first passes through zero (a reversal).
    """
    if not (a_kin > 0.0):
        r0_kin = 0.0
    if not (V > 0.0) or not (r_max > 0.0):
        return 0
    t_left = _kin_first_los(is_poly, rx, ry, vix, viy, Rb, px, py, xs, ys, V, phi, r_max, a_kin, r0_kin)
    t_right = _kin_first_los(is_poly, rx, ry, vix, viy, Rb, px, py, xs, ys, V, phi, -r_max, a_kin, r0_kin)
    m = int(round(TWO_PI / KIN_STEP))
    h = TWO_PI / m
    rs = np.empty(m + 2)
    re = np.empty(m + 2)
    nr = 0
    prev = _kin_blocked(is_poly, -math.pi, rx, ry, vix, viy, Rb, px, py, xs, ys, V, phi, r_max, t_left, t_right, a_kin,
                        r0_kin)
    start = -math.pi
    for k in range(1, m + 1):
        d = -math.pi + k * h
        if k == m:
            d = math.pi
        b = _kin_blocked(is_poly, d, rx, ry, vix, viy, Rb, px, py, xs, ys, V, phi, r_max, t_left, t_right, a_kin,
                         r0_kin)
        if b == prev:
            continue
        lo = d - h
        hi = d
        for _ in range(KIN_REFINE):
            mid = 0.5 * (lo + hi)
            if _kin_blocked(is_poly, mid, rx, ry, vix, viy, Rb, px, py, xs, ys, V, phi, r_max, t_left,
                            t_right, a_kin, r0_kin) == prev:
                lo = mid
            else:
                hi = mid
        edge = 0.5 * (lo + hi)
        if b:
            start = edge
        else:
            rs[nr] = start
            re[nr] = edge
            nr += 1
        prev = b
    if prev:
        rs[nr] = start
        re[nr] = math.pi
        nr += 1
    if nr == 0:
        return 0
    if nr == 1 and rs[0] <= -math.pi and re[0] >= math.pi:
        out_s[0] = -math.pi
        out_l[0] = TWO_PI
        return 1
    if nr > 1 and rs[0] <= -math.pi and re[nr - 1] >= math.pi:  # a piece over delta = pi
        rs[0] = rs[nr - 1] - TWO_PI
        nr -= 1
    while nr > KIN_MAX_ARCS:  # merge across the smallest gap
        best = 0
        bg = np.inf
        for q in range(nr - 1):
            if rs[q + 1] - re[q] < bg:
                bg = rs[q + 1] - re[q]
                best = q
        re[best] = re[best + 1]
        for q in range(best + 1, nr - 1):
            rs[q] = rs[q + 1]
            re[q] = re[q + 1]
        nr -= 1
    for q in range(nr):
        out_s[q] = wrap_scalar(phi + rs[q])
        out_l[q] = re[q] - rs[q]
    return nr


@numba.njit(cache=True)
def _kin_path_clearance(rx, ry, vix, viy, Rb, V, phi, r_max, delta, t_end, a=0.0, r0=0.0):
    """Least distance (m) to the intruder over [0, t_end] along the turn of delta at r_max (ramped at
    ``a`` rad/s^2 from the current rate ``r0`` first when ``a`` > 0) then the straight."""
    r = math.copysign(r_max, delta) if r0 == 0.0 else (r_max if delta > 0.0 else -r_max)
    w0 = _kin_w0(r, r0, r_max) if a > 0.0 else 0.0
    t1 = min(_kin_time(abs(delta), r_max, a, w0), t_end)
    n = int(math.ceil(abs(delta) / KIN_TURN_STEP))
    nz, tz = _kin_swing(abs(delta), r_max, a, w0)
    best = math.hypot(rx, ry)
    for k in range(1, nz + n + 1):
        if not (a > 0.0):
            t = t1 * k / n
        elif k <= nz:
            t = min(tz * k / nz, t1)
        else:
            t = min(_kin_time(abs(delta) * (k - nz) / n, r_max, a, w0), t1)
        dx, dy = _ramped_offset(V, phi, r, a, t, r0)
        best = min(best, math.hypot(rx + vix * t - dx, ry + viy * t - dy))
    if t_end > t1:
        dx, dy = _ramped_offset(V, phi, r, a, t1, r0)
        th = phi + delta
        best = min(best, _closest_within(rx + vix * t1 - dx, ry + viy * t1 - dy, vix - V * math.cos(th),
                                         viy - V * math.sin(th), t_end - t1))
    return best


@numba.njit(cache=True)
def _straight_reach(X0, y0, wx, wy, Rb):
    """Sup over s >= 0 of X0 + wx s + sqrt(Rb^2 - (y0 + wy s)^2) while |y0 + wy s| < Rb (``0 <= y0 < Rb``,
    ``wy >= 0``): the farthest point of the x-axis that the disc of radius Rb about the straight
    (x0 + wx s, y0 + wy s) of `turn_recognition_range` covers (inf: it covers the x-axis for ever). The
    function is concave in s; its stationary point is where y = Rb wx / |w|."""
    if not (wy > 1e-12):
        if wx > 0.0:
            return np.inf
        return X0 + math.sqrt(Rb * Rb - y0 * y0)
    s_end = (Rb - y0) / wy
    s = (Rb * wx / math.hypot(wx, wy) - y0) / wy
    s = min(max(s, 0.0), s_end)
    y = min(y0 + wy * s, Rb)
    return X0 + wx * s + math.sqrt(max(Rb * Rb - y * y, 0.0))


@numba.njit(cache=True)
def turn_recognition_range(V, Vi, Rb, r_max, a=0.0):
    """Least initial range (m) of a head-on encounter from which a turn keeps the separation Rb.

    The own ship flies at ``V`` (m/s) from the origin along +x, the intruder at ``Vi`` (m/s) straight at
    it along the x-axis from range R. The own ship turns (either way, by symmetry to the left) at
    ``r_max`` (rad/s), its rate first ramped from wings level at ``a`` rad/s^2 (the roll-in, 0: at
    once), by some d in (0, pi], then flies straight. In the intruder's frame the own path is
    m(t) = p(t) + (Vi t, 0), whose lateral offset p_y(t) grows monotonically (d <= pi), so the
    intruder's start (R, 0) is kept Rb away for ever exactly when R is beyond the farthest point of
    the x-axis covered by the discs of radius Rb about m(t): sup over t with p_y(t) < Rb of
    m_x(t) + sqrt(Rb^2 - p_y(t)^2). The range returned is the least of that over d: the turn is
    sampled every `KIN_TURN_STEP` of heading (each sample a candidate end of the turn, the straight
    after it in closed form, `_straight_reach`), the crossing of p_y = Rb bisected; the samples between
    miss the supremum by at most (V + Vi) times the time between them (a few metres at airliner-free
    speeds). inf when no turn clears (an intruder faster than the own ship that it cannot outturn)."""
    if not (V > 0.0) or not (r_max > 0.0) or not (Rb > 0.0):
        return np.inf
    n = int(math.ceil(math.pi / KIN_TURN_STEP))
    x = 0.0
    y = 0.0
    t = 0.0
    head = 0.0
    T = r_max / a if a > 0.0 else 0.0
    reach = Rb  # the disc about the start covers up to Rb
    best = _straight_reach(0.0, 0.0, V + Vi, 0.0, Rb)  # d = 0: the straight at once
    for k in range(1, n + 1):
        D = k * math.pi / n
        t1 = _kin_time(D, r_max, a)
        if a > 0.0 and t < T:  # the ramp's part of [t, t1], then the arc's
            te = min(t1, T)
            ex, ey = _ramp_integral(V, 0.0, 1.0, a, t, te)
            fx, fy = _turn_offset(V, 0.5 * a * te * te, r_max, t1 - te) if t1 > te else (0.0, 0.0)
            nx, ny = x + ex + fx, y + ey + fy
        else:
            ex, ey = _turn_offset(V, head, r_max, t1 - t)
            nx, ny = x + ex, y + ey
        if ny >= Rb:  # laterally clear during this piece of the turn: bisect the crossing
            lo = t
            hi = t1
            for _ in range(30):
                mid = 0.5 * (lo + hi)
                _, my = _ramped_offset(V, 0.0, r_max, a, mid)
                if my >= Rb:
                    hi = mid
                else:
                    lo = mid
            cx, _ = _ramped_offset(V, 0.0, r_max, a, hi)
            reach = max(reach, cx + Vi * hi)
            return min(best, reach)  # every later end of the turn has this turn's reach
        x, y, t, head = nx, ny, t1, D
        reach = max(reach, x + Vi * t + math.sqrt(Rb * Rb - y * y))
        best = min(best, max(reach, _straight_reach(x + Vi * t, y, V * math.cos(D) + Vi, V * math.sin(D), Rb)))
    return best


@numba.njit(cache=True)
def _covers_circle(b_s, b_l, n):
    """Whether the ``n`` arcs (start, length) cover every heading."""
    if n == 0:
        return False
    o = np.zeros(n, dtype=np.int64)
    _, m_l, _, _ = union_kernel(b_s[:n], b_l[:n], o, o, n)
    for c in range(m_l.shape[0]):
        if m_l[c] >= TWO_PI:
            return True
    return False


@numba.njit(cache=True)
def _append_kin_band(rx, ry, vix, viy, vx, vy, step, R0, V, phi, r_max, a, r0, b_s, b_l, nb):
    """The R0 kinematic band of an intruder after ``step`` s of the own ship at (vx, vy), appended to b_s/b_l
    from nb: (number of arcs, new nb); (-1, nb) when it is then within R0 (no band is planned from inside)."""
    qx = rx + (vix - vx) * step
    qy = ry + (viy - vy) * step
    if not (math.hypot(qx, qy) > R0):
        return -1, nb
    tmp_s = np.empty(KIN_MAX_ARCS)
    tmp_l = np.empty(KIN_MAX_ARCS)
    no_xy = np.empty(0)
    k = kinematic_band(False, qx, qy, vix, viy, R0, 0.0, 0.0, no_xy, no_xy, V, phi, r_max, tmp_s, tmp_l, a, r0)
    for q in range(k):
        b_s[nb + q] = tmp_s[q]
        b_l[nb + q] = tmp_l[q]
    return k, nb + k


@numba.njit(cache=True)
def joint_recognition(rx, ry, vix, viy, rec, V, phi, R0, r_max, a, r0, step):
    """Intruders to recognise together because one more step would leave no turn that clears them all.

    ``rx``, ``ry``, ``vix``, ``viy`` (N) are the intruders' positions relative to the own ship and their
    velocities, ``rec`` (N) whether each is recognised already. The candidates are the intruders not
    recognised whose range is closing. After ``step`` s more of the own ship flying straight at ``V``
    along ``phi`` and every intruder at its velocity, the kinematic band (`kinematic_band`: the turn at
    ``r_max``, ramped at ``a`` from the own turn rate ``r0``, then the straight) of radius ``R0`` is
    taken for each recognised intruder and each candidate. When the recognised ones' bands leave a
    heading free and the candidates' bands close the last of them, the decision now is the last one from
    which some turn keeps R0 from all of them: every candidate whose band blocks a heading is returned
    (a bool array of N), to be recognised now. Otherwise none (with one intruder this never fires before
    `turn_recognition_range`, whose head-on case is the same condition one step earlier; an intruder
    recognised already within R0 also returns none: no turn is planned from inside)."""
    N = rx.shape[0]
    out = np.zeros(N, dtype=np.bool_)
    vx = V * math.cos(phi)
    vy = V * math.sin(phi)
    n_cand = 0
    n_all = 0
    for i in range(N):
        if rec[i] or rx[i] * (vix[i] - vx) + ry[i] * (viy[i] - vy) < 0.0:
            n_all += 1
            if not rec[i]:
                n_cand += 1
    if n_cand == 0 or n_all < 2:
        return out
    b_s = np.empty(KIN_MAX_ARCS * n_all)
    b_l = np.empty(KIN_MAX_ARCS * n_all)
    nb = 0
    for i in range(N):  # the recognised first: their bands alone must leave a heading
        if rec[i]:
            k, nb = _append_kin_band(rx[i], ry[i], vix[i], viy[i], vx, vy, step, R0, V, phi, r_max, a, r0, b_s, b_l, nb)
            if k < 0:
                return out
    if _covers_circle(b_s, b_l, nb):
        return out
    for i in range(N):
        if not rec[i] and rx[i] * (vix[i] - vx) + ry[i] * (viy[i] - vy) < 0.0:
            k, nb = _append_kin_band(rx[i], ry[i], vix[i], viy[i], vx, vy, step, R0, V, phi, r_max, a, r0, b_s, b_l, nb)
            out[i] = k != 0  # k < 0: within R0 after the step, nothing clears it
    if not _covers_circle(b_s, b_l, nb):
        out[:] = False
    return out


@numba.njit(cache=True)
def _intruder_bands(px, py, V, phi, theta_way, R_way, int_pos, int_vel, o_rec, o_Rp, R0, capture_radius, give,
                    b_s, b_l, b_o, o_Rb, o_clear, o_inside, o_ahead, tmp_s, tmp_l, o_ta, o_tb, r_kin=0.0, a_kin=0.0,
                    r0_kin=0.0):
    """Bands of the recognised intruders with band radius `yielded_radius` (Rp for ``give`` 0).

    Writes from index 0 of b_s/b_l/b_o and the intruders' entries of the per-object arrays; returns
    the number of bands. ``o_ta``/``o_tb`` are each intruder's window of vertical conflict (s): 0 and
    inf in 2-D (the paper's band); an empty window (ta > tb) blocks nothing (`intruder_band_window`).
    ``r_kin`` > 0 (rad/s): the 2-D bands are the kinematic bands of that turn-rate limit
    (`kinematic_band`; an intruder within its band radius keeps the instantaneous band), with the
    roll-in ``a_kin`` (rad/s^2; 0 none) from the current turn rate ``r0_kin`` (rad/s).
    """
    ux = math.cos(theta_way) * V
    uy = math.sin(theta_way) * V
    nb = 0
    for i in range(int_pos.shape[0]):
        if not o_rec[i]:
            continue
        rx = int_pos[i, 0] - px
        ry = int_pos[i, 1] - py
        vix = int_vel[i, 0]
        viy = int_vel[i, 1]
        R = math.hypot(rx, ry)
        Rb = yielded_radius(o_Rp[i], R0, give)
        o_Rb[i] = Rb
        o_clear[i] = R - Rb
        o_inside[i] = R <= Rb
        o_ahead[i] = False
        ta = o_ta[i]
        tb = o_tb[i]
        windowed = not (ta == 0.0 and tb == np.inf)
        if windowed:
            k = intruder_band_window(rx, ry, vix, viy, V, Rb, ta, tb, tmp_s, tmp_l)
            if ta > tb:
                o_clear[i] = np.inf  # vertically clear over the look-ahead: no object to escape from
                o_inside[i] = False
        elif r_kin > 0.0 and R > Rb:
            no_xy = np.empty(0)  # no polygon: the kinematic band of an intruder
            k = kinematic_band(False, rx, ry, vix, viy, Rb, px, py, no_xy, no_xy, V, phi, r_kin, tmp_s, tmp_l, a_kin,
                               r0_kin)
        else:
            k = intruder_band(rx, ry, vix, viy, V, Rb, tmp_s, tmp_l)
        for q in range(k):
            if contains_kernel(tmp_s[q], tmp_l[q], phi):
                o_ahead[i] = True
        # an intruder whose band holds the waypoint bearing but that is not met before the
        # waypoint is reached does not block it (interpretation note)
        blocks = False
        for q in range(k):
            if contains_kernel(tmp_s[q], tmp_l[q], theta_way):
                blocks = True
        if blocks and V > 0.0:
            if windowed:
                t_way = min(tb, max(0.0, R_way - capture_radius) / V)
                dmin = _closest_between(rx, ry, vix - ux, viy - uy, ta, t_way) if ta <= t_way else np.inf
            elif r_kin > 0.0 and R > Rb:  # along the turn to the waypoint bearing and the straight after it
                dmin = _kin_path_clearance(rx, ry, vix, viy, Rb, V, phi, r_kin, wrap_scalar(theta_way - phi),
                                           max(0.0, R_way - capture_radius) / V, a_kin, r0_kin)
            else:
                dmin = _closest_within(rx, ry, vix - ux, viy - uy, max(0.0, R_way - capture_radius) / V)
            if dmin > Rb:
                k = 0
        for q in range(k):
            b_s[nb] = tmp_s[q]
            b_l[nb] = tmp_l[q]
            b_o[nb] = i
            nb += 1
    return nb


@numba.njit(cache=True)
def collect_bands(px, py, phi, V, wx, wy, poly_x, poly_y, poly_off, poly_rc,
                  int_pos, int_vel, int_s, int_cov, exact, int_rc, R0, capture_radius, int_vert, own_vert,
                  rec_time=0.0, r_kin=0.0, a_kin=0.0, r0_kin=0.0, rec_turn=0.0, rec_turn_a=0.0, rec_joint=0.0):
    """Bands of all recognised objects (Algorithm 1, lines 1-14).

    Returns arrays over bands (start, length, owner; the intruders' bands first) and over objects
    (R at the right edge, R at the left edge, band radius, clearance, recognised, P, Rp,
    inside-the-band-radius flag, band-holds-the-current-heading flag), the number of intruder
    bands and each intruder's window of vertical conflict (start, end; s). ``int_cov`` (N, 2, 2) is
    read when ``exact`` (an array with fewer rows: the sigmas alone). ``int_vert`` (N, 3) holds each
    intruder's [altitude, vertical speed, sigma_z] and ``own_vert`` [altitude, vertical speed, h0,
    look-ahead] in 3-D; an ``int_vert`` with fewer rows is the paper's 2-D case. ``rec_time`` (s),
    when positive, also recognises an intruder beyond ``int_rc`` whose closest horizontal approach
    is at most that far ahead (recognition by time, as DAIDALUS's look-ahead). ``r_kin`` > 0 (rad/s):
    the 2-D bands of the intruders and the zones are the kinematic bands of that turn-rate limit
    (`kinematic_band`), with the roll-in ``a_kin`` (rad/s^2; 0 none) from the own current turn rate
    ``r0_kin`` (rad/s); 0 the instantaneous bands of the paper. ``rec_turn`` > 0 (rad/s): recognition
    from the turn, an intruder beyond ``int_rc`` whose range is closing is also recognised within
    `turn_recognition_range` of the own speed, its perceived speed, R0, the turn-rate limit
    ``rec_turn`` and the roll-in ``rec_turn_a`` (rad/s^2; 0 none). ``rec_joint`` > 0 (s, the decision
    step; with ``rec_turn``): joint recognition, the closing intruders whose R0 kinematic bands, with
    those of the intruders recognised, would close every heading after ``rec_joint`` s more are
    recognised too (`joint_recognition`, the roll-in ``rec_turn_a`` from ``r0_kin``).
    """
    N = int_pos.shape[0]
    J = poly_off.shape[0] - 1
    M = N + J
    nbuf = 4 * N + (KIN_MAX_ARCS * J if r_kin > 0.0 else J)
    # the per-object arrays are slices of three allocations (one per dtype), not fifteen
    fb = np.empty(2 * nbuf + 4 * M + 4 * N + 8)
    b_s = fb[:nbuf]
    b_l = fb[nbuf:2 * nbuf]
    f = 2 * nbuf
    o_Rlo = fb[f:f + M]
    o_Rhi = fb[f + M:f + 2 * M]
    o_Rb = fb[f + 2 * M:f + 3 * M]
    o_clear = fb[f + 3 * M:f + 4 * M]
    f += 4 * M
    o_P = fb[f:f + N]
    o_Rp = fb[f + N:f + 2 * N]
    o_ta = fb[f + 2 * N:f + 3 * N]
    o_tb = fb[f + 3 * N:f + 4 * N]
    f += 4 * N
    tmp_s = fb[f:f + 4]
    tmp_l = fb[f + 4:f + 8]
    fb[2 * nbuf:f] = 0.0
    o_clear[:] = np.inf
    o_tb[:] = np.inf
    b_o = np.empty(nbuf, dtype=np.int64)
    bb = np.zeros(3 * M, dtype=np.bool_)
    o_rec = bb[:M]
    o_inside = bb[M:2 * M]
    o_ahead = bb[2 * M:]  # the band holds the current heading
    three_d = int_vert.shape[0] == N and N > 0
    theta_way = math.atan2(wy - py, wx - px)
    R_way = math.hypot(wx - px, wy - py)
    use_cov = exact and int_cov.shape[0] == N
    work = np.empty(PC_WORK_SIZE if use_cov else 0)
    for i in range(N):  # recognition
        rx = int_pos[i, 0] - px
        ry = int_pos[i, 1] - py
        R = math.hypot(rx, ry)
        if not (R < int_rc):
            if not (rec_time > 0.0) and not (rec_turn > 0.0):
                continue
            qx = int_vel[i, 0] - V * math.cos(phi)
            qy = int_vel[i, 1] - V * math.sin(phi)
            q2 = qx * qx + qy * qy
            rq = rx * qx + ry * qy
            by_time = rec_time > 0.0 and q2 > 0.0 and rq < 0.0 and -rq / q2 <= rec_time
            if not by_time and not (rec_turn > 0.0 and rq < 0.0 and R < turn_recognition_range(
                    V, math.hypot(int_vel[i, 0], int_vel[i, 1]), R0, rec_turn, rec_turn_a)):
                continue
        o_rec[i] = True
    if rec_turn > 0.0 and rec_joint > 0.0 and N > 1:
        joint = joint_recognition(int_pos[:, 0] - px, int_pos[:, 1] - py, int_vel[:, 0].copy(),
                                  int_vel[:, 1].copy(), o_rec[:N].copy(), V, phi, R0, rec_turn, rec_turn_a, r0_kin,
                                  rec_joint)
        for i in range(N):
            if joint[i]:
                o_rec[i] = True
    for i in range(N):
        if not o_rec[i]:
            continue
        rx = int_pos[i, 0] - px
        ry = int_pos[i, 1] - py
        R = math.hypot(rx, ry)
        s = int_s[i]
        if not (s >= 0.0 and s < np.inf):
            s = 0.0  # an unknown uncertainty: the position estimate alone, Rp = R0
        # relative velocity of the intruder seen from the own ship holding its current heading
        wrx = int_vel[i, 0] - V * math.cos(phi)
        wry = int_vel[i, 1] - V * math.sin(phi)
        cxx = cxy = cyy = 0.0
        if use_cov:
            cxx = int_cov[i, 0, 0]
            cxy = 0.5 * (int_cov[i, 0, 1] + int_cov[i, 1, 0])
            cyy = int_cov[i, 1, 1]
        P, s_p = intruder_probability(rx, ry, wrx, wry, s, cxx, cxy, cyy, use_cov, R0, work)
        if three_d:
            # the cylinder: P(|dz(t*) + e_z| < h0) at the closest horizontal approach t*, and the
            # vertical window of conflict with h0 grown by 3 sigma_z P as Rp is by eq. (6)
            dz = int_vert[i, 0] - own_vert[0]
            dw = int_vert[i, 1] - own_vert[1]
            sz = int_vert[i, 2]
            if not (sz >= 0.0 and sz < np.inf):
                sz = 0.0
            w2 = wrx * wrx + wry * wry
            rw = rx * wrx + ry * wry
            tc = -rw / w2 if (w2 > 0.0 and rw < 0.0) else 0.0
            P = P * _pc_vertical_scalar(dz + dw * tc, sz, own_vert[2])
            o_ta[i], o_tb[i] = vertical_window(dz, dw, own_vert[2] + 3.0 * sz * P, own_vert[3])
        o_P[i] = P
        o_Rp[i] = R0 + 3.0 * s_p * P
        o_Rlo[i] = R
        o_Rhi[i] = R
    nb = _intruder_bands(px, py, V, phi, theta_way, R_way, int_pos, int_vel, o_rec, o_Rp, R0, capture_radius, 0.0,
                         b_s, b_l, b_o, o_Rb, o_clear, o_inside, o_ahead, tmp_s, tmp_l, o_ta, o_tb, r_kin, a_kin,
                         r0_kin)
    nb_int = nb
    for j in range(J):
        xs = poly_x[poly_off[j]:poly_off[j + 1]]
        ys = poly_y[poly_off[j]:poly_off[j + 1]]
        # Table 1's R_RC,j = 3 r_j falls under R0 for an obstacle smaller than R0 / 3, which would then
        # be seen only once separation is lost: the range is never taken below 2 R0
        d_near, _, _ = distance_kernel(px, py, xs, ys)
        if not (d_near < max(poly_rc[j], 2.0 * R0)) and not inside_kernel(px, py, xs, ys):
            continue  # not recognised: its band is not needed
        start, length, Rlo, Rhi, dist, inside = polygon_band(px, py, xs, ys, R0)
        o = N + j
        o_rec[o] = True
        o_Rlo[o] = Rlo
        o_Rhi[o] = Rhi
        o_Rb[o] = R0
        o_clear[o] = dist - R0
        o_inside[o] = inside or dist <= R0
        o_ahead[o] = contains_kernel(start, length, phi)
        if not inside and R_way + capture_radius < dist - R0:
            continue
        if r_kin > 0.0 and not (inside or dist <= R0):
            k = kinematic_band(True, 0.0, 0.0, 0.0, 0.0, R0, px, py, xs, ys, V, phi, r_kin, tmp_s, tmp_l, a_kin,
                               r0_kin)
            for q in range(k):
                b_s[nb] = tmp_s[q]
                b_l[nb] = tmp_l[q]
                b_o[nb] = o
                nb += 1
            continue
        b_s[nb] = start
        b_l[nb] = length
        b_o[nb] = o
        nb += 1
    return (b_s[:nb], b_l[:nb], b_o[:nb], o_Rlo, o_Rhi, o_Rb, o_clear, o_rec, o_P, o_Rp, o_inside, o_ahead, nb_int,
            o_ta, o_tb)


@numba.njit(cache=True)
def _escape_heading(px, py, o, N, poly_x, poly_y, poly_off, int_pos):
    """Heading that increases the clearance of object o fastest."""
    if o < N:
        return math.atan2(py - int_pos[o, 1], px - int_pos[o, 0])
    j = o - N
    xs = poly_x[poly_off[j]:poly_off[j + 1]]
    ys = poly_y[poly_off[j]:poly_off[j + 1]]
    _, qx, qy = distance_kernel(px, py, xs, ys)
    if inside_kernel(px, py, xs, ys):
        return math.atan2(qy - py, qx - px)
    return math.atan2(py - qy, px - qx)


@numba.njit(cache=True)
def _pack(info, m_s, m_l, o_rec, o_P, o_Rp, give):
    nm = m_s.shape[0]
    M = o_rec.shape[0]
    N = o_P.shape[0]
    out = np.empty(8 + 3 + 2 * nm + M + 2 * N + 1)
    out[-1] = give  # the squeeze rule's margin given up, in [0, 2] (`packed_given_up`)
    out[:8] = info
    out[8] = nm
    out[9] = M
    out[10] = N
    k = 11
    out[k:k + nm] = m_s
    k += nm
    out[k:k + nm] = m_l
    k += nm
    for i in range(M):
        out[k + i] = 1.0 if o_rec[i] else 0.0
    k += M
    out[k:k + N] = o_P
    k += N
    out[k:k + N] = o_Rp
    return out


@numba.njit(cache=True)
def packed_recognised(packed, o):
    """Whether object o was recognised, read from a packed decision (for compiled callers)."""
    return packed[11 + 2 * int(packed[8]) + o] > 0.5


@numba.njit(cache=True)
def packed_given_up(packed):
    """The intruder margin g in [0, 2] the squeeze rule gave up at a packed decision (0: none; 2 also when
    the zones alone block every heading), read by compiled callers and `DGCRecord.given_up`."""
    return packed[packed.shape[0] - 1]


@numba.njit(cache=True)
def decision_squeezed(status, packed):
    """Whether a decision was squeezed: every heading blocked, so the squeeze rule gave up intruder
    margin, or no heading was free (``ESCAPE``/``INSIDE``). What a broadcast says of its sender
    (`DGCRecord.squeezed` and the fleet stepper both ask this)."""
    return status == ESCAPE or status == INSIDE or packed_given_up(packed) > 0.0


def unpack(packed):
    """(info, arc starts, arc lengths, recognised, P, Rp) as views of a packed decision."""
    nm, M, N = int(packed[8]), int(packed[9]), int(packed[10])
    k = 11
    m_s = packed[k:k + nm]
    m_l = packed[k + nm:k + 2 * nm]
    k += 2 * nm
    rec = packed[k:k + M] > 0.5
    k += M
    return packed[:8], m_s, m_l, rec, packed[k:k + N], packed[k + N:k + 2 * N]


# layout of the configuration vector of dgc_decide
(CFG_R0, CFG_K, CFG_CAPTURE, CFG_HYST, CFG_MARGIN, CFG_DT, CFG_RMAX, CFG_RC, CFG_SIDE_RULE, CFG_REACH, CFG_PROB,
 CFG_SQUEEZE, CFG_LOOKAHEAD, CFG_KINEMATIC, CFG_LEAD, CFG_ACCEL, CFG_ROLLOUT, CFG_PLAG, CFG_TURN_RC,
 CFG_JOINT_RC, CFG_SQUEEZE_SIDE) = range(21)
CFG_SIZE = 21
# CFG_SQUEEZE_SIDE: 1 the squeeze rule keeps the side committed to (the previous decision's side): the
# least margin that frees a heading reached by turning that way by less than pi, another opening only
# when none can (docs/dynamics.md, "Two intruders at once"); 0 the least margin that frees any heading.
# CFG_JOINT_RC: 1 joint recognition (with CFG_TURN_RC): the closing intruders that, with the recognised
# ones, would leave no clearing turn after one more decision (CFG_DT) are recognised too
# (`joint_recognition`); 0 each intruder by its own range.
# CFG_PLAG: DGC's perception_lag (s): every perceived intruder is first moved along its perceived
# velocity by this time, p_i + v_i CFG_PLAG (the low-pass filter's lag undone); 0 as perceived.
# CFG_TURN_RC: 1 recognition from the turn (`turn_recognition_range` with CFG_RMAX and, with
# CFG_KINEMATIC, CFG_ACCEL); 0 by CFG_RC (and CFG_LOOKAHEAD) alone.
# CFG_ROLLOUT: 1 the heading capture anticipates the roll-out (read with CFG_ACCEL > 0): the command
# is computed from psi - r |r| / (2 CFG_ACCEL), r the own current turn rate (state[6]), the heading
# still turned while the rate ramps back to zero at CFG_ACCEL; 0 from psi (the paper's eq. 14).
# CFG_ACCEL: DGC's turn_accel_limit (rad/s^2; 0 none), read with CFG_KINEMATIC: the kinematic path's
# turn rate ramps from 0 at this rate to CFG_RMAX (the roll-in) before it holds CFG_RMAX.
# CFG_LEAD: DGC's lead_time (s), 2-D only: each intruder is placed at p_i + (v_i - v_own) lead_time.
# CFG_KINEMATIC: 1 the bands are the kinematic bands of the turn-rate limit CFG_RMAX (`kinematic_band`),
# 0 (or no limit) the paper's instantaneous bands.
# CFG_LOOKAHEAD: 0 recognition by range alone; > 0 also by time to the closest approach (s)
# CFG_PROB: 0 the paper's eq. (3) with sqrt(sigma_x sigma_y), 1 the exact Pc of the full covariance.
# CFG_SQUEEZE: 0 escape from the nearest object when every heading is blocked, 1 keep the zones and
# give up intruder margin first (docs/algorithm.md, "When every heading is blocked").
# bisection steps on the margin given up (of 2): 2 / 2^7, under 1 m of radius at R0 = 50 m
_YIELD_STEPS = 7


@numba.njit(cache=True)
def _turn_away(px, py, phi, psi, R0, N, o_rec, o_clear, poly_x, poly_y, poly_off, int_pos):
    """A reversal (|psi| > pi/2) next to an object turns away from it, the long way round if need be.

    A turn of nearly pi swept towards a wall moves the vehicle sideways into it; the object with the
    least clearance, when closer than R0 beyond its band, sets the sense of rotation.
    """
    if abs(psi) <= HALF_PI:
        return psi
    best = -1
    bc = np.inf
    for o in range(o_clear.shape[0]):
        if o_rec[o] and o_clear[o] < bc:
            bc = o_clear[o]
            best = o
    if best < 0 or bc > R0:
        return psi
    away = wrap_scalar(_escape_heading(px, py, best, N, poly_x, poly_y, poly_off, int_pos) - phi)
    if away * psi < 0.0:
        return psi - math.copysign(TWO_PI, psi)
    return psi


@numba.njit(cache=True)
def _yield_bands(px, py, V, phi, theta_way, R_way, int_pos, int_vel, o_rec, o_Rp, R0, capture_radius, give,
                 b_s, b_l, b_o, nb_int, o_Rb, o_clear, o_inside, o_ahead, o_ta, o_tb, r_kin, a_kin=0.0, r0_kin=0.0):
    """All bands with the intruders' radii given up by ``give`` (the polygons' bands unchanged)."""
    N = int_pos.shape[0]
    n_poly = b_s.shape[0] - nb_int
    y_s = np.empty(4 * N + n_poly)
    y_l = np.empty(4 * N + n_poly)
    y_o = np.empty(4 * N + n_poly, dtype=np.int64)
    nb = _intruder_bands(px, py, V, phi, theta_way, R_way, int_pos, int_vel, o_rec, o_Rp, R0, capture_radius, give,
                         y_s, y_l, y_o, o_Rb, o_clear, o_inside, o_ahead, np.empty(4), np.empty(4), o_ta, o_tb,
                         r_kin, a_kin, r0_kin)
    for q in range(n_poly):
        y_s[nb + q] = b_s[nb_int + q]
        y_l[nb + q] = b_l[nb_int + q]
        y_o[nb + q] = b_o[nb_int + q]
    return y_s[:nb + n_poly], y_l[:nb + n_poly], y_o[:nb + n_poly]


@numba.njit(cache=True)
def _all_blocked(b_s, b_l, b_o, theta_way):
    m_s, m_l, _, _ = union_kernel(b_s, b_l, b_o, b_o, b_s.shape[0])
    for c in range(m_s.shape[0]):
        if contains_kernel(m_s[c], m_l[c], theta_way):
            return m_l[c] >= TWO_PI
    return False


@numba.njit(cache=True)
def _frees_side(b_s, b_l, b_o, phi, s):
    """True when a heading reached from ``phi`` by a turn of less than pi towards side ``s`` (LEFT: the
    heading increasing) is free of the bands: ``phi`` itself free, or the edge on side ``s`` of the blocked
    component holding ``phi`` less than pi away."""
    m_s, m_l, _, _ = union_kernel(b_s, b_l, b_o, b_o, b_s.shape[0])
    for c in range(m_s.shape[0]):
        if contains_kernel(m_s[c], m_l[c], phi):
            if m_l[c] >= TWO_PI:
                return False
            d = (m_s[c] + m_l[c] - phi) % TWO_PI if s == LEFT else (phi - m_s[c]) % TWO_PI
            return d < math.pi
    return True


@numba.njit(cache=True)
def dgc_decide(state, poly_x, poly_y, poly_off, poly_rc, int_pos, int_vel, int_s, cfg, prev_side, prev_owner,
               int_cov):
    """One DGC decision (Algorithm 1 with eqs. 3-14), in 2-D: `dgc_decide_3d` without the vertical."""
    return _decide(state, poly_x, poly_y, poly_off, poly_rc, int_pos, int_vel, int_s, cfg, prev_side, prev_owner,
                   int_cov, np.empty((0, 3)), np.empty(4))


@numba.njit(cache=True)
def dgc_decide_3d(state, poly_x, poly_y, poly_off, poly_rc, int_pos, int_vel, int_s, cfg, prev_side, prev_owner,
                  int_cov, int_vert, own_vert):
    """One DGC decision of the 3-D extension: the 2-D decision with each intruder's band restricted to
    its window of vertical conflict (see `collect_bands`: ``int_vert`` (N, 3) [altitude m, vertical
    speed m/s, sigma_z m] of the intruders, ``own_vert`` [altitude, vertical speed, h0, look-ahead s]).
    Returns what `dgc_decide` returns."""
    return _decide(state, poly_x, poly_y, poly_off, poly_rc, int_pos, int_vel, int_s, cfg, prev_side, prev_owner,
                   int_cov, int_vert, own_vert)


@numba.njit(cache=True)
def _decide(state, poly_x, poly_y, poly_off, poly_rc, int_pos, int_vel, int_s, cfg, prev_side, prev_owner,
            int_cov, int_vert, own_vert):
    """One DGC decision (Algorithm 1 with eqs. 3-14).

    ``state`` = [x, y, heading, speed, goal_x, goal_y] or [..., turn_rate] (the own current turn rate,
    rad/s, read only with the roll-in CFG_ACCEL); ``cfg`` the parameters in the CFG_* layout
    (r_max 0 for no limit; side rule 0 for eq. 12, 1 for eq. 13). ``prev_side`` and ``prev_owner`` are
    the side committed to at the previous decision and the object that defined its edge (-1: none).
    ``int_cov`` (N, 2, 2) is the intruders' relative-position covariance, read with ``cfg[CFG_PROB]``
    1; an array of another length (e.g. ``np.empty((0, 2, 2))``) means the isotropic ``int_s`` alone.

    Returns ``(u, status, side, owner, theorems, packed)``; `unpack` splits ``packed`` into
    ``info`` [theta_way, edge_R, edge_L, target, psi_d, R_d, V_d, gap], the merged arcs (starts,
    lengths), the recognised flags of all objects, and P and Rp per intruder (one array crosses
    into Python instead of six). ``theorems`` has bit 1 for Theorem 1, bit 2 for Theorem 2, bit 4
    for Theorem 3.
    """
    px = state[0]
    py = state[1]
    phi = state[2]
    V = state[3]
    wx = state[4]
    wy = state[5]
    R0 = cfg[CFG_R0]
    K = cfg[CFG_K]
    hysteresis = cfg[CFG_HYST]
    edge_margin = cfg[CFG_MARGIN]
    dt = cfg[CFG_DT]
    r_max = cfg[CFG_RMAX]
    r_kin = r_max if cfg[CFG_KINEMATIC] > 0.5 else 0.0
    a_kin = cfg[CFG_ACCEL] if r_kin > 0.0 else 0.0
    # the own current turn rate (rad/s), state[6] when given: where the roll-in's ramp starts
    r0_kin = state[6] if (a_kin > 0.0 and state.shape[0] > 6) else 0.0
    # the roll-out anticipated (CFG_ROLLOUT): the heading still turned while r0_kin ramps to zero
    swing = r0_kin * abs(r0_kin) / (2.0 * a_kin) if (a_kin > 0.0 and cfg[CFG_ROLLOUT] > 0.5) else 0.0
    side_rule = int(cfg[CFG_SIDE_RULE])
    N = int_pos.shape[0]
    lead = cfg[CFG_LEAD]
    plag = cfg[CFG_PLAG]
    if plag > 0.0 and N > 0:
        # the perception lag undone: every intruder moved along its perceived velocity by `plag` s
        # (docs/dynamics.md; the paper's low-pass filter lags a constant velocity by exactly its tau)
        cur = np.empty((N, 2))
        for i in range(N):
            cur[i, 0] = int_pos[i, 0] + int_vel[i, 0] * plag
            cur[i, 1] = int_pos[i, 1] + int_vel[i, 1] * plag
        int_pos = cur
    if lead > 0.0 and N > 0 and not (int_vert.shape[0] == N):
        # the lead (2-D): every intruder where it will be relative to the own ship after `lead` s of
        # both holding their velocities (docs/dynamics.md)
        vox = V * math.cos(phi)
        voy = V * math.sin(phi)
        led = np.empty((N, 2))
        for i in range(N):
            led[i, 0] = int_pos[i, 0] + (int_vel[i, 0] - vox) * lead
            led[i, 1] = int_pos[i, 1] + (int_vel[i, 1] - voy) * lead
        int_pos = led
    (b_s, b_l, b_o, o_Rlo, o_Rhi, o_Rb, o_clear, o_rec, o_P, o_Rp, o_inside, o_ahead, nb_int, o_ta,
     o_tb) = collect_bands(px, py, phi, V, wx, wy, poly_x, poly_y, poly_off, poly_rc, int_pos, int_vel, int_s,
                           int_cov, cfg[CFG_PROB] > 0.5, cfg[CFG_RC], R0, cfg[CFG_CAPTURE], int_vert, own_vert,
                           cfg[CFG_LOOKAHEAD], r_kin, a_kin, r0_kin, r_max if cfg[CFG_TURN_RC] > 0.5 else 0.0,
                           a_kin, dt if cfg[CFG_JOINT_RC] > 0.5 else 0.0)
    info = np.full(8, np.nan)
    theta_way = math.atan2(wy - py, wx - px)
    info[0] = theta_way
    m_s, m_l, m_lo, m_hi = union_kernel(b_s, b_l, b_o, b_o, b_s.shape[0])
    zones_only = False  # every heading is blocked by the zones alone
    give = 0.0  # the intruder margin the squeeze rule gives up (in the packed decision)
    forced = NO_SIDE  # the side the squeeze rule kept (CFG_SQUEEZE_SIDE), NO_SIDE when none
    if cfg[CFG_SQUEEZE] > 0.5 and m_s.shape[0] == 1 and m_l[0] >= TWO_PI and nb_int == 0:
        zones_only = True
    elif cfg[CFG_SQUEEZE] > 0.5 and m_s.shape[0] == 1 and m_l[0] >= TWO_PI:
        # The squeeze rule: a zone is kept, an intruder's margin is given up (Rp towards R0, then
        # below) by the least amount that leaves a heading; bisection on the margin given up.
        R_way = math.hypot(wx - px, wy - py)
        cap = cfg[CFG_CAPTURE]
        y_s, y_l, y_o = _yield_bands(px, py, V, phi, theta_way, R_way, int_pos, int_vel, o_rec, o_Rp, R0, cap, 2.0,
                                     b_s, b_l, b_o, nb_int, o_Rb, o_clear, o_inside, o_ahead, o_ta, o_tb, r_kin, a_kin, r0_kin)
        if _all_blocked(y_s, y_l, y_o, theta_way):
            zones_only = True
            give = 2.0
            y_s, y_l, y_o = _yield_bands(px, py, V, phi, theta_way, R_way, int_pos, int_vel, o_rec, o_Rp, R0, cap,
                                         0.0, b_s, b_l, b_o, nb_int, o_Rb, o_clear, o_inside, o_ahead, o_ta, o_tb, r_kin, a_kin, r0_kin)
        else:
            if cfg[CFG_SQUEEZE_SIDE] > 0.5:
                # keep the side committed to: the previous decision's (none after a 'clear' one)
                keep = prev_side
                if keep != NO_SIDE and _frees_side(y_s, y_l, y_o, phi, keep):
                    forced = keep  # some margin frees a heading on that side: the least such
            lo = 0.0
            hi = 2.0
            for _ in range(_YIELD_STEPS):
                mid = 0.5 * (lo + hi)
                y_s, y_l, y_o = _yield_bands(px, py, V, phi, theta_way, R_way, int_pos, int_vel, o_rec, o_Rp, R0,
                                             cap, mid, b_s, b_l, b_o, nb_int, o_Rb, o_clear, o_inside, o_ahead, o_ta, o_tb, r_kin, a_kin, r0_kin)
                if (not _frees_side(y_s, y_l, y_o, phi, forced)) if forced != NO_SIDE else _all_blocked(y_s, y_l, y_o, theta_way):
                    lo = mid
                else:
                    hi = mid
            give = hi
            y_s, y_l, y_o = _yield_bands(px, py, V, phi, theta_way, R_way, int_pos, int_vel, o_rec, o_Rp, R0, cap,
                                         hi, b_s, b_l, b_o, nb_int, o_Rb, o_clear, o_inside, o_ahead, o_ta, o_tb, r_kin, a_kin, r0_kin)
            for i in range(N):
                if o_rec[i]:
                    o_Rp[i] = o_Rb[i]  # the record shows the radius flown
        m_s, m_l, m_lo, m_hi = union_kernel(y_s, y_l, y_o, y_o, y_s.shape[0])
    # Theorem 3's reachability: while the current heading is blocked by an object with clearance c,
    # the turn out of its band must be done before c is flown, so the rate is at least |psi| V / c.
    c_ahead = np.inf
    for o in range(o_ahead.shape[0]):
        if o_rec[o] and o_ahead[o] and o_clear[o] < c_ahead:
            c_ahead = o_clear[o]
    urgency = V / max(c_ahead, 1e-3) if (c_ahead < np.inf and cfg[CFG_REACH] > 0.0) else 0.0
    comp = -1
    for c in range(m_s.shape[0]):
        if contains_kernel(m_s[c], m_l[c], phi if forced != NO_SIDE else theta_way):
            comp = c
            break
    if comp < 0 and forced != NO_SIDE:
        forced = NO_SIDE  # the current heading itself was freed: the decision as without the kept side
        for c in range(m_s.shape[0]):
            if contains_kernel(m_s[c], m_l[c], theta_way):
                comp = c
                break
    if comp < 0:
        psi = _turn_away(px, py, phi, wrap_scalar(theta_way - phi), R0, N, o_rec, o_clear, poly_x, poly_y, poly_off, int_pos)
        pc = psi - swing if swing != 0.0 else psi
        u = math.copysign(min(max(K, urgency) * abs(pc), abs(pc) / dt), pc)
        if r_max > 0.0:
            u = min(max(u, -r_max), r_max)
        info[3] = theta_way
        info[4] = psi
        return u, CLEAR, NO_SIDE, -1, 0, _pack(info, m_s, m_l, o_rec, o_P, o_Rp, give)
    if m_l[comp] >= TWO_PI:
        # no safe heading: escape from the object with the least clearance
        best = -1
        bc = np.inf
        for o in range(N if zones_only else 0, o_clear.shape[0]):
            if o_rec[o] and o_clear[o] < bc:
                bc = o_clear[o]
                best = o
        if best < 0:  # no zone recognised (an intruder on the own position blocks everything): any object
            for o in range(o_clear.shape[0]):
                if o_rec[o] and o_clear[o] < bc:
                    bc = o_clear[o]
                    best = o
        target = _escape_heading(px, py, best, N, poly_x, poly_y, poly_off, int_pos)
        psi = wrap_scalar(target - phi)
        rate = V / (0.5 * R0) if R0 > 0.0 else V
        u = math.copysign(min(rate, abs(psi) / dt), psi) + K * psi
        if r_max > 0.0:
            u = min(max(u, -r_max), r_max)
        info[3] = target
        info[4] = psi
        status = INSIDE if o_inside[best] else ESCAPE
        return u, status, NO_SIDE, best, 0, _pack(info, m_s, m_l, o_rec, o_P, o_Rp, give)
    edge_R = m_s[comp]
    edge_L = wrap_scalar(m_s[comp] + m_l[comp])
    info[1] = edge_R
    info[2] = edge_L
    ref = theta_way if side_rule == 0 else phi
    dev_R = abs(wrap_scalar(edge_R - ref))
    dev_L = abs(wrap_scalar(edge_L - ref))
    side = RIGHT if dev_R < dev_L else LEFT  # eq. (12) / (13)
    if forced != NO_SIDE:
        side = forced  # the squeeze kept the side: the edge of the current heading's component on it
    elif prev_side != NO_SIDE and side != prev_side:
        # Commitment: going round the same object, keep the side; when the committed edge now belongs
        # to another object (the component grew on that side), switch only for a clear gain.
        committed_owner = m_hi[comp] if prev_side == LEFT else m_lo[comp]
        dev_prev = dev_L if prev_side == LEFT else dev_R
        dev_new = dev_R if prev_side == LEFT else dev_L
        if committed_owner == prev_owner or dev_prev - dev_new <= hysteresis:
            side = prev_side
    nm = m_s.shape[0]
    if side == LEFT:
        edge = edge_L
        owner = m_hi[comp]
        nxt = (comp + 1) % nm
        gap = (m_s[nxt] - edge) % TWO_PI if nm > 1 else TWO_PI - m_l[comp]
        R_d = o_Rhi[owner]
    else:
        edge = edge_R
        owner = m_lo[comp]
        prv = (comp - 1) % nm
        gap = (edge - (m_s[prv] + m_l[prv])) % TWO_PI if nm > 1 else TWO_PI - m_l[comp]
        R_d = o_Rlo[owner]
    target = edge + side * min(edge_margin, 0.5 * gap)
    if forced != NO_SIDE:
        # the kept side is the sense of the turn (the edge less than pi that way, `_frees_side`)
        psi = side * ((side * (target - phi)) % TWO_PI)
    else:
        psi = _turn_away(px, py, phi, wrap_scalar(target - phi), R0, N, o_rec, o_clear, poly_x, poly_y, poly_off,
                         int_pos)
    Rb = o_Rb[owner]
    if owner < N:
        V_d = math.hypot(V * math.cos(edge) - int_vel[owner, 0], V * math.sin(edge) - int_vel[owner, 1])
    else:
        V_d = V
    root = math.sqrt(max(R_d * R_d - Rb * Rb, 0.0))
    root = max(root, 0.1 * Rb, 1e-9)
    ff = max(V_d / root, urgency * abs(psi))
    pc = psi - swing if swing != 0.0 else psi
    u = math.copysign(min(ff, abs(pc) / dt), pc) + K * pc  # eq. (14), without overshoot
    if r_max > 0.0:
        u = min(max(u, -r_max), r_max)
    # which theorem covers this geometry
    th = 0
    if owner < N:
        V_in = math.hypot(int_vel[owner, 0], int_vel[owner, 1])
        if V >= V_in:
            th |= 1
        else:
            phi_in = math.atan2(int_vel[owner, 1], int_vel[owner, 0])
            if abs(wrap_scalar(phi_in - phi - psi)) <= math.asin(V / V_in):
                th |= 2
    else:
        th |= 1
    if r_max > 0.0 and R_d >= V_d * abs(psi) / r_max + Rb:
        th |= 4
    info[3] = target
    info[4] = psi
    info[5] = R_d
    info[6] = V_d
    info[7] = gap
    return u, RESOLVING, side, owner, th, _pack(info, m_s, m_l, o_rec, o_P, o_Rp, give)


# the 3-D command's dimension and reason codes (`dgc_command_3d`; `uavdaa.guidance.dgc` names them)
DIM_NONE = 0
DIM_HORIZONTAL = 1
DIM_VERTICAL = 2
WHY_NONE = 0
WHY_ALL_BLOCKED = 1
WHY_GOAL_ABOVE = 2
WHY_GOAL_BELOW = 3
WHY_NO_VERTICAL = 4


@numba.njit(cache=True)
def dgc_command_3d(state, poly_x, poly_y, poly_off, poly_rc, int_pos, int_vel, int_s, cfg, plain_cfg, prev_side,
                   prev_owner, int_cov, int_alt, int_vs, int_sz, own_vz, vertical):
    """One 3-D decision of `uavdaa.guidance.dgc.DGC` (its ``_command_3d``) in one compiled call.

    `dgc_decide_3d` at the nominal vertical speed (the altitude capture towards the goal altitude),
    then, when that leaves the waypoint bearing blocked and every heading is blocked or the goal
    altitude is above or below, at the vertical-speed limits: the first that frees the waypoint
    bearing (without the squeeze rule, ``plain_cfg``) is flown. ``int_alt``, ``int_vs``, ``int_sz``
    (N) are the intruders' altitudes (m), vertical speeds (m/s) and sigma_z (m); ``int_vs``/``int_sz``
    of another length are zeros. ``own_vz`` = [altitude, goal altitude, climb rate, descent rate,
    h0, look-ahead (s; inf for none)]; ``vertical``: resolve vertically at all.

    Returns `dgc_decide`'s six values and the vertical speed commanded (m/s), the dimension
    (``DIM_*``) and the reason (``WHY_*``).
    """
    n = int_pos.shape[0]
    z = own_vz[0]
    goal_z = own_vz[1]
    climb = own_vz[2]
    descent = own_vz[3]
    K = cfg[CFG_K]
    dt = cfg[CFG_DT]
    e = goal_z - z  # `uavdaa.kinematics.altitude_capture_rate`, on scalars
    w_nom = 0.0
    if e != 0.0:
        w_nom = max(-descent, min(climb, math.copysign(min(K * abs(e), abs(e) / dt), e)))
    int_vert = np.zeros((n, 3))
    for i in range(n):
        int_vert[i, 0] = int_alt[i]
        if int_vs.shape[0] == n:
            int_vert[i, 1] = int_vs[i]
        if int_sz.shape[0] == n:
            int_vert[i, 2] = int_sz[i]
    ov = np.empty(4)
    ov[0] = z
    ov[1] = w_nom
    ov[2] = own_vz[4]
    ov[3] = own_vz[5]
    plain = cfg
    if cfg[CFG_SQUEEZE] > 0.5 and n > 0 and vertical:
        # the squeeze rule frees a heading by giving up intruder margin when every heading is
        # blocked: the law without it tells whether every heading was blocked, and is the same
        # decision when not (the rule acts only then)
        plain = plain_cfg
        res = _decide(state, poly_x, poly_y, poly_off, poly_rc, int_pos, int_vel, int_s, plain, prev_side,
                      prev_owner, int_cov, int_vert, ov)
        all_blocked = res[1] == ESCAPE or res[1] == INSIDE
        if all_blocked:
            res = _decide(state, poly_x, poly_y, poly_off, poly_rc, int_pos, int_vel, int_s, cfg, prev_side,
                          prev_owner, int_cov, int_vert, ov)
    else:
        res = _decide(state, poly_x, poly_y, poly_off, poly_rc, int_pos, int_vel, int_s, cfg, prev_side,
                      prev_owner, int_cov, int_vert, ov)
        all_blocked = res[1] == ESCAPE or res[1] == INSIDE
    w_cmd = w_nom
    dim = DIM_HORIZONTAL if (res[1] != CLEAR or all_blocked) else DIM_NONE
    why = WHY_NONE
    if (res[1] != CLEAR or all_blocked) and vertical:
        off = goal_z - z
        if all_blocked or abs(off) > 1e-6:
            owner = res[3]
            if not (0 <= owner < n) and n > 0:  # no defining intruder (clear after the squeeze): the nearest
                owner = 0
                best = np.inf
                for i in range(n):
                    d = math.hypot(int_pos[i, 0] - state[0], int_pos[i, 1] - state[1])
                    if d < best:
                        best = d
                        owner = i
            if 0 <= owner < n:
                up_first = z >= int_vert[owner, 0]  # away from the defining intruder
            else:
                up_first = off >= 0.0
            cands = np.empty(2)
            nc = 2
            if not all_blocked:  # the goal is above or below: only towards it, faster than nominal
                cands[0] = climb if off > 0.0 else -descent
                nc = 1
            elif up_first:
                cands[0] = climb
                cands[1] = -descent
            else:
                cands[0] = -descent
                cands[1] = climb
            for q in range(nc):
                w = cands[q]
                if w == 0.0 or w == w_nom:
                    continue
                ov[1] = w
                r2 = _decide(state, poly_x, poly_y, poly_off, poly_rc, int_pos, int_vel, int_s, plain, prev_side,
                             prev_owner, int_cov, int_vert, ov)
                if r2[1] == CLEAR:  # clear without giving up margin
                    res = r2
                    w_cmd = w
                    dim = DIM_VERTICAL
                    if all_blocked:
                        why = WHY_ALL_BLOCKED
                    else:
                        why = WHY_GOAL_ABOVE if off > 0.0 else WHY_GOAL_BELOW
                    break
            if dim != DIM_VERTICAL:
                why = WHY_NO_VERTICAL
    return res[0], res[1], res[2], res[3], res[4], res[5], w_cmd, dim, why
