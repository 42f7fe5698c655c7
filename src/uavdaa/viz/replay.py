"""Drawing a replay: the trajectories of one run as a standalone SVG (the Fig. 5 (a) equivalent for papers).

A replay is the compact JSON-ready view of a run that `uavdaa.sim.SimResult.replay_data` builds and a
campaign stores beside its rows (`uavdaa.experiments.store.replay_path`); the HTML report's player
(`uavdaa.viz.report`) animates the same data in the browser.
"""
from __future__ import annotations

import math
from html import escape

_COLORS = ["#1f5fa8", "#e6730f", "#2e8b3a", "#c62828", "#7b4fb3", "#8c564b", "#d6479b", "#6f7780", "#a7a41f", "#13a3b8"]


def replay_svg(data: dict, *, title: str | None = None, width: int = 720) -> str:
    """The trajectories of a replay (`SimResult.replay_data`) as a standalone SVG document.

    The Fig. 5 (a) equivalent for papers: obstacles with their names, every vehicle's path, starts
    (dots), goals (crosses), the ownship's straight path (dashed) and its estimates of the others
    (small dots), a 100/200/500 m grid with metre labels, and a legend.

    A 3-D replay (with ``h0`` and altitudes, `is_3d`) gets a side view beside the plan view
    (`side_view_svg`): every vehicle's altitude against its distance along the ownship's route, the
    h0 band about the ownship, and the zones near the route as boxes of their vertical limits.
    """
    top = 34 if title else 12
    body, height = _plan_body(data, width, top)
    side_w = 0
    if is_3d(data):
        side_w = max(360, round(0.62 * width))
        side, side_h = side_view_svg_parts(data, x_offset=width, top=top, width=side_w, height=max(height, 300))
        body = body + side
        height = max(height, side_h)
    total = width + side_w
    out = [(f'<svg xmlns="http://www.w3.org/2000/svg" width="{total}" height="{height}" '
            f'viewBox="0 0 {total} {height}" font-family="DejaVu Sans, Arial, sans-serif">'),
           f'<rect x="0" y="0" width="{total}" height="{height}" fill="#ffffff"/>']
    if title:
        out.append(f'<text x="{total / 2:.1f}" y="20" font-size="14" text-anchor="middle">{escape(title)}</text>')
    out += body
    out.append("</svg>")
    return "\n".join(out) + "\n"


def _grid(out: list, xs: tuple, ys: tuple, vline, hline) -> list:
    """Append a light grid group to ``out``: ``vline(x)`` every ``xs[2]`` from ``xs[0]`` to ``xs[1]``, ``hline(y)``
    likewise; return the ticks ``[("x", x), ..., ("y", y), ...]``."""
    out.append('<g stroke="#e6e9ed" stroke-width="1">')
    ticks = []
    for axis, (lo, hi, step), line in (("x", xs, vline), ("y", ys, hline)):
        v = math.ceil(lo / step) * step
        while v <= hi:
            out.append(line(v))
            ticks.append((axis, v))
            v += step
    out.append("</g>")
    return ticks


def _plan_body(data: dict, width: int, top: int) -> tuple:
    """The plan view's SVG elements (list of str) and the drawing's height (px)."""
    frames = data.get("frames") or []
    vehicles = data.get("vehicles") or []
    obstacles = data.get("obstacles") or []
    xs, ys = [], []

    def add(p):
        if p is not None and len(p) == 2 and p[0] is not None and p[1] is not None:
            xs.append(float(p[0]))
            ys.append(float(p[1]))

    for o in obstacles:
        for p in o.get("vertices", []):
            add(p)
    for v in vehicles:
        add(v.get("start"))
        add(v.get("goal"))
    for f in frames:
        for p in f.get("pos", []):
            add(p)
    if not xs:
        xs, ys = [0.0, 1.0], [0.0, 1.0]
    x0, x1, y0, y1 = min(xs), max(xs), min(ys), max(ys)
    m = 0.05 * max(x1 - x0, y1 - y0, 100.0)
    x0, x1, y0, y1 = x0 - m, x1 + m, y0 - m, y1 + m
    left, right, bottom = 58, 16, 44
    s = (width - left - right) / (x1 - x0)
    height = round(top + bottom + (y1 - y0) * s)

    def X(x):
        return left + (x - x0) * s

    def Y(y):
        return top + (y1 - y) * s

    out = []
    span = max(x1 - x0, y1 - y0)
    step = 500 if span > 3000 else 200 if span > 1200 else 100
    ticks = _grid(out, (x0, x1, step), (y0, y1, step),
                  lambda gx: f'<line x1="{X(gx):.1f}" y1="{top}" x2="{X(gx):.1f}" y2="{Y(y0):.1f}"/>',
                  lambda gy: f'<line x1="{left}" y1="{Y(gy):.1f}" x2="{X(x1):.1f}" y2="{Y(gy):.1f}"/>')
    out.append(f'<rect x="{left}" y="{top}" width="{X(x1) - left:.1f}" height="{Y(y0) - top:.1f}" fill="none" '
               f'stroke="#333" stroke-width="1"/>')
    for axis, v in ticks:
        if axis == "x":
            out.append(f'<text x="{X(v):.1f}" y="{Y(y0) + 14:.1f}" font-size="10" text-anchor="middle">{v:g}</text>')
        else:
            out.append(f'<text x="{left - 4}" y="{Y(v) + 3:.1f}" font-size="10" text-anchor="end">{v:g}</text>')
    out.append(f'<text x="{(left + X(x1)) / 2:.1f}" y="{height - 8}" font-size="11" text-anchor="middle">East (m)</text>')
    out.append(f'<text x="14" y="{(top + Y(y0)) / 2:.1f}" font-size="11" text-anchor="middle" '
               f'transform="rotate(-90 14 {(top + Y(y0)) / 2:.1f})">North (m)</text>')
    for o in obstacles:
        V = [p for p in o.get("vertices", []) if p and p[0] is not None]
        if not V:
            continue
        pts = " ".join(f"{X(p[0]):.1f},{Y(p[1]):.1f}" for p in V)
        cx = sum(p[0] for p in V) / len(V)
        cy = sum(p[1] for p in V) / len(V)
        out.append(f'<polygon points="{pts}" fill="#c4c4c4" stroke="#4d4d4d" stroke-width="1"/>')
        out.append(f'<text x="{X(cx):.1f}" y="{Y(cy) + 3:.1f}" font-size="9" fill="#333" text-anchor="middle">'
                   f'{escape(str(o.get("name") or ""))}</text>')
    if vehicles:
        v0 = vehicles[0]
        out.append(f'<line x1="{X(v0["start"][0]):.1f}" y1="{Y(v0["start"][1]):.1f}" x2="{X(v0["goal"][0]):.1f}" '
                   f'y2="{Y(v0["goal"][1]):.1f}" stroke="#000" stroke-width="0.8" stroke-dasharray="5 4"/>')
    legend = []
    for i, v in enumerate(vehicles):
        col = _COLORS[i % len(_COLORS)]
        # a vehicle that leaves the airspace has NaN positions: split its path there
        segs, cur = [], []
        for f in frames:
            p = f["pos"][i] if i < len(f.get("pos", [])) else None
            if p is None or p[0] is None or p[1] is None:
                if cur:
                    segs.append(cur)
                cur = []
            else:
                cur.append(f"{X(p[0]):.1f},{Y(p[1]):.1f}")
        if cur:
            segs.append(cur)
        for seg in segs:
            out.append(f'<polyline points="{" ".join(seg)}" fill="none" stroke="{col}" '
                       f'stroke-width="{2.0 if i == 0 else 1.3}"/>')
        legend.append((col, f'{v.get("id")} ({v.get("guidance")})', "line"))
        if i > 0:
            est = [f["est"][i] for f in frames if i < len(f.get("est", []))]
            dots = [f'<circle cx="{X(p[0]):.1f}" cy="{Y(p[1]):.1f}" r="1.2"/>' for p in est
                    if p and p[0] is not None and p[1] is not None]
            if dots:
                out.append(f'<g fill="{col}" opacity="0.35">' + "".join(dots) + "</g>")
                legend.append((col, f'{v.get("id")} estimated by the ownship', "dot"))
    for v in vehicles:
        sx, sy = X(v["start"][0]), Y(v["start"][1])
        gx_, gy_ = X(v["goal"][0]), Y(v["goal"][1])
        out.append(f'<circle cx="{sx:.1f}" cy="{sy:.1f}" r="3" fill="#000"/>')
        out.append(f'<path d="M{gx_ - 4:.1f},{gy_ - 4:.1f}L{gx_ + 4:.1f},{gy_ + 4:.1f}M{gx_ - 4:.1f},{gy_ + 4:.1f}'
                   f'L{gx_ + 4:.1f},{gy_ - 4:.1f}" stroke="#000" stroke-width="1.5"/>')
    legend.append(("#000", "ownship straight path", "dash"))
    ly = top + 8
    lx = X(x1) - 210
    out.append(f'<rect x="{lx - 6:.1f}" y="{ly - 4}" width="212" height="{14 * len(legend) + 6}" fill="#fff" '
               f'fill-opacity="0.85" stroke="#bbb"/>')
    for col, label, kind in legend:
        if kind == "dot":
            out.append(f'<circle cx="{lx + 9:.1f}" cy="{ly + 5}" r="2" fill="{col}" opacity="0.6"/>')
        else:
            dash = ' stroke-dasharray="4 3"' if kind == "dash" else ""
            out.append(f'<line x1="{lx:.1f}" y1="{ly + 5}" x2="{lx + 18:.1f}" y2="{ly + 5}" stroke="{col}" '
                       f'stroke-width="2"{dash}/>')
        out.append(f'<text x="{lx + 24:.1f}" y="{ly + 9}" font-size="10">{escape(label)}</text>')
        ly += 14
    return out, height


# ---------------------------------------------------------------------------------------- side view
def is_3d(data: dict) -> bool:
    """Whether a replay is of a 3-D run: it has ``h0`` and altitudes in its frames."""
    return data.get("h0") is not None and any(f.get("alt") for f in data.get("frames") or [])


def route_axis(data: dict) -> tuple:
    """``(origin, unit vector)`` of the ownship's route, start to goal (the side view's horizontal axis);
    a vehicle at p is at ``(p - origin) . u`` along it (m)."""
    vehicles = data.get("vehicles") or []
    if not vehicles:
        return (0.0, 0.0), (1.0, 0.0)
    a, b = vehicles[0]["start"], vehicles[0]["goal"]
    dx, dy = b[0] - a[0], b[1] - a[1]
    n = math.hypot(dx, dy)
    return (a[0], a[1]), ((dx / n, dy / n) if n > 1e-9 else (1.0, 0.0))


def _nice_step(span: float, ticks: int = 6) -> float:
    raw = max(span, 1e-9) / ticks
    mag = 10 ** math.floor(math.log10(raw))
    return next(m * mag for m in (1, 2, 5, 10) if m * mag >= raw)


def side_view_geometry(data: dict) -> dict:
    """What the side view of a 3-D replay draws, in metres (shared by the SVG and `plot_run`).

    Returns
    -------
    dict
        ``paths``: per vehicle, a list of segments of ``(s, z)`` points (s the distance along the
        ownship's route, `route_axis`; a vehicle gone splits its path); ``boxes``: per zone near the
        route, ``(s_min, s_max, lower, upper, every, label)`` (limits None when open; ``every`` when
        its reference differs from the scenario's, so that it blocks at every altitude);
        ``s_range`` / ``z_range``: the plot's extent; ``h0`` and ``reference``.
    """
    frames = data.get("frames") or []
    vehicles = data.get("vehicles") or []
    h0 = float(data.get("h0") or 0.0)
    R0 = float(data.get("R0") or 0.0)
    reference = data.get("altitude_reference")
    (ox, oy), (ux, uy) = route_axis(data)

    def along(p):
        return (p[0] - ox) * ux + (p[1] - oy) * uy

    def lateral(p):
        return -(p[0] - ox) * uy + (p[1] - oy) * ux

    paths = []
    lat_max = 0.0
    for i in range(len(vehicles)):
        segs, cur = [], []
        for f in frames:
            pos, alt = f.get("pos") or [], f.get("alt") or []
            p = pos[i] if i < len(pos) else None
            z = alt[i] if i < len(alt) else None
            if p is None or p[0] is None or p[1] is None or z is None:
                if cur:
                    segs.append(cur)
                cur = []
                continue
            cur.append((along(p), float(z)))
            if i == 0:
                lat_max = max(lat_max, abs(lateral(p)))
        if cur:
            segs.append(cur)
        paths.append(segs)
    pts = [q for segs in paths for seg in segs for q in seg] or [(0.0, 0.0), (1.0, 1.0)]
    s0, s1 = min(q[0] for q in pts), max(q[0] for q in pts)
    z0, z1 = min(q[1] for q in pts) - 2 * h0, max(q[1] for q in pts) + 2 * h0
    corridor = lat_max + R0
    boxes = []
    for o in data.get("obstacles") or []:
        V = [p for p in o.get("vertices", []) if p and p[0] is not None]
        if not V:
            continue
        lats = [lateral(p) for p in V]
        if min(lats) > corridor or max(lats) < -corridor:
            continue
        ss = [along(p) for p in V]
        every = bool(reference and o.get("ref") and str(o["ref"]).upper() != str(reference).upper())
        lo, hi = (None, None) if every else (o.get("lower"), o.get("upper"))
        name = str(o.get("name") or "") + (f" ({o['ref']}: all altitudes)" if every else "")
        boxes.append((min(ss), max(ss), lo, hi, every, name))
        for lim in (lo, hi):  # a limit near the flight widens the plot to show it
            if lim is not None and z0 - 4 * h0 <= lim <= z1 + 4 * h0:
                z0, z1 = min(z0, lim - 0.5 * h0), max(z1, lim + 0.5 * h0)
    m = 0.04 * max(s1 - s0, 100.0)
    if z1 - z0 < 1.0:
        z0, z1 = z0 - 1.0, z1 + 1.0
    return {"paths": paths, "boxes": boxes, "s_range": (s0 - m, s1 + m), "z_range": (z0, z1), "h0": h0,
            "reference": reference}


def side_view_svg_parts(data: dict, *, x_offset: float = 0.0, top: int = 12, width: int = 440,
                        height: int = 320) -> tuple:
    """The side view of a 3-D replay as SVG elements: ``(list of str, height px)``.

    Horizontal: distance along the ownship's route (`route_axis`, m); vertical: altitude (m, in the
    scenario's ``altitude_reference`` when it has one). Every vehicle's altitude against its own
    distance along the route (a projection on the vertical plane through the route); the band
    z +- h0 about the ownship (shaded); each zone that comes within the ownship's largest lateral
    deviation plus R0 of the route, as a box over its extent along the route between its
    ``lower`` and ``upper`` limits (open limits and limits off the plot run to its edge, dashed).
    A zone whose ``ref`` differs from the scenario's reference blocks at every altitude
    (`uavdaa.sim.setup.zones_in_band`) and is drawn over the whole height, hatched.
    """
    g = side_view_geometry(data)
    paths, boxes, h0, reference = g["paths"], g["boxes"], g["h0"], g["reference"]
    (s0, s1), (z0, z1) = g["s_range"], g["z_range"]
    gap, left, right, bottom = 18, 62, 14, 44
    x_left = x_offset + gap + left
    x_right = x_offset + width - right
    y_top, y_bot = top, height - bottom

    def X(v):
        return x_left + (v - s0) / (s1 - s0) * (x_right - x_left)

    def Y(v):
        return y_bot - (v - z0) / (z1 - z0) * (y_bot - y_top)

    def clip_z(v, default):
        return default if v is None else min(max(v, z0), z1)

    out = ['<g class="side-view">',
           '<defs><pattern id="side-hatch" width="6" height="6" patternUnits="userSpaceOnUse" '
           'patternTransform="rotate(45)"><line x1="0" y1="0" x2="0" y2="6" stroke="#888" stroke-width="1.2"/>'
           '</pattern><clipPath id="side-clip">'
           f'<rect x="{x_left:.1f}" y="{y_top}" width="{x_right - x_left:.1f}" height="{y_bot - y_top}"/></clipPath></defs>']
    step_s, step_z = _nice_step(s1 - s0), _nice_step(z1 - z0, 5)
    ticks = _grid(out, (s0, s1, step_s), (z0, z1, step_z),
                  lambda v: f'<line x1="{X(v):.1f}" y1="{y_top}" x2="{X(v):.1f}" y2="{y_bot}"/>',
                  lambda v: f'<line x1="{x_left:.1f}" y1="{Y(v):.1f}" x2="{x_right:.1f}" y2="{Y(v):.1f}"/>')
    out.append('<g clip-path="url(#side-clip)">')
    for a, b, lo, hi, every, name in boxes:
        ya, yb = Y(clip_z(hi, z1)), Y(clip_z(lo, z0))
        fill = "url(#side-hatch)" if every else "#c4c4c4"
        out.append(f'<rect class="side-zone" x="{X(a):.1f}" y="{ya:.1f}" width="{max(X(b) - X(a), 1.0):.1f}" '
                   f'height="{max(yb - ya, 1.0):.1f}" fill="{fill}" fill-opacity="0.7" stroke="none"/>')
        for lim, edge, yv in ((hi, z1, ya), (lo, z0, yb)):
            open_side = lim is None or not (z0 <= lim <= z1)
            dash = ' stroke-dasharray="4 3"' if open_side else ""
            out.append(f'<line x1="{X(a):.1f}" y1="{yv:.1f}" x2="{X(b):.1f}" y2="{yv:.1f}" stroke="#4d4d4d" '
                       f'stroke-width="1"{dash}/>')
        out.append(f'<line x1="{X(a):.1f}" y1="{ya:.1f}" x2="{X(a):.1f}" y2="{yb:.1f}" stroke="#4d4d4d"/>'
                   f'<line x1="{X(b):.1f}" y1="{ya:.1f}" x2="{X(b):.1f}" y2="{yb:.1f}" stroke="#4d4d4d"/>')
        out.append(f'<text x="{(X(a) + X(b)) / 2:.1f}" y="{min(max(ya + 12, y_top + 12), y_bot - 4):.1f}" '
                   f'font-size="9" fill="#333" text-anchor="middle">{escape(name)}</text>')
    if paths and h0 > 0:
        for seg in paths[0]:
            upper = " ".join(f"{X(q[0]):.1f},{Y(q[1] + h0):.1f}" for q in seg)
            lower = " ".join(f"{X(q[0]):.1f},{Y(q[1] - h0):.1f}" for q in reversed(seg))
            out.append(f'<polygon class="side-h0-band" points="{upper} {lower}" fill="{_COLORS[0]}" '
                       'fill-opacity="0.12" stroke="none"/>')
    for i, segs in enumerate(paths):
        col = _COLORS[i % len(_COLORS)]
        for seg in segs:
            pts_ = " ".join(f"{X(q[0]):.1f},{Y(q[1]):.1f}" for q in seg)
            out.append(f'<polyline class="side-path" data-vehicle="{i}" points="{pts_}" fill="none" stroke="{col}" '
                       f'stroke-width="{2.0 if i == 0 else 1.3}"/>')
    out.append("</g>")
    out.append(f'<rect x="{x_left:.1f}" y="{y_top}" width="{x_right - x_left:.1f}" height="{y_bot - y_top}" '
               'fill="none" stroke="#333" stroke-width="1"/>')
    for axis, v in ticks:
        if axis == "x":
            out.append(f'<text x="{X(v):.1f}" y="{y_bot + 14}" font-size="10" text-anchor="middle">{v:g}</text>')
        else:
            out.append(f'<text x="{x_left - 4:.1f}" y="{Y(v) + 3:.1f}" font-size="10" text-anchor="end">{v:g}</text>')
    out.append(f'<text x="{(x_left + x_right) / 2:.1f}" y="{height - 8}" font-size="11" text-anchor="middle">'
               "Distance along the ownship's route (m)</text>")
    ylab = f"Altitude (m{', ' + escape(str(reference)) if reference else ''})"
    yc = (y_top + y_bot) / 2
    xl = x_offset + gap + 14
    out.append(f'<text x="{xl:.1f}" y="{yc:.1f}" font-size="11" text-anchor="middle" '
               f'transform="rotate(-90 {xl:.1f} {yc:.1f})">{ylab}</text>')
    out.append(f'<text x="{x_right - 4:.1f}" y="{y_top + 12}" font-size="10" text-anchor="end" fill="#333">'
               f'side view; shaded: ownship altitude &#177; h0 = {h0:g} m</text>')
    out.append("</g>")
    return out, height
