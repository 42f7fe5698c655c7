"""Scalar special functions for the Numba kernels of the risk layer (``erfcx``, ``i0e``, ``i1e``).

SciPy's versions cannot be called from cached ``numba.njit`` code, so the few needed are written
here to full double precision on the ranges the kernels use:

* ``erfcx(x) = exp(x^2) erfc(x)`` for ``x >= 0``: ``exp`` of the exactly split square times the
  C library ``erfc`` (relative error ~1 ulp up to its underflow) below 26, the asymptotic series
  ``(x sqrt(pi))^-1 sum (-1)^k (2k-1)!! / (2x^2)^k`` (10 terms, error < 1e-17) above.
* ``i0e_large(x)``, ``i1e_large(x)`` (``exp(-x) I_nu(x)``) for ``x >= 20``: Hankel's asymptotic
  series summed to its smallest term, whose size ~exp(-2x) < 1e-17 is then the error.
"""

from __future__ import annotations

import math

import numba

_SQRT_PI = math.sqrt(math.pi)
_INV_SQRT_2PI = 1.0 / math.sqrt(2.0 * math.pi)
_SPLIT = 134217729.0  # 2^27 + 1, Veltkamp splitting


@numba.njit(cache=True, inline="always")
def two_product(a, b):
    """``a * b = p + e`` exactly (Dekker); valid without FMA and away from overflow."""
    p = a * b
    ca = _SPLIT * a
    a_hi = ca - (ca - a)
    a_lo = a - a_hi
    cb = _SPLIT * b
    b_hi = cb - (cb - b)
    b_lo = b - b_hi
    e = ((a_hi * b_hi - p) + a_hi * b_lo + a_lo * b_hi) + a_lo * b_lo
    return p, e


@numba.njit(cache=True)
def erfcx(x):
    """Scaled complementary error function ``exp(x^2) erfc(x)`` for ``x >= 0`` (NaN passes)."""
    if x < 26.0:
        if x < 0.5:
            return math.exp(x * x) * math.erfc(x)
        p, e = two_product(x, x)
        return math.exp(p) * math.erfc(x) * (1.0 + e)
    inv = 0.5 / (x * x)
    term = 1.0
    total = 1.0
    for k in range(1, 11):
        term *= -(2.0 * k - 1.0) * inv
        total += term
    return total / (x * _SQRT_PI)


@numba.njit(cache=True)
def _hankel_ie(nu2x4, x):
    """``sqrt(2 pi x) exp(-x) I_nu(x)`` by Hankel's series, ``nu2x4 = 4 nu^2``, ``x >= 20``."""
    term = 1.0
    total = 1.0
    inv8x = 1.0 / (8.0 * x)
    prev = 1.0
    for k in range(1, 80):
        odd = 2.0 * k - 1.0
        term *= -(nu2x4 - odd * odd) * inv8x / k
        mag = abs(term)
        if mag >= prev:  # the asymptotic series starts to diverge: stop at the smallest term
            break
        total += term
        if mag < 1e-18 * abs(total):
            break
        prev = mag
    return total


@numba.njit(cache=True)
def i0e_large(x):
    """``exp(-x) I_0(x)`` for ``x >= 20``."""
    return _hankel_ie(0.0, x) * _INV_SQRT_2PI / math.sqrt(x)


@numba.njit(cache=True)
def i1e_large(x):
    """``exp(-x) I_1(x)`` for ``x >= 20``."""
    return _hankel_ie(4.0, x) * _INV_SQRT_2PI / math.sqrt(x)
