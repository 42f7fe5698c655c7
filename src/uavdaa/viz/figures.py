"""Static figures of runs and campaigns (matplotlib, Agg): the paper's Figs. 5-9."""
from __future__ import annotations

import numpy as np


def _plt():
    import matplotlib

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt

    return plt


def draw_obstacles(ax, scenario, *, R0=None):
    from matplotlib.patches import Polygon as MplPolygon

    for o in scenario.obstacles:
        ax.add_patch(MplPolygon(o.vertices, closed=True, facecolor="0.75", edgecolor="0.3", lw=1, zorder=1))
        c = o.vertices.mean(axis=0)
        ax.text(c[0], c[1], o.name, ha="center", va="center", fontsize=7, color="0.2", zorder=2)


def draw_side_view(ax, data):
    """The side view of a 3-D replay (`uavdaa.viz.replay.side_view_geometry`) on a matplotlib axis."""
    from matplotlib.patches import Rectangle

    from uavdaa.viz.replay import side_view_geometry

    g = side_view_geometry(data)
    (s0, s1), (z0, z1) = g["s_range"], g["z_range"]
    h0 = g["h0"]
    for a, b, lo, hi, every, name in g["boxes"]:
        bottom = z0 if lo is None else max(lo, z0)
        top = z1 if hi is None else min(hi, z1)
        if top <= bottom:
            continue
        ax.add_patch(Rectangle((a, bottom), b - a, top - bottom, facecolor="0.75", edgecolor="0.3", lw=1,
                               hatch="//" if every else None, alpha=0.7, zorder=1, gid="side-zone"))
        ax.text(0.5 * (a + b), top, name, ha="center", va="top", fontsize=7, color="0.2", zorder=2, clip_on=True)
    for i, segs in enumerate(g["paths"]):
        for k, seg in enumerate(segs):
            q = np.array(seg)
            if i == 0 and h0 > 0:
                ax.fill_between(q[:, 0], q[:, 1] - h0, q[:, 1] + h0, color="C0", alpha=0.12, lw=0, zorder=2,
                                label=f"ownship \u00b1 h0 = {h0:g} m" if k == 0 else None)
            ax.plot(q[:, 0], q[:, 1], color=f"C{i}", lw=2.0 if i == 0 else 1.2, zorder=3,
                    label=(data["vehicles"][i]["id"] if k == 0 else None))
    ax.set_xlim(s0, s1)
    ax.set_ylim(z0, z1)
    ax.set_xlabel("Distance along the ownship's route (m)")
    ax.set_ylabel("Altitude (m" + (f", {g['reference']}" if g["reference"] else "") + ")")
    ax.legend(fontsize=7, loc="best")
    ax.set_title("Side view (zones: vertical limits)")
    return ax


def plot_run(result, path=None, *, title=None, straight=True, svg=False):
    """Fig. 5 for a single run (trajectories, heading, distances) or Fig. 8 for a fleet.

    Fig. 5's panel (c) draws the ownship's signed distance to each obstacle and its distance to each
    other vehicle (the vehicle-vehicle distance, its closest approach marked), with R0 dashed.

    A 3-D run (``result.altitudes`` set) gets a side view beside the plan view (`draw_side_view`):
    altitude against distance along the ownship's route, the h0 band about the ownship and the zones'
    vertical limits as boxes; the other panels follow it. A 2-D run is drawn as before.

    Returns the matplotlib Figure; writes it to ``path`` (PNG, SVG or PDF by extension) if given, and
    with ``svg=True`` an SVG copy beside a PNG, for papers.
    """
    plt = _plt()
    sc = result.scenario
    n = len(sc.vehicles)
    fleet = n > 2 and all(g != "scripted" for g in result.guidance) and all(v.sees == "all" for v in sc.vehicles)
    R0 = sc.parameters.R0
    three_d = result.altitudes is not None
    if fleet:
        fig, axes = plt.subplots(1, 2 + three_d, figsize=(12 + 5.5 * three_d, 5.2))
    else:
        fig, axes = plt.subplots(1, 3 + three_d, figsize=(16 + 5.5 * three_d, 5))
    if three_d:
        draw_side_view(axes[1], result.replay_data(every=1))
        axes = [axes[0], *axes[2:]]
    ax = axes[0]
    draw_obstacles(ax, sc)
    P = result.positions
    for i, v in enumerate(sc.vehicles):
        lw = 2.0 if i == 0 else 1.2
        ax.plot(P[:, i, 0], P[:, i, 1], lw=lw, label=f"{v.id} ({result.guidance[i]})", zorder=3)
        ax.plot(*v.start, "o", ms=4, color="k", zorder=4)
        ax.plot(*v.goal, "x", ms=6, color="k", zorder=4)
    if straight and not fleet:
        v0 = sc.vehicles[0]
        ax.plot([v0.start[0], v0.goal[0]], [v0.start[1], v0.goal[1]], "k--", lw=0.8, label="ownship straight path")
        if np.any(np.isfinite(result.estimates)):
            for j in range(1, n):
                e = result.estimates[:, j]
                if np.any(np.isfinite(e)):
                    ax.plot(e[:, 0], e[:, 1], ".", ms=1.5, alpha=0.4, label=f"{sc.vehicles[j].id} estimated")
    ax.set_aspect("equal")
    ax.set_xlabel("East (m)")
    ax.set_ylabel("North (m)")
    ax.legend(fontsize=7, loc="best")
    ax.set_title(title or ("(a) Trajectories" if not fleet else f"(a) Trajectories of {n} UAVs"))
    t = result.times
    if fleet:
        ax = axes[1]
        for i in range(n):
            for j in range(i + 1, n):
                d = np.hypot(*(P[:, i] - P[:, j]).T)
                ax.plot(t, d, lw=0.8)
        ax.axhline(R0, ls="--", color="k", lw=1)
        ax.set_xlabel("Time (s)")
        ax.set_ylabel("Distance between UAVs (m)")
        ax.set_ylim(0, min(ax.get_ylim()[1], 8 * R0 * 3))
        ax.set_title(f"(b) {n * (n - 1) // 2} pairwise distances; R0 dashed")
    else:
        ax = axes[1]
        for i, v in enumerate(sc.vehicles):
            h = result.headings[:, i]
            ok = np.isfinite(h)
            ax.plot(t[ok], np.degrees(np.unwrap(h[ok])), label=v.id)
        ax.set_xlabel("Time (s)")
        ax.set_ylabel("Heading (deg)")
        ax.legend(fontsize=7)
        ax.set_title("(b) Heading angle")
        ax = axes[2]
        for j, name in enumerate(result.obstacle_names):
            ax.plot(t, result.distance_obstacles[:, j], label=name)
        for j in range(1, n):
            d = result.distance_vehicles[:, j]
            line, = ax.plot(t, d, label=f"{sc.vehicles[j].id} (vehicle-vehicle)", lw=2.0, gid=f"vehicle-distance-{j}")
            if np.any(np.isfinite(d)):
                i_min = int(np.nanargmin(d))
                ax.plot(t[i_min], d[i_min], "v", color=line.get_color(), ms=6)
                ax.annotate(f"{d[i_min]:.1f} m", (t[i_min], d[i_min]), xytext=(4, -10), textcoords="offset points",
                            fontsize=7, color=line.get_color())
        ax.axhline(R0, ls="--", color="k", lw=1, label=f"R0 = {R0:g} m")
        ax.set_ylim(min(0, np.nanmin(result.distance_obstacles) if result.distance_obstacles.size else 0) - 5, 6 * R0)
        ax.set_xlabel("Time (s)")
        ax.set_ylabel("Distance (m)")
        ax.legend(fontsize=7)
        ax.set_title("(c) Distance to obstacles and intruders")
    fig.tight_layout()
    if path is not None:
        save_figure(fig, path, svg=svg)
    return fig


def save_figure(fig, path, *, dpi=130, svg=False):
    """Write a figure atomically (temporary file and rename), format from the extension.

    With ``svg=True`` and a raster ``path``, an SVG of the same figure is written beside it.
    """
    import io
    from pathlib import Path

    from uavdaa.files import atomic_write_bytes

    plt = _plt()
    buf = io.BytesIO()
    fmt = Path(path).suffix.lstrip(".").lower() or "png"
    fig.savefig(buf, format=fmt, dpi=dpi)
    if svg and fmt != "svg":
        vec = io.BytesIO()
        fig.savefig(vec, format="svg")
        atomic_write_bytes(Path(path).with_suffix(".svg"), vec.getvalue())
    plt.close(fig)
    atomic_write_bytes(path, buf.getvalue())
