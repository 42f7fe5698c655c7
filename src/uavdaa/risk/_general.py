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
    span = t_hi - t_lo
    # End layers of the chord factor where w = R cos t ~ |mu_c| + 12 s_c.
    mu_hi = np.abs(m_z + beta * (R - m_v))
    mu_lo = np.abs(m_z + beta * (-R - m_v))
    tau_hi = np.minimum((mu_hi + 12.0 * s_c) / R, 0.25 * span)
    tau_lo = np.minimum((mu_lo + 12.0 * s_c) / R, 0.25 * span)
    at_hi = t_hi >= _HALF_PI
    at_lo = t_lo <= -_HALF_PI
    b1 = np.where(at_lo, t_lo + tau_lo, t_lo + 0.25 * span)
    b3 = np.where(at_hi, t_hi - tau_hi, t_hi - 0.25 * span)
    b2 = 0.5 * (b1 + b3)
    t_nodes = []
    w_nodes = []
    for lo, hi, gl in ((t_lo, b1, _GL_END), (b1, b2, _GL_MAIN), (b2, b3, _GL_MAIN), (b3, t_hi, _GL_END)):
        tn, wn = _panel_nodes(lo, hi, gl)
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
    return np.sum(integrand * wq, axis=1)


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
    # Outer axis: minor principal axis (needles) or the mean direction (round blobs).
    round_blob = s1[idx] < 3.0 * s2[idx]
    radial = round_blob & (dist[idx] > 0.0) & ((dist[idx] > R[idx]) | (R[idx] > 4.0 * s1[idx]))
    ex = np.where(radial, mean_x[idx] / np.where(radial, dist[idx], 1.0), -sphi[idx])
    ey = np.where(radial, mean_y[idx] / np.where(radial, dist[idx], 1.0), cphi[idx])
    cxx, cxy, cyy = c_xx[idx], c_xy[idx], c_yy[idx]
    s_vv = np.where(radial, ex * ex * cxx + 2.0 * ex * ey * cxy + ey * ey * cyy, lam2[idx])
    s_vz = np.where(radial, (ex * ex - ey * ey) * cxy + ex * ey * (cyy - cxx), 0.0)
    m_v = np.where(radial, dist[idx], m_minor[idx])
    m_z = np.where(radial, 0.0, m_major[idx])
    s_v = np.sqrt(s_vv)
    beta = s_vz / s_vv
    s_c = np.sqrt(np.where(radial, det[idx] / s_vv, lam1[idx]))
    Ri = R[idx]
    res = np.empty(idx.size)
    for start in range(0, idx.size, _CHUNK):
        sl = slice(start, start + _CHUNK)
        res[sl] = _integrate(m_v[sl], s_v[sl], m_z[sl], beta[sl], s_c[sl], Ri[sl])
    out[idx] = np.clip(res, 0.0, 1.0)
    return out
