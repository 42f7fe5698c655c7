"""Complementary Marcum function ``1 - Q_1(a, b)`` to full double precision (Numba kernels).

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

Branches (chosen per element):

R1  ``a < b``, ``b < 0.1``: double power series of the Poisson mixture (P is small there, so
    ``1 - Q`` would cancel).
R2  ``x < 1e-8``: three-term Bessel series.
R3  ``x <= 20`` or ``zeta < 0.2``: Bessel series, ``Ie_k`` by Miller's backward recurrence
    normalised with ``Ie_0 + 2 sum Ie_k = 1`` (``x <= 20``) or by forward recurrence from
    ``Ie_0, Ie_1`` (``x > 20``, only 27 terms needed and the forward error growth is bounded).
R4  ``x > 20`` and ``zeta >= 0.2``: the uniform expansion in ``1/(2x)`` with the pole integral
    ``K_n = int_0^inf exp(-u^2) u^{2n} / (u^2 + delta^2) du`` by forward recurrence.

Relative error below ~2e-13 for all ``P >= 1e-300`` (tests against 40-digit mpmath).  The cost is
bounded (at most ~60 loop iterations), so the scalar kernel also serves the guidance loop.
"""

from __future__ import annotations

import math

import numba
import numpy as np

from uavdaa.risk._special import erfcx, i0e_large, i1e_large

__all__ = ["complementary_marcum_q1", "isotropic_p", "marcum_p"]

_SQRT2 = math.sqrt(2.0)
_SQRT_PI = math.sqrt(math.pi)
# Exponent beyond which exp(-delta^2) * (anything <= 1) underflows to 0 in double precision.
_UNDERFLOW_DELTA2 = 760.0


@numba.njit(cache=True)
def _branch_r1(a, b):
    """``a < b < 0.1``: ``P = e^{-(l+y)} sum_j (l y)^j / j!^2 E_j(y)``, ``E_j = sum_m y^m j!/(j+m)!``."""
    lam = 0.5 * a * a
    y = 0.5 * b * b
    ly = lam * y
    # E_j by the stable backward recurrence E_j = y / (j + 1) * (1 + E_{j+1}); j <= 6 kept.
    e_next = 0.0
    e0 = e1 = e2 = e3 = e4 = e5 = e6 = 0.0
    for j in range(18, -1, -1):
        e_next = y / (j + 1) * (1.0 + e_next)
        if j == 6:
            e6 = e_next
        elif j == 5:
            e5 = e_next
        elif j == 4:
            e4 = e_next
        elif j == 3:
            e3 = e_next
        elif j == 2:
            e2 = e_next
        elif j == 1:
            e1 = e_next
        elif j == 0:
            e0 = e_next
    total = 0.0
    coef = 1.0
    for j in range(7):
        ej = (e0, e1, e2, e3, e4, e5, e6)[j]
        total += coef * ej
        coef = coef * ly / ((j + 1.0) * (j + 1.0))
    return math.exp(-(lam + y)) * total


@numba.njit(cache=True)
def _miller_sums(x, zeta):
    """``(Ie_0(x), sum_{k>=1} zeta^k Ie_k(x))`` by Miller's backward recurrence (``x <= 20``)."""
    n_start = math.ceil(x + 9.0 * math.sqrt(x) + 14.0)
    y_next = 0.0
    y_cur = 1.0
    horner = 0.0
    tail = 0.0
    two_over_x = 2.0 / x
    for k in range(n_start, 0, -1):
        horner = zeta * (y_cur + horner)
        tail += y_cur
        y_prev = (k * two_over_x) * y_cur + y_next
        y_next = y_cur
        y_cur = y_prev
    norm = y_cur + 2.0 * tail
    return y_cur / norm, horner / norm


@numba.njit(cache=True)
def _forward_sums(x, zeta):
    """``(Ie_0(x), sum_{k>=1} zeta^k Ie_k(x))`` by forward recurrence (``x > 20``, ``zeta < 0.2``)."""
    ie_prev = i0e_large(x)
    ie_cur = i1e_large(x)
    ie0 = ie_prev
    total = zeta * ie_cur
    zk = zeta
    two_over_x = 2.0 / x
    for k in range(1, 27):
        ie_next = ie_prev - (k * two_over_x) * ie_cur
        ie_prev = ie_cur
        ie_cur = ie_next
        zk = zk * zeta
        total += zk * ie_cur
    return ie0, total


@numba.njit(cache=True)
def _pole_sum(a, b, delta, x):
    """``J = (1/2pi) int_0^pi exp(-x(1-cos t)) P_zeta(t) dt`` for ``x > 20`` (branch R4)."""
    if x < 60.0:
        n_terms = 34
    elif x < 200.0:
        n_terms = 18
    else:
        n_terms = 12
    two_x = 2.0 * x
    d2 = delta * delta
    dk = 0.5 * math.pi * erfcx(delta)  # delta * K_0
    total = dk
    c_n = 1.0
    gamma_half = _SQRT_PI  # Gamma(n - 1/2) for n = 1
    weight = 1.0
    for n in range(1, n_terms + 1):
        dk = delta * (0.5 * gamma_half) - d2 * dk  # delta * K_n
        gamma_half *= n - 0.5
        c_n *= (2.0 * n - 1.0) / (2.0 * n)
        weight = weight / two_x
        total += (c_n * weight) * dk
    return (a + b) / (_SQRT2 * math.pi) * total / math.sqrt(two_x)


@numba.njit(cache=True)
def marcum_p(a, b, d):
    """``1 - Q_1(a, b)`` for finite ``a, b >= 0``; ``d`` is ``a - b``, possibly more accurate.

    Passing ``d = (rho - R) / s`` instead of ``a - b`` keeps the relative accuracy of deep tails,
    where ``P ~ exp(-(a - b)^2 / 2)``.
    """
    if b == 0.0:
        return 0.0
    delta2 = 0.5 * d * d
    outside = d > 0.0  # mean outside the disc: a > b
    if outside and delta2 > _UNDERFLOW_DELTA2:
        return 0.0
    if not outside and delta2 > 40.0:  # Q < 4e-18: P rounds to 1
        return 1.0
    if a == 0.0:
        return -math.expm1(-0.5 * b * b)
    if not outside and b < 0.1:
        return _branch_r1(a, b)
    x = a * b
    big = max(a, b)
    zeta = min(a, b) / big
    if x < 1e-8:
        ex = math.exp(-x)
        ie0 = ex * (1.0 + 0.25 * x * x)
        ie1 = ex * (0.5 * x) * (1.0 + 0.125 * x * x)
        ie2 = ex * (0.125 * x * x)
        s1 = zeta * ie1 + zeta * zeta * ie2
        pref = math.exp(-delta2)
        if outside:
            return pref * s1
        return 1.0 - pref * (ie0 + s1)
    if x > 20.0 and zeta >= 0.2:
        jsum = _pole_sum(a, b, math.sqrt(delta2), x)
        half_ie0 = 0.5 * i0e_large(x)
        pref = math.exp(-delta2)
        if outside:
            return pref * (jsum - half_ie0)
        return 1.0 - pref * (jsum + half_ie0)
    if x <= 20.0:
        ie0, s1 = _miller_sums(x, zeta)
    else:
        ie0, s1 = _forward_sums(x, zeta)
    pref = math.exp(-delta2)
    if outside:
        return pref * s1
    return 1.0 - pref * (ie0 + s1)


@numba.njit(cache=True)
def isotropic_p(rho, s, R):
    """Eq. (3) for scalar floats with the degenerate cases (``s = sqrt(sigma_x sigma_y)``).

    NaN in -> NaN; ``R = inf`` -> 1 (NaN if also ``rho = inf``); ``R = 0`` -> 0; ``rho = inf`` -> 0;
    ``s = 0`` -> indicator of ``rho < R`` (0.5 on the circle); ``s = inf`` -> 0.
    """
    if math.isnan(rho) or math.isnan(s) or math.isnan(R):
        return math.nan
    if math.isinf(R):
        if math.isinf(rho):
            return math.nan
        return 1.0
    if R == 0.0:
        return 0.0
    if math.isinf(rho):
        return 0.0
    if s == 0.0:
        if rho < R:
            return 1.0
        if rho == R:
            return 0.5
        return 0.0
    if math.isinf(s):
        return 0.0
    return marcum_p(rho / s, R / s, (rho - R) / s)


@numba.njit(cache=True)
def _isotropic_batch_serial(rho, sx, sy, R, out):
    for i in range(out.shape[0]):
        out[i] = isotropic_p(rho[i], math.sqrt(sx[i] * sy[i]), R[i])


@numba.njit(cache=True, parallel=True)
def _isotropic_batch_parallel(rho, sx, sy, R, out):
    for i in numba.prange(out.shape[0]):
        out[i] = isotropic_p(rho[i], math.sqrt(sx[i] * sy[i]), R[i])


@numba.njit(cache=True)
def _marcum_batch(a, b, d, out):
    for i in range(out.shape[0]):
        out[i] = marcum_p(a[i], b[i], d[i])


# Below this many elements the thread start-up of the parallel kernel costs more than it saves.
PARALLEL_MIN = 4096


def isotropic_batch(rho, sx, sy, R) -> np.ndarray:
    """Eq. (3) over equal-length contiguous float64 1-D arrays (validated by the caller)."""
    out = np.empty(rho.shape[0])
    if out.shape[0] >= PARALLEL_MIN:
        _isotropic_batch_parallel(rho, sx, sy, R, out)
    else:
        _isotropic_batch_serial(rho, sx, sy, R, out)
    return out


def complementary_marcum_q1(a, b, d=None) -> np.ndarray:
    """``1 - Q_1(a, b)`` for finite ``a >= 0``, ``b >= 0`` (arrays of equal shape).

    ``d`` optionally gives ``a - b`` computed more accurately by the caller (e.g. ``(rho - R)/s``).
    """
    a = np.asarray(a, dtype=np.float64)
    b = np.asarray(b, dtype=np.float64)
    d = a - b if d is None else np.asarray(d, dtype=np.float64)
    shape = a.shape
    a, b, d = (np.ascontiguousarray(x.ravel()) for x in (a, b, d))
    out = np.empty(a.shape[0])
    _marcum_batch(a, b, d, out)
    return out.reshape(shape)
