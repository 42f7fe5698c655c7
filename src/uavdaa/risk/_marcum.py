"""Vectorised complementary Marcum function ``1 - Q_1(a, b)`` to full double precision.

This is the numerical core of eq. (3) of the paper.  With ``a = rho / s`` and ``b = R0 / s`` the
collision probability of the isotropic Gaussian is ``P = 1 - Q_1(a, b)``.  SciPy's
``scipy.special.chndtr`` (Boost) loses all relative accuracy once ``P`` drops below about 1e-60,
so the function is evaluated here with four branches, each free of cancellation where it is used.
Write ``x = a b``, ``zeta = min(a, b) / max(a, b)``, ``delta = |a - b| / sqrt(2)`` and
``Ie_k(x) = exp(-x) I_k(x)``; the exact identities used are

* ``a > b``:  ``P = exp(-delta^2) sum_{k>=1} zeta^k Ie_k(x)``,
* ``a < b``:  ``Q = exp(-delta^2) sum_{k>=0} zeta^k Ie_k(x)`` and ``P = 1 - Q``,

(Bessel series of the Marcum function, e.g. DLMF 10.35 with the generating function), and

* ``sum_k zeta^{|k|} Ie_k(x) = (1/pi) int_0^pi exp(-x(1 - cos t)) P_zeta(t) dt`` with the Poisson
  kernel ``P_zeta``; substituting ``u = sqrt(2x) sin(t/2)`` its pole sits at ``u = i delta`` and
  expanding ``(2x - u^2)^{-1/2}`` gives the large-``x`` expansion used in branch R4, whose leading
  term is the classical ``erfc((a - b)/sqrt 2) / 2``.

Branches (all vectorised, chosen per element):

R1  ``a < b``, ``b < 0.1``: double power series of the Poisson mixture (P is small there, so
    ``1 - Q`` would cancel).
R2  ``x < 1e-8``: three-term Bessel series.
R3  ``x <= 20`` or ``zeta < 0.2``: Bessel series, ``Ie_k`` by Miller's backward recurrence
    normalised with ``Ie_0 + 2 sum Ie_k = 1`` (``x <= 20``) or by forward recurrence from
    ``i0e, i1e`` (``x > 20``, only 27 terms needed and the forward error growth is bounded).
R4  ``x > 20`` and ``zeta >= 0.2``: the uniform expansion in ``1/(2x)`` with the pole integral
    ``K_n = int_0^inf exp(-u^2) u^{2n} / (u^2 + delta^2) du`` by forward recurrence.

The maths is written out in ``design/`` notes of the risk layer (docstring of
``uavdaa.risk.probability``).
"""

from __future__ import annotations

import numpy as np
from scipy import special

__all__ = ["complementary_marcum_q1"]

_SQRT2 = np.sqrt(2.0)
_SQRT_PI = np.sqrt(np.pi)

# Exponent beyond which exp(-delta^2) * (anything <= 1) underflows to 0 in double precision.
_UNDERFLOW_DELTA2 = 760.0


def _branch_r1(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """``a < b < 0.1``: ``P = e^{-(l+y)} sum_j (l y)^j / j!^2 E_j(y)``, ``E_j = sum_m y^m j!/(j+m)!``."""
    lam = 0.5 * a * a
    y = 0.5 * b * b
    ly = lam * y
    n_outer = 6
    # E_j by the stable backward recurrence E_j = y / (j + 1) * (1 + E_{j+1}).
    e_next = np.zeros_like(y)
    e_vals = [None] * (n_outer + 1)
    for j in range(n_outer + 12, -1, -1):
        e_next = y / (j + 1) * (1.0 + e_next)
        if j <= n_outer:
            e_vals[j] = e_next
    total = np.zeros_like(y)
    coef = np.ones_like(y)
    for j in range(n_outer + 1):
        total += coef * e_vals[j]
        coef = coef * ly / ((j + 1.0) * (j + 1.0))
    return np.exp(-(lam + y)) * total


def _miller_sums(x: np.ndarray, zeta: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Return ``(Ie_0(x), sum_{k>=1} zeta^k Ie_k(x))`` by Miller's backward recurrence (x <= 20)."""
    n_start = np.ceil(x + 9.0 * np.sqrt(x) + 14.0).astype(np.int64)
    n_max = int(n_start.max()) if n_start.size else 0
    y_next = np.zeros_like(x)  # y_{k+1}
    y_cur = np.zeros_like(x)  # y_k
    horner = np.zeros_like(x)
    norm_tail = np.zeros_like(x)
    two_over_x = 2.0 / x
    for k in range(n_max, 0, -1):
        y_cur = np.where(n_start == k, 1.0, y_cur)
        horner = zeta * (y_cur + horner)
        norm_tail += y_cur
        y_prev = (k * two_over_x) * y_cur + y_next
        y_next = y_cur
        y_cur = y_prev
    norm = y_cur + 2.0 * norm_tail
    return y_cur / norm, horner / norm


def _forward_sums(x: np.ndarray, zeta: np.ndarray, n_terms: int = 27) -> tuple[np.ndarray, np.ndarray]:
    """Return ``(Ie_0(x), sum_{k>=1} zeta^k Ie_k(x))`` by forward recurrence (x > 20, zeta < 0.2)."""
    ie_prev = special.i0e(x)
    ie_cur = special.i1e(x)
    ie0 = ie_prev
    total = zeta * ie_cur
    zk = zeta.copy()
    two_over_x = 2.0 / x
    for k in range(1, n_terms):
        ie_next = ie_prev - (k * two_over_x) * ie_cur
        ie_prev, ie_cur = ie_cur, ie_next
        zk = zk * zeta
        total += zk * ie_cur
    return ie0, total


def _pole_sum(a: np.ndarray, b: np.ndarray, delta: np.ndarray, x: np.ndarray) -> np.ndarray:
    """``J = (1/2pi) int_0^pi exp(-x(1-cos t)) P_zeta(t) dt`` for x > 20 (branch R4)."""
    n_terms = np.where(x < 60.0, 34, np.where(x < 200.0, 18, 12))
    m_max = int(n_terms.max())
    two_x = 2.0 * x
    d2 = delta * delta
    dk = 0.5 * np.pi * special.erfcx(delta)  # delta * K_0
    total = dk.copy()
    c_n = 1.0
    gamma_half = _SQRT_PI  # Gamma(n - 1/2) for n = 1
    weight = np.ones_like(x)
    for n in range(1, m_max + 1):
        dk = delta * (0.5 * gamma_half) - d2 * dk  # delta * K_n
        gamma_half *= n - 0.5
        c_n *= (2.0 * n - 1.0) / (2.0 * n)
        weight = weight / two_x
        total += np.where(n <= n_terms, (c_n * weight) * dk, 0.0)
    return (a + b) / (_SQRT2 * np.pi) * total / np.sqrt(two_x)


def complementary_marcum_q1(a, b, d=None) -> np.ndarray:
    """``1 - Q_1(a, b)`` for finite ``a >= 0``, ``b >= 0`` (arrays of equal shape).

    ``d`` optionally gives ``a - b`` computed more accurately by the caller (e.g. ``(rho - R)/s``),
    which keeps the relative accuracy of deep tails, where ``P ~ exp(-(a - b)^2 / 2)``.
    """
    a = np.asarray(a, dtype=np.float64)
    b = np.asarray(b, dtype=np.float64)
    d = a - b if d is None else np.asarray(d, dtype=np.float64)
    shape = a.shape
    a = a.ravel()
    b = b.ravel()
    d = d.ravel()
    out = np.empty_like(a)
    delta2 = 0.5 * d * d
    outside = d > 0.0  # mean outside the disc: a > b

    done = np.zeros(a.shape, dtype=bool)
    # Trivial cases.
    m = b == 0.0
    out[m] = 0.0
    done |= m
    m = ~done & outside & (delta2 > _UNDERFLOW_DELTA2)
    out[m] = 0.0
    done |= m
    m = ~done & ~outside & (delta2 > 40.0)  # Q < 4e-18: P rounds to 1
    out[m] = 1.0
    done |= m
    m = ~done & (a == 0.0)
    out[m] = -np.expm1(-0.5 * b[m] * b[m])
    done |= m

    # R1: small disc around a nearby mean.
    m = ~done & ~outside & (b < 0.1)
    if m.any():
        out[m] = _branch_r1(a[m], b[m])
    done |= m

    x = a * b
    big = np.maximum(a, b)
    zeta = np.where(big > 0.0, np.minimum(a, b) / np.where(big > 0.0, big, 1.0), 0.0)

    # R2: tiny x, three Bessel terms.
    m = ~done & (x < 1e-8)
    if m.any():
        xm, zm = x[m], zeta[m]
        ex = np.exp(-xm)
        ie0 = ex * (1.0 + 0.25 * xm * xm)
        ie1 = ex * (0.5 * xm) * (1.0 + 0.125 * xm * xm)
        ie2 = ex * (0.125 * xm * xm)
        s1 = zm * ie1 + zm * zm * ie2
        pref = np.exp(-delta2[m])
        out[m] = np.where(outside[m], pref * s1, 1.0 - pref * (ie0 + s1))
    done |= m

    # R4: large x, zeta not small.
    m = ~done & (x > 20.0) & (zeta >= 0.2)
    if m.any():
        am, bm, xm = a[m], b[m], x[m]
        dm = np.sqrt(delta2[m])
        jsum = _pole_sum(am, bm, dm, xm)
        half_ie0 = 0.5 * special.i0e(xm)
        pref = np.exp(-delta2[m])
        out[m] = np.where(outside[m], pref * (jsum - half_ie0), 1.0 - pref * (jsum + half_ie0))
    done |= m

    # R3: Bessel series.
    m = ~done
    if m.any():
        xm, zm = x[m], zeta[m]
        ie0 = np.empty_like(xm)
        s1 = np.empty_like(xm)
        small = xm <= 20.0
        if small.any():
            ie0[small], s1[small] = _miller_sums(xm[small], zm[small])
        if (~small).any():
            ie0[~small], s1[~small] = _forward_sums(xm[~small], zm[~small])
        pref = np.exp(-delta2[m])
        out[m] = np.where(outside[m], pref * s1, 1.0 - pref * (ie0 + s1))
    return out.reshape(shape)
