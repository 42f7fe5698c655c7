"""Collision probability of Lee, Shin & Tsourdos, section 3.1: eqs. (1)-(4) and (6).

The paper's eq. (3) replaces the relative-position error ellipse by an isotropic Gaussian of
variance ``s^2 = sigma_x sigma_y`` centred at the miss distance ``rho`` (eq. 4); the probability
that it falls in the disc of radius ``R0`` is then ``1 - Q_1(rho / s, R0 / s)`` (Marcum Q), the CDF
of a non-central chi-square with two degrees of freedom.  The general short-term-encounter case
(full covariance with correlation, any mean) is eq. (1) itself and is provided by
:func:`collision_probability`.  See ``docs/algorithm.md``, "Collision probability".

Numerics live in Numba kernels: ``_marcum`` (eq. 3, relative accuracy ~1e-13 down to 1e-300)
and ``_general`` (eq. 1, relative accuracy ~1e-10 or better, measured against mpmath);
:func:`pc_isotropic_scalar` is the eq. (3) kernel as called by compiled code (the guidance loop).
"""

from __future__ import annotations

import math

import numba
import numpy as np

from uavdaa.risk._general import WORK_SIZE, disc_p_work, disc_probability
from uavdaa.risk._marcum import isotropic_batch, isotropic_p

__all__ = [
    "collision_probability",
    "collision_probability_isotropic",
    "collision_probability_cylinder",
    "horizontal_cpa_time",
    "miss_distance",
    "pc_isotropic_scalar",
    "pc_vertical_scalar",
    "protected_radius",
    "vertical_probability",
]


def _as_float(name: str, value) -> np.ndarray:
    arr = np.asarray(value, dtype=np.float64)
    return arr


def _check_nonnegative(name: str, arr: np.ndarray) -> None:
    if np.any(arr < 0.0):  # NaN compares False and passes through as NaN
        raise ValueError(f"{name} must be non-negative, got a minimum of {np.nanmin(arr)!r}")


def collision_probability_isotropic(miss_distance, sigma_x, sigma_y, radius) -> np.ndarray:
    """Probability that the isotropic Gaussian of eq. (3) falls inside the protected disc.

    Parameters
    ----------
    miss_distance : array_like
        Mean distance ``rho`` of the relative position from the own ship, m (eq. 4), ``>= 0``.
    sigma_x, sigma_y : array_like
        Standard deviations of the relative position error, m, ``>= 0``.  Only the product
        enters: the Gaussian of eq. (3) has variance ``s^2 = sigma_x * sigma_y``.
    radius : array_like
        Disc radius ``R0``, m, ``>= 0`` (``inf`` allowed).

    Returns
    -------
    ndarray of float64
        ``P`` in [0, 1], broadcast shape of the inputs (0-d for scalars).

    Raises
    ------
    ValueError
        If any argument is negative (the message names the argument).

    Notes
    -----
    Eq. (3) integrates ``r exp(-(r^2 + rho^2) / 2 s^2) I_0(r rho / s^2) / s^2`` over
    ``0 <= r <= R0``, which is ``P = 1 - Q_1(rho / s, R0 / s)``
    ``= ncx2.cdf((R0/s)^2, df=2, nc=(rho/s)^2)``.  It is evaluated with Bessel series, a
    Poisson-mixture series and a uniform large-argument expansion (``uavdaa.risk._marcum``, a
    Numba kernel, parallel over large batches); the relative error is below ~2e-13 for all
    ``P >= 1e-300`` (``scipy.special.chndtr`` is wrong by orders of magnitude below ~1e-60), and
    the cost per element is bounded.  Degenerate inputs: ``radius == 0 -> 0``,
    ``radius == inf -> 1``; ``s == 0`` gives the limit indicator ``1`` if ``rho < R0``, ``0`` if
    ``rho > R0`` and ``0.5`` if ``rho == R0`` (the limit of ``P`` as ``s -> 0`` on the circle);
    ``miss_distance == inf`` gives 0 (NaN if ``radius`` is also inf); NaN in any argument gives
    NaN.

    Examples
    --------
    >>> float(collision_probability_isotropic(0.0, 1.0, 1.0, 1.0))  # 1 - exp(-1/2)
    0.3934693402873666
    >>> collision_probability_isotropic([0.0, 50.0, 200.0], 0.0, 10.0, 50.0)
    array([1. , 0.5, 0. ])
    """
    rho = _as_float("miss_distance", miss_distance)
    sx = _as_float("sigma_x", sigma_x)
    sy = _as_float("sigma_y", sigma_y)
    R = _as_float("radius", radius)
    for name, arr in (("miss_distance", rho), ("sigma_x", sx), ("sigma_y", sy), ("radius", R)):
        _check_nonnegative(name, arr)
    rho, sx, sy, R = np.broadcast_arrays(rho, sx, sy, R)
    shape = rho.shape
    rho, sx, sy, R = (np.ascontiguousarray(x).ravel() for x in (rho, sx, sy, R))
    return isotropic_batch(rho, sx, sy, R).reshape(shape)


def collision_probability(mean, cov, radius) -> np.ndarray:
    """Exact probability that a 2-D Gaussian falls in the disc of given radius about the origin.

    Parameters
    ----------
    mean : array_like, shape (..., 2)
        Mean relative position (intruder minus own ship), m.
    cov : array_like, shape (..., 2, 2)
        Covariance of the relative position, m^2: symmetric positive semi-definite, correlation
        allowed, singular allowed.
    radius : array_like, shape (...)
        Disc radius ``R0``, m, ``>= 0``.

    Returns
    -------
    ndarray of float64
        ``P`` in [0, 1] with the broadcast leading shape of ``mean[..., 0]``, ``cov[..., 0, 0]``
        and ``radius``.

    Raises
    ------
    ValueError
        ``radius`` negative; ``cov`` not of shape (..., 2, 2), not symmetric (relative tolerance
        1e-9) or indefinite (eigenvalue below ``-1e-10`` times the largest); ``mean`` not of
        shape (..., 2).

    Notes
    -----
    This is eq. (1) with the Gaussian density of eq. (2) generalised to a full covariance, i.e.
    the short-term-encounter collision probability of conjunction analysis (Foster 1992; Alfano
    2005; NASA CARA ``Pc2D_Foster`` / ``PcCircle``).  Eq. (3) is the special case
    ``cov = sigma_x sigma_y I``.  The method (``uavdaa.risk._general``, a compiled Numba kernel,
    parallel over large batches): principal axes with an error-free determinant; the exact 1-D
    integral over the minor axis of the outer Gaussian times the chord probability along the
    major axis (closed form, free of cancellation, in log-scaled form for deep tails); adaptive
    Gauss-Kronrod quadrature on panels placed at the mode and level points of the log-concave
    marginal.  Relative error against independent 40-digit mpmath quadrature, measured
    (``tests/data/pc_mpmath_reference.json``): below 1e-10 on the published CARA cases, deep tails
    to 1e-70, axis ratios to 1e5, radii to 1e5 small sigmas and correlations to 0.99999; it
    stays near the conditioning of the problem (~1e-13 for ordinary cases) down to ~1e-300,
    below which results underflow to 0.

    Degenerate input: ``radius == 0 -> 0``, ``radius == inf -> 1``; rank-1 covariance -> the
    probability of the chord cut from the line of the Gaussian; rank 0 -> indicator of
    ``|mean| < radius`` (``0.5`` on the circle); an exactly isotropic covariance uses eq. (3);
    NaN (or inf in ``cov``) in an element -> NaN for that element.

    Examples
    --------
    >>> round(float(collision_probability([0.0, 0.0], [[1.0, 0.0], [0.0, 1.0]], 1.0)), 12)
    0.393469340287
    >>> collision_probability([[0.0, 2.0], [0.0, 0.5]], [[4.0, 0.0], [0.0, 0.0]], 1.0)
    array([0.        , 0.33499446])
    """
    mean = np.asarray(mean, dtype=np.float64)
    cov = np.asarray(cov, dtype=np.float64)
    R = np.asarray(radius, dtype=np.float64)
    if mean.ndim < 1 or mean.shape[-1] != 2:
        raise ValueError(f"mean must have shape (..., 2), got {mean.shape}")
    if cov.ndim < 2 or cov.shape[-2:] != (2, 2):
        raise ValueError(f"cov must have shape (..., 2, 2), got {cov.shape}")
    _check_nonnegative("radius", R)
    shape = np.broadcast_shapes(mean.shape[:-1], cov.shape[:-2], R.shape)
    mx = np.broadcast_to(mean[..., 0], shape).ravel()
    my = np.broadcast_to(mean[..., 1], shape).ravel()
    cxx = np.broadcast_to(cov[..., 0, 0], shape).ravel()
    cxy = np.broadcast_to(cov[..., 0, 1], shape).ravel()
    cyx = np.broadcast_to(cov[..., 1, 0], shape).ravel()
    cyy = np.broadcast_to(cov[..., 1, 1], shape).ravel()
    Rf = np.broadcast_to(R, shape).ravel()

    finite_cov = np.isfinite(cxx) & np.isfinite(cxy) & np.isfinite(cyx) & np.isfinite(cyy)
    with np.errstate(over="ignore", invalid="ignore", divide="ignore"):
        scale = np.abs(cxx) + np.abs(cyy) + np.abs(cxy) + np.abs(cyx)
        asym = np.abs(cxy - cyx) > 1e-9 * scale
        if np.any(asym & finite_cov):
            raise ValueError("cov must be symmetric (cov[..., 0, 1] == cov[..., 1, 0])")
        c_off = 0.5 * cxy + 0.5 * cyx
        bad_diag = (cxx < 0.0) | (cyy < 0.0)
        # Scale-free determinant test: det / lam_max^2 >= -1e-10.
        lam_max = 0.5 * cxx + 0.5 * cyy + np.hypot(0.5 * cxx - 0.5 * cyy, c_off)
        det_rel = (cxx / lam_max) * (cyy / lam_max) - (c_off / lam_max) ** 2
        indefinite = bad_diag | (det_rel < -1e-10)
    if np.any(indefinite & finite_cov):
        raise ValueError("cov must be positive semi-definite (it has a negative eigenvalue)")

    # NaN anywhere, or inf in cov, gives NaN inside the kernel.
    return disc_probability(mx, my, cxx, c_off, cyy, Rf).reshape(shape)


def miss_distance(relative_position, relative_velocity) -> np.ndarray:
    """Predicted miss distance ``rho`` of eq. (4).

    Parameters
    ----------
    relative_position : array_like, shape (..., 2)
        ``r = p_intruder - p_own``, m.
    relative_velocity : array_like, shape (..., 2)
        ``v = v_intruder - v_own``, m/s (velocity of the intruder relative to the own ship).

    Returns
    -------
    ndarray of float64, shape (...)
        If the objects are closing (``d|r|/dt < 0``, i.e. ``r . v < 0``) the distance of closest
        approach of the straight relative track, ``|r x v| / |v|``; otherwise (separating,
        tangential or ``v = 0``) the current range ``|r|``.

    Notes
    -----
    Eq. (4) writes ``rho = R |sin(psi - phi_rel)|`` when ``|psi - phi_rel| < pi/2`` and ``R``
    otherwise, with ``psi`` the line-of-sight angle and ``phi_rel`` the direction of the own
    ship's velocity relative to the intruder (``-v``); ``|psi - phi_rel| < pi/2`` is exactly
    ``r . v < 0``.

    Examples
    --------
    Closing (r . v < 0): the closest approach, 10 m; opening: the present range; no relative motion
    (the degenerate input): the present range too.

    >>> miss_distance([[100.0, 10.0], [100.0, 10.0], [3.0, 4.0]], [[-5.0, 0.0], [5.0, 0.0], [0.0, 0.0]])
    array([ 10.        , 100.49875621,   5.        ])
    """
    r = np.asarray(relative_position, dtype=np.float64)
    v = np.asarray(relative_velocity, dtype=np.float64)
    if r.shape[-1:] != (2,) or v.shape[-1:] != (2,):
        raise ValueError("relative_position and relative_velocity must have shape (..., 2)")
    r, v = np.broadcast_arrays(r, v)
    rng = np.hypot(r[..., 0], r[..., 1])
    speed = np.hypot(v[..., 0], v[..., 1])
    closing = (r[..., 0] * v[..., 0] + r[..., 1] * v[..., 1]) < 0.0
    cross = np.abs(r[..., 0] * v[..., 1] - r[..., 1] * v[..., 0])
    with np.errstate(invalid="ignore", divide="ignore"):
        cpa = cross / speed
    return np.where(closing, cpa, rng)


def protected_radius(R0, sigma_x, sigma_y, probability) -> np.ndarray:
    """Enlarged separation radius of eq. (6): ``Rp = R0 + 3 sqrt(sigma_x sigma_y) P``.

    Parameters
    ----------
    R0 : array_like
        Minimum separation, m.
    sigma_x, sigma_y : array_like
        Standard deviations of the relative position error, m.
    probability : array_like
        Collision probability ``P`` of eq. (3), in [0, 1].

    Returns
    -------
    ndarray of float64
        ``Rp`` in m, broadcast shape of the inputs.

    Examples
    --------
    >>> float(protected_radius(50.0, 10.0, 40.0, 0.5))
    80.0
    >>> float(protected_radius(50.0, 10.0, 40.0, np.nan))
    nan
    """
    R0 = np.asarray(R0, dtype=np.float64)
    sx = np.asarray(sigma_x, dtype=np.float64)
    sy = np.asarray(sigma_y, dtype=np.float64)
    p = np.asarray(probability, dtype=np.float64)
    return R0 + 3.0 * np.sqrt(sx * sy) * p


@numba.njit(cache=True)
def pc_isotropic_scalar(rho, s, R):
    """Eq. (3) for scalar floats, callable from ``numba.njit`` code (``s`` = sqrt(sx sy)).

    The same kernel as :func:`collision_probability_isotropic` (``uavdaa.risk._marcum``), for valid
    input (no argument checks); relative error ~2e-13 where ``P >= 1e-300``, bounded cost.
    """
    return isotropic_p(rho, s, R)


PC_WORK_SIZE = WORK_SIZE


@numba.njit(cache=True)
def pc_general_scalar(mx, my, cxx, cxy, cyy, R, work):
    """Eq. (1) for a full covariance, scalar floats, callable from ``numba.njit`` code.

    The kernel of :func:`collision_probability` for valid input (symmetric positive semi-definite
    ``[[cxx, cxy], [cxy, cyy]]``, ``R >= 0``; no argument checks); ``work`` is a scratch array of
    ``PC_WORK_SIZE`` floats the caller keeps, so a loop allocates nothing.
    """
    return disc_p_work(mx, my, cxx, cxy, cyy, R, work)


# ---------------------------------------------------------------- the cylinder (3-D scenarios)
_SQRT2 = math.sqrt(2.0)


@numba.njit(cache=True)
def pc_vertical_scalar(dz, sz, h0):
    """P(|dz + e| < h0) for e ~ N(0, sz^2), scalar floats, callable from ``numba.njit`` code.

    Closed form with the complementary error function, on |dz| (the law is symmetric):
    ``0.5 (erfc((|dz| - h0) / (sz sqrt 2)) - erfc((|dz| + h0) / (sz sqrt 2)))``, which keeps its
    relative accuracy in the upper tail (|dz| >> h0), where a difference of two erf values near 1
    would cancel. ``sz`` 0 gives the indicator |dz| < h0.
    """
    a = abs(dz)
    if not (sz > 0.0):
        if a < h0:
            return 1.0
        return 0.0 if a >= h0 else np.nan
    if a <= h0:  # the mass inside: 1 - the two tails, each small for a narrow error
        return 1.0 - 0.5 * (math.erfc((h0 - a) / (sz * _SQRT2)) + math.erfc((h0 + a) / (sz * _SQRT2)))
    return 0.5 * (math.erfc((a - h0) / (sz * _SQRT2)) - math.erfc((a + h0) / (sz * _SQRT2)))


@numba.vectorize(["float64(float64, float64, float64)"], cache=True)
def _vertical_probability(dz, sz, h0):
    return pc_vertical_scalar(dz, sz, h0)


def vertical_probability(dz, sigma_z, h0) -> np.ndarray:
    """Probability that the vertical separation is under ``h0``: P(|dz + e_z| < h0), e_z ~ N(0, sigma_z^2).

    Parameters
    ----------
    dz : array_like
        Predicted vertical separation, intruder minus own (m).
    sigma_z : array_like
        Standard deviation of the relative altitude error (m), ``>= 0``; 0 gives the indicator.
    h0 : array_like
        Vertical separation (m), ``>= 0``.

    Returns
    -------
    ndarray of float64
        In [0, 1], broadcast shape of the inputs (0-d for scalars).

    Examples
    --------
    >>> float(vertical_probability(0.0, 10.0, 10.0))  # erf(1 / sqrt 2), the one-sigma mass
    0.6826894921370859
    >>> float(vertical_probability(200.0, 0.0, 137.16))
    0.0
    """
    dz = np.asarray(dz, dtype=np.float64)
    sz = np.asarray(sigma_z, dtype=np.float64)
    h0 = np.asarray(h0, dtype=np.float64)
    _check_nonnegative("sigma_z", sz)
    _check_nonnegative("h0", h0)
    return np.asarray(_vertical_probability(dz, sz, h0))


def horizontal_cpa_time(relative_position, relative_velocity) -> np.ndarray:
    """Time of the closest horizontal approach (s) of the straight relative track, 0 when not closing.

    The time eq. (4)'s miss distance is taken at: ``-(r . v) / |v|^2`` when ``r . v < 0``, else 0.
    Shapes as `miss_distance`.
    """
    r = np.asarray(relative_position, dtype=np.float64)
    v = np.asarray(relative_velocity, dtype=np.float64)
    r, v = np.broadcast_arrays(r, v)
    rv = r[..., 0] * v[..., 0] + r[..., 1] * v[..., 1]
    v2 = v[..., 0] ** 2 + v[..., 1] ** 2
    with np.errstate(invalid="ignore", divide="ignore"):
        t = -rv / v2
    return np.where((rv < 0.0) & (v2 > 0.0), t, 0.0)


def collision_probability_cylinder(relative_position, relative_velocity, dz, dvz, sigma, sigma_z, R0, h0):
    """Eq. (3) extended to the cylinder R0 x h0: P = P_horizontal x P(|dz(t*) + e_z| < h0).

    The horizontal factor is eq. (3) (`collision_probability_isotropic` with sigma_x = sigma_y =
    ``sigma`` at eq. (4)'s miss distance); the vertical error is an independent Gaussian, and the
    vertical separation is predicted at the time t* of the closest horizontal approach
    (`horizontal_cpa_time`): dz(t*) = dz + dvz t*.

    Parameters
    ----------
    relative_position, relative_velocity : array_like, shape (..., 2)
        Intruder minus own, m and m/s.
    dz, dvz : array_like
        Altitude (m) and vertical speed (m/s), intruder minus own.
    sigma : array_like
        Isotropic horizontal standard deviation sqrt(sigma_x sigma_y) (m).
    sigma_z : array_like
        Standard deviation of the relative altitude (m).
    R0, h0 : array_like
        Horizontal and vertical separation (m).

    Returns
    -------
    ndarray of float64
        P in [0, 1].
    """
    rho = miss_distance(relative_position, relative_velocity)
    t = horizontal_cpa_time(relative_position, relative_velocity)
    ph = collision_probability_isotropic(rho, sigma, sigma, R0)
    pv = vertical_probability(np.asarray(dz, dtype=float) + np.asarray(dvz, dtype=float) * t, sigma_z, h0)
    return ph * pv
