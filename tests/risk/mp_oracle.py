"""Independent high-precision references for the collision probability (mpmath only, no uavdaa code).

* ``marcum_p(a, b)``: ``1 - Q_1(a, b) = exp(-(a^2 + b^2)/2) sum_{k>=1} (b/a)^k I_k(ab)`` (all terms
  positive, summed until the tail is below 1e-45 of the sum), ``a = 0`` in closed form.
* ``disc_p(mean, cov, R)``: eq. (1) as the 1-D integral along the *major* principal axis (the
  library integrates along the minor one),

      P = int_{-R}^{R} N(x; mu, s1^2) [Phi((h - mv)/s2) - Phi((-h - mv)/s2)] dx,  h = sqrt(R^2 - x^2),

  with ``x = R sin t``, all in 40-digit arithmetic (eigen-decomposition included).  The range of
  ``t`` is cut to where the 2-D density exceeds ``exp(-60)`` of its maximum on the disc (the
  projection of the Mahalanobis ellipse ``d_min^2 + 120`` on the major axis), and split at a
  uniform grid, at half-sigma steps of the outer Gaussian and at half-sigma steps of the chord
  factor's edge ``h = |mv| + k s2 / 2``.  The integrand is divided by its largest sampled value
  (``mp.quad`` stops on an absolute error estimate, so a 1e-90 integrand would otherwise be
  "converged" at once).  Each piece is integrated by tanh-sinh and by Gauss-Legendre;
  ``disc_p_checked`` returns the value and the relative disagreement of the two.
* ``disc_p_polar(mean, cov, R)``: the same probability in polar coordinates about the disc centre
  with the radial integral in closed form, as a cross-check of ``disc_p`` on moderate cases.
"""

from __future__ import annotations

import itertools

import mpmath as mp

DPS = 40
_L_WINDOW = 60


def marcum_p(a, b):
    with mp.workdps(DPS):
        a = mp.mpf(a)
        b = mp.mpf(b)
        if b == 0:
            return mp.mpf(0)
        if a == 0:
            return -mp.expm1(-b * b / 2)
        x = a * b
        logz = mp.log(b / a)
        pref = -(a * a + b * b) / 2
        total = mp.mpf(0)
        k = 1
        while True:
            term = mp.exp(pref + k * logz) * mp.besseli(k, x)
            total += term
            if k > b * b and term < total * mp.mpf(10) ** -45:
                return total
            k += 1


def _principal(mean, cov):
    """Major-axis mean, |minor-axis mean|, sigma1 >= sigma2, from the exact (double) inputs."""
    p = mp.mpf(cov[0][0])
    q = (mp.mpf(cov[0][1]) + mp.mpf(cov[1][0])) / 2
    r = mp.mpf(cov[1][1])
    mx, my = mp.mpf(mean[0]), mp.mpf(mean[1])
    half_tr = (p + r) / 2
    rad = mp.sqrt(((p - r) / 2) ** 2 + q * q)
    lam1 = half_tr + rad
    lam2 = (p * r - q * q) / lam1
    phi = mp.atan2(2 * q, p - r) / 2
    mu = mp.cos(phi) * mx + mp.sin(phi) * my
    mv = -mp.sin(phi) * mx + mp.cos(phi) * my
    return abs(mu), abs(mv), mp.sqrt(lam1), mp.sqrt(lam2)


def _dmin2(mu, mv, s1, s2, R):
    """Squared Mahalanobis distance from the mean (first quadrant) to the disc."""
    if mu * mu + mv * mv <= R * R:
        return mp.mpf(0)

    def q(th):
        return ((R * mp.cos(th) - mu) / s1) ** 2 + ((R * mp.sin(th) - mv) / s2) ** 2

    n = 2000
    ths = [mp.pi / 2 * k / n for k in range(n + 1)]
    vals = [q(th) for th in ths]
    k = min(range(n + 1), key=lambda i: vals[i])
    lo = ths[max(k - 1, 0)]
    hi = ths[min(k + 1, n)]
    g = (mp.sqrt(5) - 1) / 2
    a, b = lo, hi
    c, d = b - g * (b - a), a + g * (b - a)
    for _ in range(160):
        if q(c) < q(d):
            b = d
        else:
            a = c
        c, d = b - g * (b - a), a + g * (b - a)
    return min(q((a + b) / 2), vals[k])


def _pieces(mu, mv, s1, s2, R, n_uniform):
    d2 = _dmin2(mu, mv, s1, s2, R)
    D = mp.sqrt(d2 + 2 * _L_WINDOW)
    x_lo = max(-R, mu - D * s1)
    x_hi = min(R, mu + D * s1)
    y_lo = mv - D * s2  # disc points with |x| > sqrt(R^2 - y_lo^2) have y < y_lo
    if y_lo > 0:
        cap = mp.sqrt(max(R * R - y_lo * y_lo, 0))
        x_lo = max(x_lo, -cap)
        x_hi = min(x_hi, cap)
    t_a = mp.asin(x_lo / R)
    t_b = mp.asin(x_hi / R)
    pts = set(mp.linspace(t_a, t_b, n_uniform + 1))
    kmax = int(2 * D) + 1
    for k in range(-kmax, kmax + 1):
        x = mu + k * s1 / 2
        if x_lo < x < x_hi:
            pts.add(mp.asin(x / R))
        h = mv + k * s2 / 2
        if 0 < h < R:
            t = mp.acos(h / R)
            for tt in (t, -t):
                if t_a < tt < t_b:
                    pts.add(tt)
    return sorted(pts)


def _integrand(mu, mv, s1, s2, R):
    sq2 = mp.sqrt(2)
    norm = 1 / (mp.sqrt(2 * mp.pi) * s1)

    def chord(h):
        lo = (mv - h) / (sq2 * s2)
        hi = (mv + h) / (sq2 * s2)
        if lo >= 0:
            return (mp.erfc(lo) - mp.erfc(hi)) / 2
        return (mp.erf(hi) + mp.erf(-lo)) / 2

    def f(t):
        x = R * mp.sin(t)
        h = R * mp.cos(t)
        z = (x - mu) / s1
        return mp.exp(-z * z / 2) * norm * chord(h) * h

    return f


def disc_p_checked(mean, cov, R, n_uniform=24):
    """``(P, rel)``: tanh-sinh value and its relative difference from Gauss-Legendre."""
    with mp.workdps(DPS):
        R = mp.mpf(R)
        mu, mv, s1, s2 = _principal(mean, cov)
        f = _integrand(mu, mv, s1, s2, R)
        pts = _pieces(mu, mv, s1, s2, R, n_uniform)
        # mp.quad stops on an *absolute* error below 2^-prec: scale the integrand to O(1).
        mids = [(a + b) / 2 for a, b in itertools.pairwise(pts)]
        scale = max(f(t) for t in pts + mids)
        if scale == 0:
            return mp.mpf(0), mp.mpf(0)

        def g(t):
            return f(t) / scale

        p_ts = mp.quad(g, pts, method="tanh-sinh") * scale
        p_gl = mp.quad(g, pts, method="gauss-legendre") * scale
        rel = abs(p_ts - p_gl) / p_ts if p_ts > 0 else mp.inf
        return p_ts, rel


def disc_p(mean, cov, R):
    return disc_p_checked(mean, cov, R)[0]


def disc_p_polar(mean, cov, R, n_pieces=256):
    with mp.workdps(DPS):
        R = mp.mpf(R)
        mu, mv, s1, s2 = _principal(mean, cov)
        det = s1 * s1 * s2 * s2
        q0 = mu * mu / (s1 * s1) + mv * mv / (s2 * s2)
        sq2 = mp.sqrt(2)

        def g(th):
            c, s = mp.cos(th), mp.sin(th)
            A = c * c / (s1 * s1) + s * s / (s2 * s2)
            B = mu * c / (s1 * s1) + mv * s / (s2 * s2)
            r0 = B / A
            sd = 1 / mp.sqrt(A)
            qperp = q0 - B * B / A
            rad = sd * sd * (mp.exp(-q0 / 2) - mp.exp(-(qperp + (R - r0) ** 2 / (sd * sd)) / 2))
            rad += r0 * sd * mp.sqrt(mp.pi / 2) * mp.exp(-qperp / 2) * (
                mp.erf((R - r0) / (sq2 * sd)) + mp.erf(r0 / (sq2 * sd))
            )
            return rad / (2 * mp.pi * mp.sqrt(det))

        return mp.quad(g, mp.linspace(0, 2 * mp.pi, n_pieces + 1))
