"""Independent 40-digit references for the collision probability (mpmath only, no uavdaa code).

* ``marcum_p(a, b)``: ``1 - Q_1(a, b) = exp(-(a^2 + b^2)/2) sum_{k>=1} (b/a)^k I_k(ab)`` (all terms
  positive, summed until the tail is below 1e-45 of the sum), ``a = 0`` in closed form.
* ``disc_p(mean, cov, R)``: eq. (1) as the 1-D integral along the *major* principal axis,
  ``int_{-R}^{R} N(x; mu, s1^2) [Phi((mv + h)/s2) - Phi((mv - h)/s2)] dx`` with ``h = sqrt(R^2-x^2)``,
  ``x = R sin t``, tanh-sinh quadrature on many sub-intervals (uniform, graded to both ends, and
  refined around the Gaussian centre and the chord layers ``h = |mv| +- k s2``).
* ``disc_p_polar(mean, cov, R)``: the same probability in polar coordinates about the disc centre
  with the radial integral in closed form, as a cross-check of ``disc_p``.
"""

from __future__ import annotations

import mpmath as mp

DPS = 40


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
    p, q, r = (mp.mpf(cov[0][0]), mp.mpf((cov[0][1] + cov[1][0]) / 2), mp.mpf(cov[1][1]))
    mx, my = mp.mpf(mean[0]), mp.mpf(mean[1])
    half_tr = (p + r) / 2
    rad = mp.sqrt(((p - r) / 2) ** 2 + q * q)
    lam1 = half_tr + rad
    lam2 = (p * r - q * q) / lam1 if lam1 > 0 else mp.mpf(0)
    phi = mp.atan2(2 * q, p - r) / 2
    mu = mp.cos(phi) * mx + mp.sin(phi) * my
    mv = -mp.sin(phi) * mx + mp.cos(phi) * my
    return mu, mv, mp.sqrt(lam1), mp.sqrt(lam2)


def disc_p(mean, cov, R):
    with mp.workdps(DPS):
        R = mp.mpf(R)
        mu, mv, s1, s2 = _principal(mean, cov)
        mv = abs(mv)
        sq2 = mp.sqrt(2)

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
            return mp.exp(-z * z / 2) / (mp.sqrt(2 * mp.pi) * s1) * chord(h) * h

        half = mp.pi / 2
        pts = set(mp.linspace(-half, half, 33))
        for k in range(1, 13):
            eps = mp.mpf(10) ** (-k / mp.mpf(2))
            pts.add(half - eps)
            pts.add(-half + eps)
        for j in range(-12, 13):
            x = mu + j * s1 * mp.mpf("0.75")
            if abs(x) < R:
                pts.add(mp.asin(x / R))
        for j in range(-16, 17):
            h = mv + j * s2 * mp.mpf("0.5")
            if 0 < h < R:
                t = mp.acos(h / R)
                pts.add(t)
                pts.add(-t)
        pts = sorted(pts)
        return mp.quad(f, pts, maxdegree=8)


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
