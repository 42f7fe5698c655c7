"""Compact replay data of one run, for the HTML report's player.

A replay holds, every ``every`` steps: the true positions of all vehicles, the ownship's estimates of
the others with their isotropic sigma, and, from the ownship's DGC decision records, the blocked arcs,
the chosen edge and side, the object that defines it, and Rp per intruder. Numbers are rounded to what
a picture needs (0.1 m, 1e-3 rad) so a 100-s run is a few tens of kilobytes.
"""
from __future__ import annotations

import math

import numpy as np


def _r(x, nd):
    x = float(x)
    return round(x, nd) if math.isfinite(x) else None


def _arr(a, nd):
    return [[_r(v, nd) for v in row] for row in np.asarray(a, dtype=float)]


def replay_data(result, *, every: int = 5) -> dict:
    """The replay of a `SimResult` as plain JSON-ready data."""
    sc = result.scenario
    idx = np.arange(0, result.positions.shape[0], max(1, int(every)))
    if idx[-1] != result.positions.shape[0] - 1:
        idx = np.append(idx, result.positions.shape[0] - 1)
    from uavdaa.guidance.dgc import DGCRecord

    # the DGC law's explanations; other laws' records are not drawn
    recs = {round(float(r.time) / result.dt): r for r in result.records if isinstance(r, DGCRecord)}
    frames = []
    for k in idx:
        f = {
            "t": _r(result.times[k], 2),
            "pos": _arr(result.positions[k], 1),
            "est": _arr(result.estimates[k], 1),
            "sig": [_r(v, 1) for v in result.estimate_sigma[k]],
            "hdg": [_r(v, 3) for v in result.headings[k]],
        }
        r = recs.get(int(k))
        if r is not None:
            rp = {}
            for j, name in enumerate(r.intruder_ids):
                if j < len(r.protected_radius) and r.recognised[j]:
                    rp[name] = _r(r.protected_radius[j], 1)
            f["dgc"] = {
                "status": r.status, "side": r.side, "edge": _r(r.edge, 3) if r.edge is not None else None,
                "target": _r(r.target, 3), "theta_way": _r(r.theta_way, 3), "by": r.defining_object,
                "arcs": [[_r(a, 3), _r(b, 3)] for a, b in r.arcs], "Rp": rp, "theorems": list(r.theorems),
            }
        frames.append(f)
    return {
        "scenario": sc.name,
        "method": result.method,
        "seed": int(result.seed),
        "R0": float(sc.parameters.R0),
        "vehicles": [{"id": v.id, "guidance": g, "start": v.start.tolist(), "goal": v.goal.tolist()}
                     for v, g in zip(sc.vehicles, result.guidance)],
        "obstacles": [{"name": o.name, "vertices": _arr(o.vertices, 1)} for o in sc.obstacles],
        "frames": frames,
    }


REPLAYS_DIR = "_replays"


def replay_path(out_dir, campaign: str, method: str, run: int):
    """Where a campaign keeps the replay of one run: DIR/_replays/<campaign>/<method>-<run>.json.gz.

    The leading underscore keeps the folder out of a Parquet dataset read over DIR (pyarrow, DuckDB
    and polars skip files and folders whose names start with '_' or '.').
    """
    from pathlib import Path

    return Path(out_dir) / REPLAYS_DIR / campaign / f"{method}-{int(run):05d}.json.gz"


def save_replay(path, data: dict) -> None:
    """Write a replay as gzipped JSON, atomically."""
    import gzip
    import json

    from uavdaa.experiments.store import atomic_write_bytes

    atomic_write_bytes(path, gzip.compress(json.dumps(data, separators=(",", ":")).encode("utf-8"), mtime=0))


def load_replay(path) -> dict:
    import gzip
    import json

    with gzip.open(path, "rt", encoding="utf-8") as f:
        return json.load(f)
