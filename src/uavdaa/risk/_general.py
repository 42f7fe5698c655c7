"""Exact 2-D Gaussian probability of a centred disc for a full covariance (short-term encounter Pc).

Numerical method (see ``uavdaa.risk.probability.collision_probability`` for the contract):

1. The covariance is diagonalised in closed form; the determinant is formed with an error-free
   product so that the small eigenvalue keeps its relative accuracy for axis ratios up to ~1e7.
2. An *outer* axis ``e`` is chosen and the disc probability is written as the exact 1-D integral

       P = int_{-R}^{R} N(v; m_v, s_v^2) * D(mu_c(v) / s_c, w(v) / s_c) dv,   w(v) = sqrt(R^2 - v^2),

   where ``z | v ~ N(mu_c(v), s_c^2)`` is the conditional law along the chord and
   ``D(c, w) = Phi(c + w) - Phi(c - w)`` is the chord probability (computed without cancellation:
   erf sums when the chord straddles the mean, erfc differences otherwise, and its Hermite series
   when the chord is short).  ``e`` is the minor principal axis (the outer Gaussian is then the
   narrow one and the chord factor varies on the scale of the large sigma), except for round
   covariances with the mean outside the disc or a disc much larger than the covariance, where
   ``e`` is the mean direction (the disc boundary is then normal to the outer axis near the mass).
3. ``v = R sin t`` removes the square-root end points; ``t`` is restricted to the support of the
   outer Gaussian (relative to its maximum on the disc, threshold exp(-37.8)), and integrated with
   composite Gauss-Legendre on four panels, the outer two graded to the end layer of the chord
   factor (width ~ (|mu_c| + 12 s_c) / R) when the support reaches the disc edge.
"""

from __future__ import annotations

import numpy as np
from scipy import special

from uavdaa.risk._marcum import complementary_marcum_q1

_SQRT2 = np.sqrt(2.0)
_INV_SQRT2 = 1.0 / _SQRT2
_INV_SQRT_2PI = 1.0 / np.sqrt(2.0 * np.pi)
_HALF_PI = 0.5 * np.pi
# exp(-_SUPPORT_K^2 / 2) = 3.6e-17: outer Gaussian mass outside the window is negligible.
_SUPPORT_K = 8.7
_SUPPORT_LOG = 0.5 * _SUPPORT_K**2

_NODES_END = 14
_NODES_MAIN = 16
_GL_END = np.polynomial.legendre.leggauss(_NODES_END)
_GL_MAIN = np.polynomial.legendre.leggauss(_NODES_MAIN)
_CHUNK = 4096


def _two_product(a: np.ndarray, b: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Error-free product ``a * b = p + e`` (Dekker, Veltkamp splitting)."""
    p = a * b
    split = 134217729.0
    ca = split * a
    a_hi = ca - (ca - a)
    a_lo = a - a_hi
    cb = split * b
    b_hi = cb - (cb - b)
    b_lo = b - b_hi
    e = ((a_hi * b_hi - p) + a_hi * b_lo + a_lo * b_hi) + a_lo * b_lo
    return p, e


def accurate_det2(p: np.ndarray, q: np.ndarray, r: np.ndarray) -> np.ndarray:
    """``p r - q^2`` with nearly full relative accuracy even under heavy cancellation."""
    pr, pr_e = _two_product(p, r)
    qq, qq_e = _two_product(q, q)
    return (pr - qq) + (pr_e - qq_e)


def chord_probability(c: np.ndarray, w: np.ndarray) -> np.ndarray:
    """``Phi(c + w) - Phi(c - w)`` for ``c`` of any sign and ``w >= 0``, relative accuracy ~1e-15."""
    c = np.abs(c)
    lo = c - w
    hi = c + w
    ec_lo = special.erfc(np.abs(lo) * _INV_SQRT2)
    ec_hi = special.erfc(hi * _INV_SQRT2)
    out = np.where(lo >= 0.0, 0.5 * (ec_lo - ec_hi), 1.0 - 0.5 * (ec_lo + ec_hi))
    short = w * (c + 1.0) < 0.3
    if short.any():
        cs = c[short]
        ws = w[short]
        # 2 w phi(c) sum_k He_{2k}(c) w^{2k} / (2k+1)!, He_n the probabilists' Hermite polynomials.
        w2 = ws * ws
        he_prev = np.ones_like(cs)  # He_0
        he_cur = cs.copy()  # He_1
        total = np.ones_like(cs)
        wpow = np.ones_like(cs)
        fact = 1.0
        for k in range(1, 9):
            n = 2 * k - 1  # he_cur holds He_n; advance twice to He_{2k}
            he_next = cs * he_cur - n * he_prev
            he_prev, he_cur = he_cur, he_next  # He_{2k-1}, He_{2k}
            wpow = wpow * w2
            fact *= (2.0 * k) * (2.0 * k + 1.0)
            total += he_cur * wpow / fact
            he_next = cs * he_cur - (2 * k) * he_prev
            he_prev, he_cur = he_cur, he_next  # He_{2k}, He_{2k+1}
        out[short] = 2.0 * ws * _INV_SQRT_2PI * np.exp(-0.5 * cs * cs) * total
    return out


def _panel_nodes(t_lo, t_hi, gl):
    """Gauss-Legendre nodes and weights on per-element panels ``[t_lo, t_hi]`` (shape (n, k))."""
    x, wts = gl
    half = 0.5 * (t_hi - t_lo)
    mid = 0.5 * (t_hi + t_lo)
    return mid[:, None] + half[:, None] * x[None, :], half[:, None] * wts[None, :]


def _quadrature(t_lo, t_hi, m_v, s_v, m_z, beta, s_c, R):
    """Composite Gauss-Legendre over ``[t_lo, t_hi]`` with panels graded to the chord layer.

    Returns the integral and the per-node integrand values and abscissae (for window refinement).
    """
    span = t_hi - t_lo
    t_mid = 0.5 * (t_lo + t_hi)
    # The chord factor D(mu_c / s_c, w / s_c) changes fastest where w = R cos t ~ |mu_c|.
    v_mid = R * np.sin(t_mid)
    mu_mid = np.abs(m_z + beta * (v_mid - m_v))
    t_layer = np.arccos(np.minimum(mu_mid / R, 1.0)) * np.where(t_mid < 0.0, -1.0, 1.0)
    sin_l = np.abs(np.sin(t_layer))
    tau = np.minimum(12.0 * s_c / (R * np.maximum(sin_l, 1e-300)), np.sqrt(24.0 * s_c / R))
    inside = (t_layer > t_lo) & (t_layer < t_hi) | (np.abs(t_layer - t_lo) <= tau) | (np.abs(t_layer - t_hi) <= tau)
    b2 = np.where(inside, np.clip(t_layer, t_lo, t_hi), t_mid)
    b1 = np.where(inside, np.maximum(t_lo, b2 - tau), t_lo + 0.25 * span)
    b3 = np.where(inside, np.minimum(t_hi, b2 + tau), t_hi - 0.25 * span)
    # Avoid empty outer panels when the layer sits at the window edge.
    t_nodes = []
    w_nodes = []
    for lo, hi in ((t_lo, b1), (b1, b2), (b2, b3), (b3, t_hi)):
        tn, wn = _panel_nodes(lo, hi, _GL_MAIN)
        t_nodes.append(tn)
        w_nodes.append(wn)
    t = np.concatenate(t_nodes, axis=1)
    wq = np.concatenate(w_nodes, axis=1)
    Rc = R[:, None]
    v = Rc * np.sin(t)
    half_chord = Rc * np.cos(t)
    zv = (v - m_v[:, None]) / s_v[:, None]
    outer = np.exp(-0.5 * zv * zv) * (_INV_SQRT_2PI / s_v[:, None])
    mu_c = m_z[:, None] + beta[:, None] * (v - m_v[:, None])
    inv_sc = 1.0 / s_c[:, None]
    shape = t.shape
    d = chord_probability((mu_c * inv_sc).ravel(), np.maximum(half_chord * inv_sc, 0.0).ravel())
    integrand = outer * d.reshape(shape) * half_chord
    return np.sum(integrand * wq, axis=1), integrand, t


def _integrate(m_v, s_v, m_z, beta, s_c, R):
    """The 1-D integral of the module docstring, vectorised over 1-D arrays (all finite, > 0)."""
    # Window of the outer Gaussian, in v, relative to its maximum over [-R, R].
    a_mv = np.abs(m_v)
    inner = a_mv <= R
    reach = np.sqrt((a_mv - R) ** 2 + (2.0 * _SUPPORT_LOG) * s_v * s_v)
    v_lo = np.where(inner, m_v - _SUPPORT_K * s_v, np.where(m_v > 0.0, m_v - reach, -R))
    v_hi = np.where(inner, m_v + _SUPPORT_K * s_v, np.where(m_v > 0.0, R, m_v + reach))
    t_lo = np.arcsin(np.clip(v_lo / R, -1.0, 1.0))
    t_hi = np.arcsin(np.clip(v_hi / R, -1.0, 1.0))
    total, f, t = _quadrature(t_lo, t_hi, m_v, s_v, m_z, beta, s_c, R)
    # Refine the window to the support of the whole integrand (log-concave in v), twice at most.
    for _ in range(2):
        fmax = f.max(axis=1, keepdims=True)
        keep = f >= fmax * 1e-22
        order = np.argsort(t, axis=1)
        ts = np.take_along_axis(t, order, axis=1)
        ks = np.take_along_axis(keep, order, axis=1)
        n_nodes = ts.shape[1]
        first = np.argmax(ks, axis=1)
        last = n_nodes - 1 - np.argmax(ks[:, ::-1], axis=1)
        rows = np.arange(ts.shape[0])
        new_lo = np.where(first > 0, ts[rows, np.maximum(first - 1, 0)], t_lo)
        new_hi = np.where(last < n_nodes - 1, ts[rows, np.minimum(last + 1, n_nodes - 1)], t_hi)
        redo = (fmax[:, 0] > 0.0) & ((new_hi - new_lo) < 0.5 * (t_hi - t_lo))
        if not redo.any():
            break
        r = np.nonzero(redo)[0]
        t_lo = t_lo.copy()
        t_hi = t_hi.copy()
        t_lo[r], t_hi[r] = new_lo[r], new_hi[r]
        tot_r, f_r, t_r = _quadrature(t_lo[r], t_hi[r], m_v[r], s_v[r], m_z[r], beta[r], s_c[r], R[r])
        total[r] = tot_r
        f = f.copy()
        t = t.copy()
        f[r], t[r] = f_r, t_r
        f[~redo] = 1.0  # settled rows never redo
        t[~redo] = np.linspace(0.0, 1.0, n_nodes)
    return total


def disc_probability(mean_x, mean_y, c_xx, c_xy, c_yy, R) -> np.ndarray:
    """Core of ``collision_probability`` on validated 1-D float arrays (no NaN, R >= 0)."""
    n = mean_x.shape[0]
    out = np.full(n, np.nan)
    if n == 0:
        return out
    half_tr = 0.5 * (c_xx + c_yy)
    half_diff = 0.5 * (c_xx - c_yy)
    rad = np.hypot(half_diff, c_xy)
    lam1 = half_tr + rad
    det = accurate_det2(c_xx, c_xy, c_yy)
    lam2 = np.where(lam1 > 0.0, det / np.where(lam1 > 0.0, lam1, 1.0), 0.0)
    lam2 = np.maximum(lam2, 0.0)
    phi = 0.5 * np.arctan2(2.0 * c_xy, c_xx - c_yy)  # major axis angle
    cphi, sphi = np.cos(phi), np.sin(phi)
    m_major = cphi * mean_x + sphi * mean_y
    m_minor = -sphi * mean_x + cphi * mean_y
    dist = np.hypot(mean_x, mean_y)
    s1 = np.sqrt(lam1)
    s2 = np.sqrt(lam2)

    done = np.zeros(n, dtype=bool)
    m = R == 0.0
    out[m] = 0.0
    done |= m
    m = ~done & np.isinf(R)
    out[m] = 1.0
    done |= m
    m = ~done & (np.isinf(mean_x) | np.isinf(mean_y))
    out[m] = 0.0
    done |= m
    # Rank 0: a point mass.
    m = ~done & (lam1 == 0.0)
    out[m] = np.where(dist[m] < R[m], 1.0, np.where(dist[m] == R[m], 0.5, 0.0))
    done |= m
    # Whole covariance well inside the disc: outside mass < exp(-40.5).
    m = ~done & (R - dist >= 9.0 * s1)
    out[m] = 1.0
    done |= m
    # Rank 1: a 1-D Gaussian along the major axis; probability of the chord it crosses.
    m = ~done & (lam2 == 0.0)
    if m.any():
        c = np.abs(m_minor[m])
        Rm = R[m]
        h = np.sqrt(np.maximum((Rm - c) * (Rm + c), 0.0))
        out[m] = np.where(c < Rm, chord_probability(m_major[m] / s1[m], h / s1[m]), 0.0)
    done |= m
    # Exactly isotropic: eq. (3) closed form.
    m = ~done & (lam1 == lam2)
    if m.any():
        s = s1[m]
        out[m] = complementary_marcum_q1(dist[m] / s, R[m] / s, (dist[m] - R[m]) / s)
    done |= m

    idx = np.nonzero(~done)[0]
    if idx.size == 0:
        return out
    # Outer axis: the minor principal axis (needles crossing the disc), or the normal of the
    # circle at its Mahalanobis-closest point (mean outside, or disc large against the covariance):
    # the mass then lies against the disc edge at the end of the outer axis.
    mi, ni, s1i, s2i, Ri = m_major[idx], m_minor[idx], s1[idx], s2[idx], R[idx]
    tangent = ((dist[idx] > Ri) & (s1i < 3.0 * s2i)) | (Ri > 4.0 * s1i)
    grid = np.linspace(0.0, 2.0 * np.pi, 64, endpoint=False)
    cg, sg = np.cos(grid), np.sin(grid)
    inv1 = 1.0 / (s1i * s1i)
    inv2 = 1.0 / (s2i * s2i)
    qg = ((Ri[:, None] * cg - mi[:, None]) ** 2) * inv1[:, None] + ((Ri[:, None] * sg - ni[:, None]) ** 2) * inv2[:, None]
    th = grid[np.argmin(qg, axis=1)]
    for _ in range(6):
        c, s_ = np.cos(th), np.sin(th)
        du = Ri * c - mi
        dv = Ri * s_ - ni
        g1 = -du * Ri * s_ * inv1 + dv * Ri * c * inv2
        g2 = (Ri * s_) ** 2 * inv1 - du * Ri * c * inv1 + (Ri * c) ** 2 * inv2 - dv * Ri * s_ * inv2
        step = np.where(g2 > 0.0, -g1 / np.where(g2 > 0.0, g2, 1.0), 0.0)
        th = th + np.clip(step, -0.1, 0.1)
    # Unit outer vector in the original frame: principal-frame angle th rotated by phi.
    ang = th + phi[idx]
    ex = np.where(tangent, np.cos(ang), -sphi[idx])
    ey = np.where(tangent, np.sin(ang), cphi[idx])
    cxx, cxy, cyy = c_xx[idx], c_xy[idx], c_yy[idx]
    s_vv = np.where(tangent, ex * ex * cxx + 2.0 * ex * ey * cxy + ey * ey * cyy, lam2[idx])
    s_vz = np.where(tangent, (ex * ex - ey * ey) * cxy + ex * ey * (cyy - cxx), 0.0)
    mxi, myi = mean_x[idx], mean_y[idx]
    m_v = np.where(tangent, ex * mxi + ey * myi, m_minor[idx])
    m_z = np.where(tangent, -ey * mxi + ex * myi, m_major[idx])
    s_v = np.sqrt(s_vv)
    beta = s_vz / s_vv
    s_c = np.sqrt(np.where(tangent, det[idx] / s_vv, lam1[idx]))
    res = np.empty(idx.size)
    for start in range(0, idx.size, _CHUNK):
        sl = slice(start, start + _CHUNK)
        res[sl] = _integrate(m_v[sl], s_v[sl], m_z[sl], beta[sl], s_c[sl], Ri[sl])
    out[idx] = np.clip(res, 0.0, 1.0)
    return out
