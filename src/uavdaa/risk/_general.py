"""Exact 2-D Gaussian probability of a centred disc for a full covariance (short-term encounter Pc).

Numba kernels behind ``uavdaa.risk.probability.collision_probability`` (see there for the
contract).  Per case:

1. The covariance is diagonalised in closed form: ``lam1 = tr/2 + hypot((cxx - cyy)/2, cxy)``,
   ``lam2 = det / lam1`` with the determinant from error-free products, so the small eigenvalue
   keeps its relative accuracy for any axis ratio.  The mean is rotated into the principal frame
   (``x`` major, ``sigma1``; ``y`` minor, ``sigma2``) and reflected into the first quadrant
   (``m1, m2 >= 0``; the disc and the Gaussian family are symmetric under both reflections).
2. The probability is the exact 1-D integral over the *minor* axis

       P = int_{-R}^{R} phi((y - m2)/sigma2)/sigma2 * B(h(y)) dy,   h = sqrt(R^2 - y^2),
       B(h) = Phi((h - m1)/sigma1) - Phi((-h - m1)/sigma1),

   so the outer Gaussian is the narrow one (its window is small) and the chord factor ``B``
   varies on the scale of the large sigma.  ``B`` is evaluated without cancellation as
   ``exp(-E) M``: a Hermite series of ``int phi`` when the chord is short on the scale of the
   Gaussian's slope, ``Q(p) - Q(q)`` (through ``erfcx`` in the tail, ``E = p^2/2``) when the chord
   lies on one side of the mean, ``1 - Q - Q`` when it straddles it.
3. ``y = R sin t`` removes the square-root end points; ``t = t_ref + tau`` with ``sin t_ref``,
   ``cos t_ref`` precomputed, so that narrow windows keep full resolution in ``tau``.  The
   window is the projection on ``y`` of the part of the disc within Mahalanobis distance
   ``D = sqrt(d^2 + 2 L)`` of the mean (``d`` an upper bound of the distance from the mean to the
   disc, ``L = 50``): outside it the density is below ``exp(-L)`` of its maximum on the disc.
4. The integrand exponents are combined and offset by a lower bound of ``d^2/2`` before a single
   ``exp``, so deep tails do not underflow before the result does (down to ~1e-300).
5. Adaptive Gauss-Kronrod (G7-K15, QUADPACK error estimate, bisection of the worst panel) to a
   relative tolerance of the running total, starting from panels split at the outer Gaussian's
   centre and at the chord factor's steps ``h = m1`` when those are sharp.

Degenerate cases (rank 0, rank 1, exactly isotropic, far tails, disc containing the whole
Gaussian) are exact and never reach the quadrature.
"""

from __future__ import annotations

import math

import numba
import numpy as np

from uavdaa.risk._marcum import marcum_p
from uavdaa.risk._special import erfcx, two_product

_INV_SQRT2 = 1.0 / math.sqrt(2.0)
_INV_SQRT_2PI = 1.0 / math.sqrt(2.0 * math.pi)
_HALF_PI = 0.5 * math.pi
# Density ratio exp(-_L_WINDOW) below which the disc is left out of the window.
_L_WINDOW = 50.0
# Relative tolerance of the adaptive quadrature (QUADPACK error estimate, which is pessimistic).
_RTOL = 1e-11
_MAX_PANELS = 96
# Q(38.5) < 1e-324: beyond this standardised distance from the disc the result is 0.
_TAIL_ZERO = 38.5
# exp(-9^2/2) = 2.6e-18: a disc reaching 9 sigma1 beyond the mean holds all the mass.
_FULL_MASS = 9.0

# Gauss-Kronrod 7-15 nodes and weights (QUADPACK qk15); the Gauss nodes are _XGK[1::2].
_XGK = np.array([0.991455371120812639206854697526329, 0.949107912342758524526189684047851,
                 0.864864423359769072789712788640926, 0.741531185599394439863864773280788,
                 0.586087235467691130294144845693013, 0.405845151377397166906606412076961,
                 0.207784955007898467600689403773245, 0.0])
_WGK = np.array([0.022935322010529224963732008058970, 0.063092092629978553290700663189204,
                 0.104790010322250183839876322541518, 0.140653259715525918745189590510238,
                 0.169004726639267902826583426598550, 0.190350578064785409913256402421014,
                 0.204432940075298892414161999234649, 0.209482141084727828012999174891714])
_WG = np.array([0.129484966168869693270611432679082, 0.279705391489276667901467771423780,
                0.381830050505118944950369775488975, 0.417959183673469387755102040816327])


@numba.njit(cache=True)
def accurate_det2(p, q, r):
    """``p r - q^2`` with nearly full relative accuracy even under heavy cancellation."""
    pr, pr_e = two_product(p, r)
    qq, qq_e = two_product(q, q)
    return (pr - qq) + (pr_e - qq_e)


@numba.njit(cache=True)
def chord_factor(h, m1, s1):
    """``Phi((h - m1)/s1) - Phi((-h - m1)/s1) = exp(-E) M`` for ``h, m1 >= 0``, ``s1 > 0``.

    Returns ``(E, M)``.  ``E`` is 0, ``m1^2 / (2 s1^2)`` or ``p^2 / 2`` with
    ``p = (m1 - h) / s1`` (the standardised distance of the nearer chord end) so that the product
    with the outer Gaussian's factor can be formed before exponentiating.
    """
    w = h / s1  # half chord
    c = m1 / s1  # chord centre
    amax = max(c + w, 1.0)
    if 2.0 * w * amax < 0.5:
        # int_{c-w}^{c+w} phi = 2 w phi(c) sum_k He_2k(c) w^2k / (2k+1)!  (|c w| < 1/4, w < 1/4).
        w2 = w * w
        he_prev = 1.0  # He_0
        he_cur = c  # He_1
        total = 1.0
        wpow = 1.0
        fact = 1.0
        for k in range(1, 9):
            he_next = c * he_cur - (2 * k - 1) * he_prev
            he_prev = he_cur
            he_cur = he_next  # He_2k
            wpow *= w2
            fact *= (2.0 * k) * (2.0 * k + 1.0)
            total += he_cur * wpow / fact
            he_next = c * he_cur - (2 * k) * he_prev
            he_prev = he_cur
            he_cur = he_next  # He_2k+1
        return 0.5 * c * c, 2.0 * w * _INV_SQRT_2PI * total
    if h < m1:
        p = (m1 - h) / s1
        q = (m1 + h) / s1
        if p < 5.0:
            return 0.0, 0.5 * (math.erfc(p * _INV_SQRT2) - math.erfc(q * _INV_SQRT2))
        # Q(p) - Q(q) = exp(-p^2/2) [erfcx(p/r2) - erfcx(q/r2) exp(-(q^2 - p^2)/2)] / 2
        return 0.5 * p * p, 0.5 * (erfcx(p * _INV_SQRT2) - erfcx(q * _INV_SQRT2) * math.exp(-2.0 * w * c))
    lo = (m1 + h) / s1
    hi = (h - m1) / s1
    return 0.0, 1.0 - 0.5 * math.erfc(lo * _INV_SQRT2) - 0.5 * math.erfc(hi * _INV_SQRT2)


@numba.njit(cache=True, inline="always")
def _integrand(tau, R, s_ref, c_ref, off, inv_s2, m1, s1, e0):
    """``exp(e0) phi(z) B(h) h`` at ``t = t_ref + tau`` (``dy = h dt``); ``off = R sin t_ref - m2``."""
    st = math.sin(tau)
    ct = math.cos(tau)
    h = R * (c_ref * ct - s_ref * st)
    if h <= 0.0:
        return 0.0
    cm1 = -st * st / (1.0 + ct)  # cos(tau) - 1 without cancellation
    z = (off + R * (s_ref * cm1 + c_ref * st)) * inv_s2
    eb, mb = chord_factor(h, m1, s1)
    ex = 0.5 * z * z + eb - e0
    if ex > 745.0:
        return 0.0
    return math.exp(-ex) * mb * h


@numba.njit(cache=True)
def _gk15(a, b, R, s_ref, c_ref, off, inv_s2, m1, s1, e0):
    """Kronrod 15-point estimate and QUADPACK error estimate on ``[a, b]``."""
    centr = 0.5 * (a + b)
    hlgth = 0.5 * (b - a)
    fc = _integrand(centr, R, s_ref, c_ref, off, inv_s2, m1, s1, e0)
    resg = fc * _WG[3]
    resk = fc * _WGK[7]
    f1 = np.empty(7)
    f2 = np.empty(7)
    for j in range(7):
        dx = hlgth * _XGK[j]
        v1 = _integrand(centr - dx, R, s_ref, c_ref, off, inv_s2, m1, s1, e0)
        v2 = _integrand(centr + dx, R, s_ref, c_ref, off, inv_s2, m1, s1, e0)
        f1[j] = v1
        f2[j] = v2
        resk += _WGK[j] * (v1 + v2)
        if j % 2 == 1:
            resg += _WG[j // 2] * (v1 + v2)
    reskh = 0.5 * resk
    resasc = _WGK[7] * abs(fc - reskh)
    for j in range(7):
        resasc += _WGK[j] * (abs(f1[j] - reskh) + abs(f2[j] - reskh))
    ahl = abs(hlgth)
    result = resk * hlgth
    resasc *= ahl
    err = abs((resk - resg) * hlgth)
    if resasc != 0.0 and err != 0.0:
        err = resasc * min(1.0, (200.0 * err / resasc) ** 1.5)
    # resabs = result for a non-negative integrand; QUADPACK's round-off floor.
    err = max(err, 50.0 * 2.22e-16 * abs(result))
    return result, err


@numba.njit(cache=True)
def _closest_mahalanobis2(m1, m2, s1, s2, R):
    """Squared Mahalanobis distance from ``(m1, m2)`` (first quadrant) to a point of the circle.

    Grid plus safeguarded Newton on the angle; any angle gives an upper bound of the distance
    to the disc, which is all the window needs.
    """
    i1 = 1.0 / (s1 * s1)
    i2 = 1.0 / (s2 * s2)
    best_q = math.inf
    best_th = 0.0
    for k in range(9):
        th = _HALF_PI * k / 8.0
        du = R * math.cos(th) - m1
        dv = R * math.sin(th) - m2
        q = du * du * i1 + dv * dv * i2
        if q < best_q:
            best_q = q
            best_th = th
    th = math.atan2(m2, m1)
    du = R * math.cos(th) - m1
    dv = R * math.sin(th) - m2
    q = du * du * i1 + dv * dv * i2
    if q < best_q:
        best_q = q
        best_th = th
    th = best_th
    for _ in range(8):
        c = math.cos(th)
        s = math.sin(th)
        du = R * c - m1
        dv = R * s - m2
        g1 = -du * R * s * i1 + dv * R * c * i2
        g2 = (R * s) ** 2 * i1 - du * R * c * i1 + (R * c) ** 2 * i2 - dv * R * s * i2
        if g2 > 0.0:
            step = -g1 / g2
        else:
            step = -0.05 if g1 > 0.0 else 0.05
        step = min(max(step, -0.2), 0.2)
        th = min(max(th + step, 0.0), _HALF_PI)
        du = R * math.cos(th) - m1
        dv = R * math.sin(th) - m2
        q = du * du * i1 + dv * dv * i2
        if q < best_q:
            best_q = q
        if abs(step) < 1e-10:
            break
    return best_q


@numba.njit(cache=True)
def _insert_sorted(arr, n, v):
    """Insert ``v`` into the sorted prefix ``arr[:n]``; returns the new length."""
    i = n
    while i > 0 and arr[i - 1] > v:
        arr[i] = arr[i - 1]
        i -= 1
    arr[i] = v
    return n + 1


@numba.njit(cache=True)
def _quadrature(m1, m2, s1, s2, R, d2_lb):
    """The integral of the module docstring for ``m1, m2 >= 0``, ``0 < s2 <= s1``, finite ``R > 0``."""
    d2 = 0.0
    if m1 * m1 + m2 * m2 > R * R:
        d2 = _closest_mahalanobis2(m1, m2, s1, s2, R)
    big_d = math.sqrt(d2 + 2.0 * _L_WINDOW)
    y_lo = max(-R, m2 - big_d * s2)
    y_hi = min(R, m2 + big_d * s2)
    x_lo = m1 - big_d * s1  # disc points with |y| > sqrt(R^2 - x_lo^2) have x < x_lo
    if x_lo > 0.0:
        y_cap = math.sqrt(max((R - x_lo) * (R + x_lo), 0.0))
        y_lo = max(y_lo, -y_cap)
        y_hi = min(y_hi, y_cap)
    if not y_hi > y_lo:
        return 0.0
    t_lo = math.asin(min(max(y_lo / R, -1.0), 1.0))
    t_hi = math.asin(min(max(y_hi / R, -1.0), 1.0))
    t_ref = 0.5 * (t_lo + t_hi)
    s_ref = math.sin(t_ref)
    c_ref = math.cos(t_ref)
    off = R * s_ref - m2
    inv_s2 = 1.0 / s2
    e0 = 0.5 * d2_lb
    tau_lo = t_lo - t_ref
    tau_hi = t_hi - t_ref
    width = tau_hi - tau_lo
    if not width > 0.0:
        return 0.0

    # Initial breakpoints: the outer Gaussian's centre and the chord factor's steps (h = m1).
    bps = np.empty(8)
    nb = 0
    if m2 < R:
        tc = math.asin(m2 / R) - t_ref
        if tc > tau_lo + 0.02 * width and tc < tau_hi - 0.02 * width:
            nb = _insert_sorted(bps, nb, tc)
    if m1 > 0.0 and m1 < R:
        ts = math.acos(m1 / R)
        step_width = s1 / (R * math.sin(ts))
        if step_width < 0.25 * width:
            for sgn in (-1.0, 1.0):
                for k in (-3.0, 0.0, 3.0):
                    hk = m1 + k * s1
                    if hk <= 0.0 or hk >= R:
                        continue
                    tk = sgn * math.acos(hk / R) - t_ref
                    if tk > tau_lo + 0.02 * width and tk < tau_hi - 0.02 * width:
                        nb = _insert_sorted(bps, nb, tk)

    pa = np.empty(_MAX_PANELS)
    pb = np.empty(_MAX_PANELS)
    pr = np.empty(_MAX_PANELS)
    pe = np.empty(_MAX_PANELS)
    n = 0
    lo = tau_lo
    for j in range(nb + 1):
        hi = bps[j] if j < nb else tau_hi
        if hi - lo > 1e-3 * width or j == nb:
            r, e = _gk15(lo, hi, R, s_ref, c_ref, off, inv_s2, m1, s1, e0)
            pa[n] = lo
            pb[n] = hi
            pr[n] = r
            pe[n] = e
            n += 1
            lo = hi
    total = 0.0
    err = 0.0
    for j in range(n):
        total += pr[j]
        err += pe[j]
    while err > _RTOL * total and n + 1 < _MAX_PANELS:
        worst = 0
        for j in range(1, n):
            if pe[j] > pe[worst]:
                worst = j
        a = pa[worst]
        b = pb[worst]
        mid = 0.5 * (a + b)
        if not (mid > a and mid < b):
            break
        r1, e1 = _gk15(a, mid, R, s_ref, c_ref, off, inv_s2, m1, s1, e0)
        r2, e2 = _gk15(mid, b, R, s_ref, c_ref, off, inv_s2, m1, s1, e0)
        total += r1 + r2 - pr[worst]
        err += e1 + e2 - pe[worst]
        pb[worst] = mid
        pr[worst] = r1
        pe[worst] = e1
        pa[n] = mid
        pb[n] = b
        pr[n] = r2
        pe[n] = e2
        n += 1
        if n % 16 == 0:  # refresh the running sums against drift
            total = 0.0
            err = 0.0
            for j in range(n):
                total += pr[j]
                err += pe[j]
    total = 0.0
    for j in range(n):
        total += pr[j]
    return total * inv_s2 * _INV_SQRT_2PI * math.exp(-e0)


@numba.njit(cache=True)
def disc_p(mx, my, cxx, cxy, cyy, R):
    """Probability that N((mx, my), [[cxx, cxy], [cxy, cyy]]) falls in the disc |x| <= R.

    Validated input (symmetric positive semi-definite covariance up to rounding, ``R >= 0``);
    NaN anywhere gives NaN; ``R = inf`` -> 1; infinite mean -> 0; infinite covariance -> NaN.
    """
    if mx != mx or my != my or R != R or cxx != cxx or cxy != cxy or cyy != cyy:
        return math.nan
    if math.isinf(cxx) or math.isinf(cxy) or math.isinf(cyy):
        return math.nan
    if R == 0.0:
        return 0.0
    if math.isinf(R):
        return 1.0
    if math.isinf(mx) or math.isinf(my):
        return 0.0
    half_tr = 0.5 * (cxx + cyy)
    rad = math.hypot(0.5 * (cxx - cyy), cxy)
    lam1 = half_tr + rad
    dist = math.hypot(mx, my)
    if not lam1 > 0.0:  # rank 0: a point mass
        if dist < R:
            return 1.0
        if dist == R:
            return 0.5
        return 0.0
    det = accurate_det2(cxx, cxy, cyy)
    lam2 = max(det / lam1, 0.0)
    s1 = math.sqrt(lam1)
    s2 = math.sqrt(lam2)
    if R - dist >= _FULL_MASS * s1:
        return 1.0
    d2_lb = 0.0
    if dist > R:
        # The disc lies in the half-plane u.x <= R (u = mean direction): P <= Q((dist - R)/s_u).
        ux = mx / dist
        uy = my / dist
        var_u = ux * ux * cxx + 2.0 * ux * uy * cxy + uy * uy * cyy
        if not var_u > 0.0:
            return 0.0
        d_lb = (dist - R) / math.sqrt(var_u)
        if d_lb > _TAIL_ZERO:
            return 0.0
        d2_lb = d_lb * d_lb
    phi = 0.5 * math.atan2(2.0 * cxy, cxx - cyy)  # major-axis angle
    cphi = math.cos(phi)
    sphi = math.sin(phi)
    m1 = abs(cphi * mx + sphi * my)
    m2 = abs(-sphi * mx + cphi * my)
    if lam2 == 0.0:  # rank 1: the Gaussian lives on the line y = m2; probability of the chord
        if m2 >= R:
            return 0.0
        eb, mb = chord_factor(math.sqrt((R - m2) * (R + m2)), m1, s1)
        return min(math.exp(-eb) * mb, 1.0)
    if lam1 == lam2:  # exactly isotropic: eq. (3)
        return marcum_p(dist / s1, R / s1, (dist - R) / s1)
    p = _quadrature(m1, m2, s1, s2, R, d2_lb)
    return min(max(p, 0.0), 1.0)


@numba.njit(cache=True)
def _batch_serial(mx, my, cxx, cxy, cyy, R, out):
    for i in range(out.shape[0]):
        out[i] = disc_p(mx[i], my[i], cxx[i], cxy[i], cyy[i], R[i])


@numba.njit(cache=True, parallel=True)
def _batch_parallel(mx, my, cxx, cxy, cyy, R, out):
    for i in numba.prange(out.shape[0]):
        out[i] = disc_p(mx[i], my[i], cxx[i], cxy[i], cyy[i], R[i])


# Below this many cases the parallel kernel's thread start-up costs more than it saves.
PARALLEL_MIN = 256


def disc_probability(mean_x, mean_y, c_xx, c_xy, c_yy, R) -> np.ndarray:
    """``disc_p`` over equal-length contiguous float64 1-D arrays (validated by the caller)."""
    out = np.empty(mean_x.shape[0])
    args = [np.ascontiguousarray(a, dtype=np.float64) for a in (mean_x, mean_y, c_xx, c_xy, c_yy, R)]
    if out.shape[0] >= PARALLEL_MIN:
        _batch_parallel(*args, out)
    else:
        _batch_serial(*args, out)
    return out
