"""Built-in scenarios: the paper's reference geometry, classic encounters and fleet rings."""
from __future__ import annotations

import copy
import json
import math
from importlib import resources

from uavdaa.errors import ValidationError

from uavdaa.scenario.model import FORMAT


# The Table 2 ring (Section 4.1): intruder k of RING_RUNS starts at angle 2 pi k / RING_RUNS on the circle of
# radius RING_RADIUS about the origin and flies to the opposite point.
RING_RUNS = 100
RING_RADIUS = 693.0
# The ring encounter that is the built-in 'paper' scenario (the paper's Fig. 5), chosen by the rule of
# docs/algorithm.md ("The single scenario") as `uavdaa.experiments.paper.choose_paper_intruder` applies it;
# tests/scenario/test_paper_choice.py checks that the data file holds this encounter and that the rule picks it.
PAPER_RING_K = 37
# The encounter that was the 'paper' scenario before the rule (not a conflict: flown straight, the ownship
# passes 342 m from the intruder); kept as the built-in 'paper-k5'.
PAPER_K5 = 5


def _paper() -> dict:
    text = resources.files("uavdaa").joinpath("data/scenarios/paper.json").read_text()
    return json.loads(text)


def ring_intruder(k: int, n: int = RING_RUNS, *, radius: float = RING_RADIUS, speed: float = 14.0) -> dict:
    """Intruder ``k`` of the ``n``-intruder ring of Table 2, as a scenario vehicle.

    It starts at angle 2 pi k / n on the circle of ``radius`` (m) about the origin, its start rounded
    to the millimetre, flies to the opposite point at ``speed`` (m/s) avoiding the obstacles with DGC,
    and ignores the ownship (``sees: obstacles``), as in the paper's Section 4.1.

    Examples
    --------
    >>> ring_intruder(5)["start"]
    [659.082, 214.149]
    """
    if not 0 <= int(k) < int(n):
        raise ValueError(f"ring intruder: k must be in 0..{int(n) - 1}, got {k}")
    a = 2.0 * math.pi * int(k) / int(n)
    start = [round(radius * math.cos(a), 3), round(radius * math.sin(a), 3)]
    return {"id": "intruder", "start": start, "goal": [-start[0], -start[1]], "speed": float(speed),
            "guidance": "dgc", "sees": "obstacles"}


def paper_ring_encounter(k: int, n: int = RING_RUNS, *, radius: float = RING_RADIUS, name: str | None = None) -> dict:
    """The ``paper`` scenario (ownship, obstacles, parameters) with its intruder replaced by `ring_intruder` k of n."""
    d = _paper()
    own = d["vehicles"][0]
    d["vehicles"] = [own, ring_intruder(k, n, radius=radius, speed=own["speed"])]
    d["name"] = name or f"paper-ring-{int(k)}-of-{int(n)}"
    deg = 360.0 * int(k) / int(n)
    d["about"] = (f"The paper's reference geometry and ownship with intruder {int(k)} of the {int(n)}-intruder ring of "
                  f"Table 2 (starting at {deg:g} deg on the {radius:g} m circle, flying to the opposite point).")
    return d


def _paper_k5() -> dict:
    d = paper_ring_encounter(PAPER_K5, name="paper-k5")
    d["about"] = ("The reference geometry with intruder 5 of the Table 2 ring (starting at 18 deg): the 'paper' scenario "
                  "before issue 18. Not a conflict: flown straight, the ownship passes 342 m from the intruder.")
    return d


def _pair(name, about, intruder, *, obstacles=(), own_speed=14.0):
    return {
        "format": FORMAT,
        "name": name,
        "about": about,
        "parameters": {"R0": 50.0, "time_limit": 300.0},
        "obstacles": list(obstacles),
        "vehicles": [
            {"id": "ownship", "start": [-600.0, 0.0], "goal": [600.0, 0.0], "speed": own_speed,
             "guidance": "dgc", "sees": "all"},
            intruder,
        ] if intruder else [
            {"id": "ownship", "start": [-600.0, 0.0], "goal": [600.0, 0.0], "speed": own_speed,
             "guidance": "dgc", "sees": "all"},
        ],
    }


def ring(n: int, *, radius: float | None = None, with_obstacles: bool | None = None, sigma: float | None = None) -> dict:
    """N UAVs evenly spaced on a ring, each flying to its opposite point, all seeing all.

    For n <= 9 the ring is the paper's (693 m, its obstacles; Fig. 8). Larger fleets get a ring
    whose circumference leaves 4 R0 between neighbours at the start (the density stays that of the
    paper's 9-UAV ring at most) and no obstacles.
    """
    if n < 1:
        raise ValidationError(f"ring: need at least one vehicle, got {n}")
    paper = _paper()
    small = n <= 9
    if radius is None:
        radius = 693.0 if small else max(693.0, n * 4 * 50.0 / (2 * math.pi))
    if with_obstacles is None:
        with_obstacles = small
    params = copy.deepcopy(paper["parameters"])
    params["time_limit"] = max(400.0, 3.0 * 2 * radius / 14.0)
    if sigma is not None:
        params["sensor"]["sigma"] = sigma
    vehicles = []
    for k in range(n):
        a = 2 * math.pi * k / n + math.pi  # vehicle 0 starts at (-R, 0) like the paper's ownship
        x, y = radius * math.cos(a), radius * math.sin(a)
        vehicles.append({"id": f"uav{k}", "start": [round(x, 6), round(y, 6)], "goal": [round(-x, 6), round(-y, 6)],
                         "speed": 14.0, "guidance": "dgc", "sees": "all"})
    return {
        "format": FORMAT,
        "name": f"ring-{n}",
        "about": f"{n} UAVs evenly spaced on a ring of radius {radius:.1f} m, each flying to its opposite point, "
                 "all starting together and each treating the others as intruders"
                 + (" among the paper's obstacles (Figs. 8-9)." if with_obstacles else "."),
        "origin_lonlat": paper.get("origin_lonlat"),
        "parameters": params,
        "obstacles": paper["obstacles"] if with_obstacles else [],
        "vehicles": vehicles,
    }


UTM_SIDE = 5000.0  # m: the side of the utm:DENSITY square
UTM_TILE = 1250.0  # m: spacing of the tiles of the paper's three zones (4 x 4 over the square)
UTM_SPEED = 14.0  # m/s, the paper's UAV speed
UTM_ZONES = ("paper", "ed269", "none")
# EUROCAE ED-269's published sample (interuss/monitoring, Apache-2.0; the copy in tests/data/geozones)
ED269_SAMPLE = "data/zones/ed269-sample.json"


def _utm_options(text: str) -> dict:
    """``DENSITY[,seed=S][,window=W][,size=KM][,zones=paper|ed269|none]`` -> keyword arguments of `utm`."""
    head, *items = text.split(",")
    try:
        out = {"density": float(head)}
    except ValueError:
        raise ValidationError(f"utm:{text}: expected utm:DENSITY (UAVs per km^2), e.g. utm:5") from None
    for item in items:
        key, _, value = item.partition("=")
        try:
            if key == "seed":
                out["seed"] = int(value)
            elif key == "window":
                out["window"] = float(value)
            elif key == "size":
                out["side"] = 1000.0 * float(value)
                if not 1.0 <= out["side"] / 1000.0 <= 50.0:
                    raise ValueError
            elif key == "zones" and value in UTM_ZONES:
                out["zones"] = value
            else:
                raise ValueError
        except ValueError:
            raise ValidationError(f"utm:{text}: bad option {item!r} (options: seed=INT, window=SECONDS, "
                                  f"size=KM (1 to 50), zones=paper|ed269|none)") from None
    return out


def utm(density: float, *, seed: int = 0, window: float = 600.0, zones: str = "paper", side: float = UTM_SIDE,
        R0: float = 50.0) -> dict:
    """Random origin-destination flights in a ``side`` x ``side`` square at ``density`` UAVs per km^2 in the air.

    The flights in the air at t = 0 (density x area of them) are taken mid-flight: each a random
    origin-destination pair with its start a uniform fraction of the way along it; then flights
    depart over ``window`` s as a Poisson process at the rate that keeps the number in the air
    (Little's law: the number in the air over the mean flight time). Origins and destinations are
    uniform in the square, outside each zone's convex hull by R0 plus the capture radius (so that DGC
    can reach them: docs/algorithm.md, "utm over 5 km") (``zones='paper'``: the paper's three zones
    tiled at 1250 m, 4 x 4 over 5 km; 'ed269': the zone of EUROCAE ED-269's published sample file, read by
    `uavdaa.scenario.importers.zones.read_ed269` about its centroid and tiled the same way, keeping its
    restriction and limits; 'none': open sky), with a straight flight of at least 500 m; an origin closer
    than 2 R0 to any other flight in the air at its departure (flying straight) is drawn again. All
    draws take one `numpy.random.Generator` seeded with ``seed``; the vehicles are in order of
    departure (the ownship first), all at 14 m/s, all seeing all.
    """
    import numpy as np

    from uavdaa.geometry.polygon import signed_distance

    if not (density > 0 and math.isfinite(density)):
        raise ValidationError(f"utm: density must be a positive number of UAVs per km^2, got {density!r}")
    if not window >= 0:
        raise ValidationError(f"utm: window must be non-negative, got {window!r}")
    rng = np.random.default_rng(int(seed))
    half = side / 2.0
    if zones not in UTM_ZONES:
        raise ValidationError(f"utm: zones must be one of {', '.join(UTM_ZONES)}, got {zones!r}")
    obstacles = []
    origin = _paper().get("origin_lonlat")
    if zones != "none":
        tile, origin = _utm_tile(zones)
        k = max(1, int(round(side / UTM_TILE)))
        centres = [(-(k - 1) / 2 + i) * UTM_TILE for i in range(k)]
        for cy in centres:
            for cx in centres:
                for o in tile:
                    here = {"name": f"{o['name']} ({cx:+.0f}, {cy:+.0f})",
                            "vertices": [[x + cx, y + cy] for x, y in o["vertices"]]}
                    if "identifier" in o:
                        here["identifier"] = f"{o['identifier']} ({cx:+.0f}, {cy:+.0f})"
                    obstacles.append({**o, **here})
    # endpoints are kept R0 + capture radius clear of each zone's convex hull, not R0 of the zone: DGC's
    # band of a zone (eqs. 7-9, `polygon_band`) is one arc of headings, the zone's hull as seen from the
    # vehicle, so a goal in a concave pocket (the hangars' notch) has its bearing blocked from every side;
    # and the band is dropped near the goal only when the goal is nearer than the zone's R0 margin less
    # the capture radius, so a goal within R0 + capture radius of a straight edge, approached towards the
    # edge, keeps its bearing blocked: both are circled, never reached (docs/algorithm.md, "utm over 5 km")
    polys = [convex_hull(np.array(o["vertices"], dtype=float)) for o in obstacles]
    clear = R0 + float(_paper()["parameters"]["capture_radius"])

    def free(pt):
        return all(float(signed_distance(pt, v)) > clear for v in near(pt))

    boxes = np.array([[v[:, 0].min(), v[:, 1].min(), v[:, 0].max(), v[:, 1].max()] for v in polys]).reshape(-1, 4)

    def near(pt):  # the zones whose bounding box is within the clearance of the point
        hit = ((boxes[:, 0] - clear <= pt[0]) & (pt[0] <= boxes[:, 2] + clear) & (boxes[:, 1] - clear <= pt[1])
               & (pt[1] <= boxes[:, 3] + clear))
        return [polys[j] for j in np.flatnonzero(hit)]

    def od():
        while True:
            a = rng.uniform(-half, half, 2)
            b = rng.uniform(-half, half, 2)
            if np.hypot(*(b - a)) >= 500.0 and free(a) and free(b):
                return a, b

    n_air = max(1, int(round(density * side * side / 1e6)))
    # the mean straight flight time, for the departure rate (a fixed sample of the same law, same seed)
    lengths = [np.hypot(*np.subtract(*od())) for _ in range(400)]
    mean_time = float(np.mean(lengths)) / UTM_SPEED
    flights = []  # (origin, destination, departure time)
    cap = 64
    O, D, T0 = np.zeros((cap, 2)), np.zeros((cap, 2)), np.zeros(cap)

    def clear_of_others(pt, t):
        m = len(flights)
        L = np.hypot(*(D[:m] - O[:m]).T)
        s = (t - T0[:m]) * UTM_SPEED
        flying = (s >= 0) & (s < L)
        where = O[:m] + (D[:m] - O[:m]) * (s / np.where(L > 0, L, 1.0))[:, None]
        return not np.any(flying & (np.hypot(*(where - pt).T) < 2 * R0))

    def add(a, b, t0):
        nonlocal O, D, T0
        m = len(flights)
        if m == O.shape[0]:
            O, D, T0 = (np.concatenate([X, np.zeros_like(X)]) for X in (O, D, T0))
        O[m], D[m], T0[m] = a, b, t0
        flights.append((a, b, t0))

    while len(flights) < n_air:
        a, b = od()
        start = a + rng.uniform(0.0, 1.0) * (b - a)
        if np.hypot(*(b - start)) >= 100.0 and free(start) and clear_of_others(start, 0.0):
            add(start, b, 0.0)
    t = 0.0
    rate = n_air / mean_time
    while True:
        t += rng.exponential(1.0 / rate)
        if t > window:
            break
        for _ in range(100):
            a, b = od()
            if clear_of_others(a, round(t, 1)):
                add(a, b, round(t, 1))
                break
    vehicles = []
    for k, (a, b, t0) in enumerate(flights):
        v = {"id": f"uav{k}", "start": [round(float(a[0]), 3), round(float(a[1]), 3)],
             "goal": [round(float(b[0]), 3), round(float(b[1]), 3)], "speed": UTM_SPEED, "guidance": "dgc",
             "sees": "all"}
        if t0 > 0:
            v["departure"] = t0
        vehicles.append(v)
    params = copy.deepcopy(_paper()["parameters"])
    longest = max(np.hypot(*(b - a)) for a, b, _ in flights) / UTM_SPEED
    params["time_limit"] = round(window + 3.0 * longest, 1)
    params["R0"] = R0
    return {
        "format": FORMAT,
        "name": f"utm-{density:g}" + (f"-{side / 1000:g}km" if side != UTM_SIDE else "") + (f"-seed{seed}" if seed else "")
                + ("-ed269" if zones == "ed269" else ""),
        "about": f"{len(flights)} random origin-destination flights in a {side / 1000:g} km square at {density:g} UAVs "
                 f"per km^2 in the air ({n_air}), departing over {window:g} s"
                 + {"paper": f", among the paper's three zones tiled ({len(obstacles)} zones).",
                    "ed269": f", among the ED-269 sample zone tiled ({len(obstacles)} zones).",
                    "none": ", open sky."}[zones],
        "origin_lonlat": origin,
        "parameters": params,
        "obstacles": obstacles,
        "vehicles": vehicles,
    }


def convex_hull(vertices):
    """The convex hull of a polygon's ``(n, 2)`` vertices, counter-clockwise (Andrew's monotone chain)."""
    import numpy as np

    pts = sorted(set(map(tuple, np.asarray(vertices, dtype=float).tolist())))
    if len(pts) < 3:
        return np.array(pts, dtype=float)

    def half(seq):
        out = []
        for q in seq:
            while len(out) >= 2 and ((out[-1][0] - out[-2][0]) * (q[1] - out[-2][1])
                                     - (out[-1][1] - out[-2][1]) * (q[0] - out[-2][0])) <= 0.0:
                out.pop()
            out.append(q)
        return out

    return np.array(half(pts)[:-1] + half(pts[::-1])[:-1], dtype=float)


def _utm_tile(zones: str):
    """The zones of one utm tile (obstacle dicts, metres about the tile's centre) and the origin (lon, lat)."""
    if zones == "paper":
        paper = _paper()
        return paper["obstacles"], paper.get("origin_lonlat")
    from uavdaa.scenario.importers.zones import read_ed269

    with resources.as_file(resources.files("uavdaa").joinpath(ED269_SAMPLE)) as path:
        zs = read_ed269(path)
    tile = [{k: v for k, v in o.items() if k != "source"} for o in zs.obstacles]
    return tile, list(zs.origin_lonlat)


def _fast_point(sign: float) -> list:
    t_meet = 600.0 / 14.0
    a = math.radians(120.0)
    return [round(sign * 25.0 * t_meet * math.cos(a), 3), round(sign * 25.0 * t_meet * math.sin(a), 3)]


def _u_zone() -> dict:
    # A U-shaped no-fly zone open towards the ownship, across its straight path: a trap for
    # laws that only look at the waypoint bearing.
    u = [[-100, -250], [200, -250], [200, 250], [-100, 250], [-100, 170], [120, 170], [120, -170], [-100, -170]]
    return _pair("u-zone", "A U-shaped no-fly zone (300 m by 500 m, 80 m thick walls) open to the west, across the ownship's "
                 "straight path; no intruder.", None, obstacles=[{"name": "u_zone", "vertices": u}])


BUILTIN = {
    "paper": (f"The paper's single scenario (Fig. 5) on the reference geometry: ring intruder {PAPER_RING_K}, a conflict",
              _paper),
    "paper-k5": ("The reference geometry with ring intruder 5 (the 'paper' scenario before issue 18; no conflict)",
                 _paper_k5),
    "head-on": ("Head-on: an intruder at the same speed on the reciprocal track, non-cooperative",
                lambda: _pair("head-on", "Head-on encounter at 14 m/s each; the intruder flies straight.",
                              {"id": "intruder", "start": [600.0, 0.0], "goal": [-600.0, 0.0], "speed": 14.0,
                               "guidance": "straight", "sees": "none"})),
    "crossing": ("90-degree crossing: an intruder from the south meeting the ownship at the centre",
                 lambda: _pair("crossing", "90-degree crossing at 14 m/s each, both reaching the origin together; "
                               "the intruder flies straight.",
                               {"id": "intruder", "start": [0.0, -600.0], "goal": [0.0, 600.0], "speed": 14.0,
                                "guidance": "straight", "sees": "none"})),
    "overtaking": ("Overtaking: the ownship catches up a slower intruder on its track",
                   lambda: _pair("overtaking", "The ownship at 14 m/s overtakes an intruder flying 6 m/s on the same track "
                                 "300 m ahead; the intruder flies straight.",
                                 {"id": "intruder", "start": [-300.0, 0.0], "goal": [900.0, 0.0], "speed": 6.0,
                                  "guidance": "straight", "sees": "none"})),
    "fast-intruder": ("An intruder faster than the ownship (25 m/s), crossing at 120 degrees (Theorem 2)",
                      lambda: _pair("fast-intruder", "An intruder at 25 m/s on a track at 120 degrees to the ownship's, "
                                    "timed to meet it at the origin; the ownship flies 14 m/s (V < V_in, Theorem 2). "
                                    "The intruder flies straight.",
                                    {"id": "intruder", "start": _fast_point(-1.0), "goal": _fast_point(1.0),
                                     "speed": 25.0, "guidance": "straight", "sees": "none"})),
    "u-zone": ("A U-shaped no-fly zone across the straight path, open towards the ownship", _u_zone),
    "fleet9": ("The paper's 9-UAV ring (Fig. 8): each to its opposite point, all seeing all, with the obstacles",
               lambda: ring(9)),
}


def builtin_names():
    """Names and one-line descriptions of the built-in scenarios (plus the ring:N family)."""
    out = [(k, v[0]) for k, v in BUILTIN.items()]
    out.append(("ring:N", "N UAVs on a ring, each to its opposite point (N <= 9: the paper's ring and obstacles)"))
    out.append(("utm:DENSITY", "Random origin-destination flights over 5 km x 5 km at DENSITY UAVs per km^2 in the air, "
                               "departing over time, among the paper's zones tiled (options ,seed=S ,window=W ,size=KM "
                               ",zones=ed269|none)"))
    return out


def builtin_dict(name: str) -> dict | None:
    """The built-in scenario ``name`` as a dict, or None when there is none of that name."""
    if name in BUILTIN:
        return BUILTIN[name][1]()
    if name.startswith("ring:"):
        try:
            n = int(name.split(":", 1)[1])
        except ValueError:
            return None
        return ring(n)
    if name.startswith("utm:"):
        return utm(**_utm_options(name.split(":", 1)[1]))
    return None
