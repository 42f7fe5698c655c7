"""Evaluations per second of the collision-probability functions (plain script).

    .venv/bin/python benchmarks/bench_probability.py
"""

from __future__ import annotations

import time

import numpy as np

from uavdaa.risk import collision_probability, collision_probability_isotropic
from uavdaa.risk.probability import _pc_isotropic_scalar


def _rate(fn, n_evals, repeat=3):
    best = np.inf
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t0)
    return n_evals / best


def run() -> dict:
    rng = np.random.default_rng(0)
    # Representative UAV inputs: miss distance 0-2 km, sigma 5-100 m, R0 10-500 m.
    n_iso = 1_000_000
    rho = rng.uniform(0.0, 2000.0, n_iso)
    sig = rng.uniform(5.0, 100.0, n_iso)
    R = rng.uniform(10.0, 500.0, n_iso)
    n_gen = 200_000
    ang = rng.uniform(0, np.pi, n_gen)
    s1 = rng.uniform(5.0, 100.0, n_gen)
    s2 = s1 / 10 ** rng.uniform(0, 2, n_gen)
    c, s = np.cos(ang), np.sin(ang)
    cov = np.empty((n_gen, 2, 2))
    cov[:, 0, 0] = c * c * s1**2 + s * s * s2**2
    cov[:, 1, 1] = s * s * s1**2 + c * c * s2**2
    cov[:, 0, 1] = cov[:, 1, 0] = c * s * (s1**2 - s2**2)
    mean = rng.uniform(-600.0, 600.0, (n_gen, 2))
    Rg = rng.uniform(10.0, 500.0, n_gen)
    _pc_isotropic_scalar(10.0, 1.0, 5.0)  # compile
    scalar_args = list(zip(rho[:20000], sig[:20000], R[:20000]))
    results = {
        "isotropic scalar (numba kernel, from Python)": _rate(lambda: [_pc_isotropic_scalar(a, b, d) for a, b, d in scalar_args], len(scalar_args)),
        "isotropic scalar (public, 0-d)": _rate(lambda: [collision_probability_isotropic(a, b, b, d) for a, b, d in scalar_args[:2000]], 2000),
        "isotropic batched (1e6)": _rate(lambda: collision_probability_isotropic(rho, sig, sig, R), n_iso),
        "general scalar": _rate(lambda: [collision_probability(mean[i], cov[i], Rg[i]) for i in range(1000)], 1000),
        "general batched (2e5)": _rate(lambda: collision_probability(mean, cov, Rg), n_gen, repeat=2),
    }
    return results


if __name__ == "__main__":
    res = run()
    width = max(len(k) for k in res)
    print(f"{'case'.ljust(width)}  evals/s")
    for k, v in res.items():
        print(f"{k.ljust(width)}  {v:12.3e}")
