"""Reading a results folder for the HTML report, and writing the report.

`read_results_folder` reads what `uavdaa reproduce` and `uavdaa montecarlo` leave in a folder DIR into a
`uavdaa.viz.report.ReportInputs` (plain data: the runs table, Table 2 measured and published, the
summaries, risk ratios, figures and replays), which `uavdaa.viz.report.build_report` turns into one
HTML page; `write_report` does both and writes ``DIR/report.html``. Reading is forgiving: a file that
cannot be read becomes a note on the page and its section is left out.

What is read, and from where:

- the runs table: the Parquet rows of ``DIR/results`` and the unequipped reference runs of
  ``DIR/.reference`` (`uavdaa.experiments.store`), with the ``uavdaa run`` command line that flies a
  row again when there is one (`run_command`);
- Table 2: ``table2.json``, else ``summary.json``'s, else computed from the ``table2`` campaign's rows
  (`uavdaa.experiments.paper.table2`); the paper's Tables 1 and 2 from ``paper-experiments.json``;
- ``summary.json`` (the last `uavdaa reproduce`) and ``_summary/summary.json`` (the last
  `uavdaa montecarlo`);
- the risk ratios: ``risk_ratios.json``, ``_summary/risk_ratios.json`` or ``summary.json``'s;
- the figures: every ``*.png`` and ``*.svg`` in DIR and ``DIR/figures`` (an SVG beside a PNG of the same
  name is the same figure; ``DIR/report*.png`` are pictures of the report itself);
- the replays: ``DIR/_replays/<campaign>/<method>-<run>.json.gz``, embedded as their gzip bytes up to
  ``max_replay_bytes`` in total.
"""
from __future__ import annotations

import json
import math
import re
from pathlib import Path

from uavdaa.experiments.store import (
    REFERENCE_DIR,
    REPLAYS_DIR,
    RESULT_COLUMNS,
    RESULTS_DIR,
    SUMMARY_DIR,
    ResultStore,
    find_replays,
    load_replay,
    read_parts_skipping_unreadable,
)
from uavdaa.errors import ValidationError
from uavdaa.files import atomic_write_text, finite_or_none
from uavdaa.viz.replay import replay_svg
from uavdaa.viz.report import REPORT_NAME, ReportInputs, build_report

# Replays beyond this many gzip bytes in total are not embedded (the row says where the file is).
MAX_REPLAY_BYTES = 64 * 1024 * 1024


# ---------------------------------------------------------------------- small readers

_METHOD_ORDER = ("dgc", "apf", "pso", "vo", "mvp", "straight")


def replay_order(key) -> tuple:
    """Sort key of a stored replay (campaign, method, run): the ``fig5`` campaign (the paper's single
    scenario, a conflict with an intruder among the zones) first, DGC first within a campaign."""
    rank = _METHOD_ORDER.index(key[1]) if key[1] in _METHOD_ORDER else len(_METHOD_ORDER)
    return (key[0] != "fig5", key[0], rank, key[2])

def _read_json(path: Path, notes: list):
    """The JSON of ``path``, or None when it is missing or unreadable (unreadable: a note says so)."""
    if not path.is_file():
        return None
    try:
        return json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError) as e:
        notes.append(f"{path.name} could not be read ({type(e).__name__}: {e}); its section is left out.")
        return None


def _clean(v):
    """A value of a results row as JSON: NaN/NA -> None, numpy scalars -> Python."""
    if v is None:
        return None
    try:
        import numpy as np

        if isinstance(v, np.generic):
            v = v.item()
    except ImportError:  # pragma: no cover
        pass
    if isinstance(v, float):
        return v if math.isfinite(v) else None
    if isinstance(v, (bool, int, str)):
        return v
    try:
        import pandas as pd

        if pd.isna(v):
            return None
    except (ImportError, TypeError, ValueError):
        pass
    return str(v)


# ---------------------------------------------------------------------- the runs
def _load_rows(out_dir: Path, notes: list):
    """(results DataFrame, reference DataFrame); a corrupt part is skipped with a note."""
    store = ResultStore(out_dir)
    frames = []
    for reference, sub in ((False, RESULTS_DIR), (True, REFERENCE_DIR)):
        try:
            frames.append(store.read(reference=reference))
        except Exception as e:  # noqa: BLE001 - fall back to reading part by part
            df, bad = read_parts_skipping_unreadable(out_dir / sub)
            notes.append(f"{sub}/: {len(bad)} result parts could not be read and are left out "
                         f"({', '.join(bad[:5])}{'...' if len(bad) > 5 else ''}; first error: {e}).")
            frames.append(df)
    return frames[0], frames[1]


def _column_types(df) -> list:
    """[{"name", "type"}] of the runs table: the store's types, else the pandas dtype's kind."""
    typ = {"string": "string", "int64": "int", "float64": "float", "bool": "bool"}
    known = {n: typ[t] for n, t in RESULT_COLUMNS}
    cols = []
    for name in df.columns:
        t = known.get(name)
        if t is None:
            kind = df[name].dtype.kind
            t = "float" if kind == "f" else "int" if kind in "iu" else "bool" if kind == "b" else "string"
        cols.append({"name": str(name), "type": t})
    return cols


def _rows(df, cols) -> list:
    """The rows of ``df`` as lists of JSON values typed by ``cols``."""
    out = []
    types = [c["type"] for c in cols]
    for rec in df.itertuples(index=False, name=None):
        row = []
        for v, t in zip(rec, types):
            v = _clean(v)
            if v is not None and t == "int" and isinstance(v, float):
                v = int(v) if v.is_integer() else v
            if v is not None and t == "bool":
                v = bool(v)
            row.append(v)
        out.append(row)
    return out


def _campaign_overview(res, ref) -> list:
    """One row per campaign of the results: methods, runs, failures, reference runs, what was varied."""
    rows = []
    if res is None or not len(res):
        return rows
    for camp, g in res.groupby("campaign", sort=False):
        params = []
        for col, label in (("sigma", "sigma (m)"), ("n_vehicles", "UAVs"), ("intruder_angle", "intruder angle (rad)"),
                           ("ring_radius", "ring radius (m)"), ("repetition", "repetitions"), ("encounter", "encounters")):
            vals = g[col].dropna().unique() if col in g else []
            if len(vals) == 0:
                continue
            if col == "repetition":
                params.append(f"{label}: {len(vals)}")
            elif col == "encounter" or len(vals) > 6:
                params.append(f"{label}: {len(vals)} values" + (
                    f" {min(vals):g} to {max(vals):g}" if col != "encounter" else ""))
            else:
                params.append(f"{label}: {', '.join(f'{v:g}' for v in sorted(vals))}")
        nref = int((ref["campaign"] == camp).sum()) if ref is not None and len(ref) else 0
        rows.append({
            "campaign": camp, "methods": ", ".join(dict.fromkeys(g["method"])),
            "runs": ", ".join(f"{m} {n}" for m, n in g.groupby("method", sort=False).size().items()),
            "failed": int((g["status"] != "ok").sum()), "reference runs": nref,
            "scenarios": ", ".join(str(s) for s in dict.fromkeys(g["scenario"].dropna())),
            "varied": "; ".join(params) or "–",
            "config": ", ".join(dict.fromkeys(g["config_hash"].dropna())),
            "R0 (m)": ", ".join(f"{v:g}" for v in sorted(g["R0_m"].dropna().unique())),
        })
    return rows


def builtin_index() -> dict:
    """{scenario name: (CLI name, scenario dict)} of the built-in scenarios."""
    from uavdaa.scenario.builtin import BUILTIN, builtin_dict

    out = {}
    for key in BUILTIN:
        try:
            d = builtin_dict(key)
        except Exception:  # noqa: BLE001, S112 - a broken built-in only loses its command lines
            continue
        out.setdefault(d.get("name"), (key, d))
    return out


_BASE = {}  # CLI name -> the built-in's varied parameters (validated once per process)


def _builtin_parameters(cli, d):
    if cli not in _BASE:
        from uavdaa.scenario.model import scenario_from_dict

        try:
            p = scenario_from_dict(d).parameters
            _BASE[cli] = {"sigma": p.sensor.sigma, "R0_m": p.R0, "nmac_radius_m": p.nmac_radius}
        except Exception:  # noqa: BLE001
            _BASE[cli] = None
    return _BASE[cli]


def _fmt_value(v) -> str:
    v = float(v)
    return str(int(v)) if v.is_integer() else repr(v)


def run_command(row: dict, builtins: dict | None = None) -> str | None:
    """The ``uavdaa run`` command line that flies a results row again, or None when there is none.

    There is one when the row's scenario is a built-in one (by its name; ``ring-N`` is ``ring:N``) and
    the run has no per-run geometry (no ring intruder angle, no encounter file): single-scenario runs,
    repetitions and sigma sweeps. A sigma that differs from the scenario's becomes ``--set
    parameters.sensor.sigma=...``. Other overrides and the sensor filter of the campaign are not in the
    row, so the command assumes there were none.

    Examples
    --------
    >>> run_command({"scenario": "head-on", "method": "dgc", "seed": 7})
    'uavdaa run head-on --method dgc --seed 7'
    >>> run_command({"scenario": "paper-messolonghi-single", "method": "dgc", "seed": 1, "intruder_angle": 0.5}) is None
    True
    """
    name = row.get("scenario")
    if not name or row.get("method") is None or row.get("seed") is None:
        return None
    if finite_or_none(row.get("intruder_angle")) is not None or row.get("encounter") not in (None, ""):
        return None
    if isinstance(row.get("encounter"), float):
        return None
    builtins = builtin_index() if builtins is None else builtins
    m = re.fullmatch(r"ring-(\d+)", str(name))
    if name in builtins:
        cli, d = builtins[name]
    elif m:
        from uavdaa.scenario.builtin import ring

        cli, d = f"ring:{int(m[1])}", ring(int(m[1]))
    else:
        return None
    nv = finite_or_none(row.get("n_vehicles"))
    if nv is not None and int(nv) != len(d.get("vehicles", [])):
        return None
    parts = ["uavdaa", "run", cli, "--method", str(row["method"]), "--seed", str(int(row["seed"]))]
    base = _builtin_parameters(cli, d)
    if base is None:  # a broken built-in: no command rather than a wrong one
        return None
    # the varied parameters a results row records, as the overrides that set them
    for col, key in (("sigma", "parameters.sensor.sigma"), ("R0_m", "parameters.R0"),
                     ("nmac_radius_m", "parameters.nmac_radius")):
        v = finite_or_none(row.get(col))
        if v is not None and abs(v - float(base[col])) > 1e-9 * max(1.0, abs(v)):
            parts += ["--set", f"{key}={_fmt_value(v)}"]
    return " ".join(parts)


# ---------------------------------------------------------------------- the rest of the folder
def _table2(out_dir: Path, res, summary, notes: list):
    """(measured Table 2 or None, where it came from)."""
    ours = _read_json(out_dir / "table2.json", notes)
    source = "table2.json"
    if ours is None and summary and isinstance(summary.get("experiments", {}).get("table2"), dict):
        ours = summary["experiments"]["table2"].get("ours")
        source = "summary.json"
    if ours is None and res is not None and len(res) and (res["campaign"] == "table2").any():
        from uavdaa.experiments.paper import table2

        try:
            ours = table2(res[res["campaign"] == "table2"])
            source = "the table2 campaign's rows (no table2.json)"
        except Exception as e:  # noqa: BLE001
            notes.append(f"Table 2 could not be computed from the rows: {e}")
    return ours, (source if ours is not None else None)


def _risk_groups(out_dir: Path, summary, notes: list) -> dict:
    """{campaign: risk-ratio records} from risk_ratios.json, _summary/risk_ratios.json or summary.json."""
    groups = {}
    rr = _read_json(out_dir / "risk_ratios.json", notes)
    if isinstance(rr, dict):
        groups.update({k: v for k, v in rr.items() if isinstance(v, list)})
    mc = _read_json(out_dir / SUMMARY_DIR / "risk_ratios.json", notes)
    if isinstance(mc, list):
        for r in mc:
            if isinstance(r, dict):
                groups.setdefault(str(r.get("campaign") or "montecarlo"), []).append(r)
    if not groups and summary and isinstance(summary.get("risk_ratios"), dict):
        groups.update({k: v for k, v in summary["risk_ratios"].items() if isinstance(v, list)})
    return groups


def _figure_files(out_dir: Path) -> list:
    """[(path relative to DIR, bytes)] of the figures to show, DIR's first, then DIR/figures'."""
    files = []
    for folder in (out_dir, out_dir / "figures"):
        if folder.is_dir():
            # report*.png in DIR are pictures of the report itself (e.g. the browser test's screenshot)
            files += [p for p in sorted(folder.iterdir()) if p.suffix.lower() in (".png", ".svg") and p.is_file()
                      and not (folder == out_dir and p.name.startswith("report"))]
    # an SVG beside a PNG of the same name is the same figure: show the PNG, link neither
    stems_png = {(p.parent, p.stem) for p in files if p.suffix.lower() == ".png"}
    out = []
    for p in files:
        if p.suffix.lower() == ".png" or (p.parent, p.stem) not in stems_png:
            try:
                out.append((p.relative_to(out_dir).as_posix(), p.read_bytes()))
            except OSError:
                continue
    return out


def _replays(out_dir: Path, max_replay_bytes: int, notes: list):
    """([(key, gzip bytes)] to embed, {key: relative path} left out by the size limit)."""
    embedded, unembedded, total = [], {}, 0
    for key, path in sorted(find_replays(out_dir).items(), key=lambda kv: replay_order(kv[0])):
        k = f"{key[0]}/{key[1]}/{key[2]}"
        try:
            blob = path.read_bytes()
        except OSError as e:
            notes.append(f"replay {path.relative_to(out_dir)} could not be read: {e}")
            continue
        if blob[:2] != b"\x1f\x8b":
            notes.append(f"replay {path.relative_to(out_dir)} is not gzip data; left out.")
            continue
        if total + len(blob) > max_replay_bytes:
            unembedded[k] = path.relative_to(out_dir).as_posix()
            continue
        total += len(blob)
        embedded.append((k, blob))
    if unembedded:
        notes.append(f"{len(unembedded)} stored replays were not embedded: the report keeps at most "
                     f"{max_replay_bytes / 2**20:.0f} MiB of replays.")
    return embedded, unembedded


def read_results_folder(out_dir, *, max_replay_bytes: int = MAX_REPLAY_BYTES, trajectory_meta=None) -> ReportInputs:
    """What the report of results folder ``out_dir`` shows, as plain data (see the module's docstring).

    Parameters
    ----------
    out_dir : str or path
        A results folder of ``uavdaa reproduce`` or ``uavdaa montecarlo`` (``--out``).
    max_replay_bytes : int
        Embed stored replays up to this many (gzip) bytes in total; the others are listed as not embedded.
    trajectory_meta : dict, optional
        {file stem: {"method", "where"}} of the trajectory SVGs written for this report (`write_replay_svgs`).

    Returns
    -------
    uavdaa.viz.report.ReportInputs
    """
    import pandas as pd

    from uavdaa.experiments.paper import paper_experiments
    from uavdaa.experiments.summary import RISK_NOTE

    out_dir = Path(out_dir)
    notes = []
    summary = _read_json(out_dir / "summary.json", notes)
    if summary is not None and not isinstance(summary, dict):
        notes.append("summary.json is not an object; left out.")
        summary = None
    res, ref = _load_rows(out_dir, notes)
    both = pd.concat([res, ref], ignore_index=True) if len(ref) else res
    cols = _column_types(both)
    rows = _rows(both, cols)
    builtins = builtin_index()
    names = [c["name"] for c in cols]
    commands = {}
    for i, r in enumerate(rows):
        cmd = run_command(dict(zip(names, r)), builtins)
        if cmd:
            commands[str(i)] = cmd
    replays, unembedded = _replays(out_dir, max_replay_bytes, notes)
    table2, table2_source = _table2(out_dir, res, summary, notes)
    camp = _read_json(out_dir / SUMMARY_DIR / "summary.json", notes)
    if not isinstance(camp, dict) or not isinstance(camp.get("methods"), dict):
        camp = None
    figures = _figure_files(out_dir)
    risk = _risk_groups(out_dir, summary, notes)
    flown = [name for name in dict.fromkeys(res["scenario"].dropna()) if name in builtins] if len(res) else []
    paper = paper_experiments()
    return ReportInputs(
        folder=str(out_dir.resolve()), columns=cols, rows=rows, n_results=len(res), commands=commands,
        replays=replays, unembedded_replays=unembedded, table2=table2, table2_source=table2_source,
        paper_table2=paper.get("paper_table_2", {}), paper_table1=paper.get("paper_table_1") or {},
        summary=summary, campaign_summary=camp, risk_ratios=risk, risk_note=RISK_NOTE, figures=figures,
        trajectory_meta=dict(trajectory_meta or {}), campaigns=_campaign_overview(res, ref),
        scenarios=[(name, *builtins[name]) for name in flown], notes=notes)


# ---------------------------------------------------------------------- writing
def write_replay_svgs(out_dir, replays: dict | None = None, *, log=None) -> list:
    """Write ``DIR/figures/trajectories-<method>.svg`` from the first stored replay of each method.

    "First" prefers the ``fig5`` campaign (the paper's single scenario), then campaigns and runs in
    order. Returns the paths written.
    """
    out_dir = Path(out_dir)
    replays = find_replays(out_dir) if replays is None else replays
    first = {}
    for key in sorted(replays, key=replay_order):
        first.setdefault(key[1], key)
    written = []
    for method, (campaign, _, run) in first.items():
        try:
            data = load_replay(replays[(campaign, method, run)])
        except (OSError, ValueError, EOFError) as e:
            if log:
                log(f"report: replay {replays[(campaign, method, run)]} could not be read: {e}")
            continue
        path = out_dir / "figures" / f"trajectories-{method}.svg"
        title = f"Trajectories: {method.upper()} ({data.get('scenario')}, {campaign} run {run}, seed {data.get('seed')})"
        atomic_write_text(path, replay_svg(data, title=title), mode=0o644)
        written.append(path)
    return written


def write_report(out_dir, *, title=None, figures: bool = True, log=None,
                 max_replay_bytes: int = MAX_REPLAY_BYTES, progress=None) -> Path:
    """Write ``out_dir/report.html``, the self-contained report of a results folder, and return its path.

    Parameters
    ----------
    out_dir : str or path
        A results folder of ``uavdaa reproduce`` or ``uavdaa montecarlo`` (``--out``).
    title : str, optional
        The page's title (default "uavdaa report: <folder name>").
    figures : bool
        Also write ``out_dir/figures/trajectories-<method>.svg`` from the first stored replay of each method.
    log : callable, optional
        Called with one-line messages (unreadable replays).
    max_replay_bytes : int
        Embed stored replays up to this many (gzip) bytes in total; the others are listed as not embedded.
    progress : bool, optional
        A progress bar over the stages on stderr; default only when stderr is a terminal.

    Raises
    ------
    FileNotFoundError
        ``out_dir`` is not a folder.
    ValidationError
        ``out_dir`` holds nothing of a results folder (no results/, _replays/, table2.json, summary.json,
        risk_ratios.json or figures).
    """
    out_dir = Path(out_dir)
    if not out_dir.is_dir():
        raise FileNotFoundError(f"{out_dir}: no such folder")
    markers = (RESULTS_DIR, REPLAYS_DIR, REFERENCE_DIR, SUMMARY_DIR, "figures", "table2.json", "summary.json",
               "risk_ratios.json")
    if not any((out_dir / m).exists() for m in markers) and not any(out_dir.glob("*.png")):
        raise ValidationError(f"{out_dir}: not a results folder (no results/, _replays/, summary.json or table2.json)")
    import sys

    from tqdm.auto import tqdm

    bar = tqdm(total=3 if figures else 2, desc="report", unit="stage", file=sys.stderr, dynamic_ncols=True,
               disable=None if progress is None else not progress)
    traj = {}
    if figures:
        bar.set_postfix_str("trajectory figures")
        replays = find_replays(out_dir)
        for p in write_replay_svgs(out_dir, replays, log=log):
            method = p.stem[len("trajectories-"):]
            key = min((k for k in replays if k[1] == method), key=replay_order)
            traj[p.stem] = {"method": method.upper(), "where": f"{key[0]} run {key[2]}"}
        bar.update()
    bar.set_postfix_str("page")
    inputs = read_results_folder(out_dir, max_replay_bytes=max_replay_bytes, trajectory_meta=traj)
    text = build_report(inputs, title=title)
    bar.update()
    path = out_dir / REPORT_NAME
    bar.set_postfix_str("writing")
    # readable by all, like a plain new file (an atomic write's temporary file is 0600)
    atomic_write_text(path, text, mode=0o644)
    bar.update()
    bar.close()
    return path
