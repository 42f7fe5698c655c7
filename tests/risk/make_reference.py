"""Generate tests/data/pc_mpmath_reference.json: 40-digit mpmath references (run from the repo root).

    .venv/bin/python tests/risk/make_reference.py

No uavdaa code is used.  Isotropic cases use the Bessel series of 1 - Q_1 (``mp_oracle.marcum_p``);
general cases use the 1-D quadrature along the *major* axis (``mp_oracle.disc_p_checked``; the
library integrates along the minor one), kept only when tanh-sinh and Gauss-Legendre agree to
1e-20.  Moderate cases are also checked against the polar formulation (``disc_p_polar``).

Categories (fixed seed; about 150 general cases, ~10 minutes on one core):

* ``published``: the CARA PcCircle unit-test conjunctions of ``pc_reference_cases.json``,
  projected on the encounter plane as CARA does (miss distance ``|r|``), with CARA's value;
* ``deep_tail``: Mahalanobis distance 6..17 beyond a tangent of the disc (P <= 1e-9);
* ``elongated``: axis ratio 1e2..1e5, R from 0.1 to 1e5 small sigmas, mean -4..8 Mahalanobis
  units outside a tangent;
* ``large_radius``: R from 1e2 to 1e5 small sigmas (axis ratio 1..1e2), mean -6..10 units
  outside a tangent;
* ``correlated``: correlation 0.9..0.99999 in the given axes, mean -3..10 units outside a tangent;
* ``generic``: moderate everything.

Cases are drawn so that P lies between 1e-70 and 1 - 1e-12 (others are redrawn).
"""

from __future__ import annotations

import json
import pathlib
import sys
import time

import mpmath as mp
import numpy as np

sys.path.insert(0, str(pathlib.Path(__file__).parent))
from mp_oracle import disc_p_checked, disc_p_polar, marcum_p

DATA = pathlib.Path(__file__).parents[1] / "data"
OUT = DATA / "pc_mpmath_reference.json"
P_MIN = mp.mpf("1e-70")
P_MAX = 1 - mp.mpf("1e-12")


def encounter_plane(case):
    """Mean and covariance on the encounter plane as CARA's PcCircle builds them.

    The plane is normal to the relative velocity; the mean lies along the in-plane direction of
    the relative position with length ``|r|`` (CARA uses the full miss distance, which differs
    from the in-plane component when the states are not exactly at closest approach).
    """
    r = np.array(case["r2"], float) - np.array(case["r1"], float)
    v = np.array(case["v2"], float) - np.array(case["v1"], float)
    c = np.array(case["cov1"], float) + np.array(case["cov2"], float)
    vh = v / np.linalg.norm(v)
    rp = r - (r @ vh) * vh
    e1 = rp / np.linalg.norm(rp)
    e2 = np.cross(vh, e1)
    e = np.vstack([e1, e2])
    c2 = e @ c @ e.T
    return [float(np.linalg.norm(r)), 0.0], (0.5 * (c2 + c2.T)).tolist()


def _cov(s1, s2, ang):
    rot = np.array([[np.cos(ang), -np.sin(ang)], [np.sin(ang), np.cos(ang)]])
    c = rot @ np.diag([s1 * s1, s2 * s2]) @ rot.T
    return (0.5 * (c + c.T)).tolist()


def _offset_mean(cov, R, th, d):
    """Mean at Mahalanobis distance ``d`` outside (``d < 0``: inside) the tangent of the circle at
    angle ``th``: ``R u + d C u / sqrt(u' C u)``, so that ``P <= Q(d)`` for ``d > 0``."""
    u = np.array([np.cos(th), np.sin(th)])
    c = np.array(cov)
    m = R * u + d * (c @ u) / np.sqrt(u @ c @ u)
    return m.tolist()


def _draw(rng, category):
    th = rng.uniform(0, 2 * np.pi)
    ang = rng.uniform(0, np.pi)
    if category == "deep_tail":
        s1 = 10 ** rng.uniform(-1, 1)
        s2 = s1 / 10 ** rng.uniform(0, 3)
        R = s2 * 10 ** rng.uniform(-1, 3)
        cov = _cov(s1, s2, ang)
        mean = _offset_mean(cov, R, th, rng.uniform(6, 17))
    elif category == "elongated":
        s1 = 10 ** rng.uniform(-1, 2)
        s2 = s1 / 10 ** rng.uniform(2, 5)
        R = s2 * 10 ** rng.uniform(-1, 5)
        cov = _cov(s1, s2, ang)
        mean = _offset_mean(cov, R, th, rng.uniform(-4, 8))
    elif category == "large_radius":
        s1 = 10 ** rng.uniform(-1, 1)
        s2 = s1 / 10 ** rng.uniform(0, 2)
        R = s2 * 10 ** rng.uniform(2, 5)
        cov = _cov(s1, s2, ang)
        mean = _offset_mean(cov, R, th, rng.uniform(-6, 10))
    elif category == "correlated":
        sx, sy = 10 ** rng.uniform(-1, 1, 2)
        rho = rng.choice([-1, 1]) * (1 - 10 ** rng.uniform(-5, -1))
        cov = [[sx * sx, rho * sx * sy], [rho * sx * sy, sy * sy]]
        R = 10 ** rng.uniform(-1, 1)
        mean = _offset_mean(cov, R, th, rng.uniform(-3, 10))
    else:  # generic
        s1 = 10 ** rng.uniform(-1, 1)
        s2 = s1 / 10 ** rng.uniform(0, 1)
        R = 10 ** rng.uniform(-1, 1)
        cov = _cov(s1, s2, ang)
        dist = rng.uniform(0, 3) * (R + s1)
        mean = [dist * np.cos(th), dist * np.sin(th)]
    return {"category": category, "mean": mean, "cov": cov, "radius": R}


def _reference(case, polar_check=False):
    p, rel = disc_p_checked(case["mean"], case["cov"], case["radius"])
    if rel > mp.mpf("1e-20"):
        p, rel = disc_p_checked(case["mean"], case["cov"], case["radius"], n_uniform=96)
    if rel > mp.mpf("1e-20"):
        return None
    out = {**case, "p": mp.nstr(p, 25), "ts_gl_rel": float(rel)}
    if polar_check:
        pp = disc_p_polar(case["mean"], case["cov"], case["radius"])
        out["polar_rel"] = float(abs(pp - p) / p)
    return out


def published_cases():
    src = json.loads((DATA / "pc_reference_cases.json").read_text())
    out = []
    for case in src["cases"]:
        mean, cov = encounter_plane(case)
        for hbr, pc in zip(case["hbr"], case["pc"]):
            hbr = float(hbr)
            if not 0 < pc < 1:
                continue
            ref = _reference({"category": "published", "mean": mean, "cov": cov, "radius": hbr})
            ref["name"] = case["name"]
            ref["cara"] = pc
            out.append(ref)
    return out


def general_cases(rng, counts):
    out = []
    for category, n in counts.items():
        got = 0
        while got < n:
            case = _draw(rng, category)
            ref = _reference(case, polar_check=category in ("generic", "correlated"))
            if ref is None:
                print("  dropped (quadratures disagree):", case, flush=True)
                continue
            p = mp.mpf(ref["p"])
            if not P_MIN <= p <= P_MAX:
                continue
            out.append(ref)
            got += 1
            print(f"{category:12s} {got:3d}/{n}  P = {mp.nstr(p, 6)}", flush=True)
    return out


def isotropic_cases():
    vals = [0.0, 1e-9, 1e-3, 0.05, 0.3, 1.0, 2.5, 5.0, 10.0, 20.0, 30.0, 40.0, 55.0]
    out = []
    for a in vals:
        for b in vals:
            p = marcum_p(a, b)
            if p < mp.mpf("1e-300"):
                continue
            out.append({"a": a, "b": b, "p": mp.nstr(p, 25)})
    return out


def main():
    t0 = time.time()
    rng = np.random.default_rng(20240613)
    counts = {"deep_tail": 35, "elongated": 35, "large_radius": 35, "correlated": 20, "generic": 20}
    data = {
        "source": "mpmath 40-digit references generated by tests/risk/make_reference.py (seed 20240613); "
        "p: tanh-sinh value (ts_gl_rel: its relative difference from Gauss-Legendre; polar_rel: from "
        "the polar formulation); published cases carry CARA's PcCircle value as 'cara'",
        "isotropic": isotropic_cases(),
        "general": published_cases() + general_cases(rng, counts),
    }
    OUT.write_text(json.dumps(data, indent=1) + "\n")
    print(f"wrote {OUT} ({len(data['general'])} general, {len(data['isotropic'])} isotropic) in {time.time() - t0:.0f} s")


if __name__ == "__main__":
    main()
