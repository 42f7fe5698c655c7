"""Risk ratios over encounter sets, as MIT Lincoln Laboratory's DEGAS computes them.

For an event E (a loss of separation, an NMAC) the risk ratio of a method is

    RR = P(E | equipped with the method) / P(E | unequipped),

both rates estimated on the same encounters, the unequipped ones flown with method ``straight`` (the
ownship holds its course). The encounters are paired (same geometry, same seed), so the confidence
interval resamples encounters with replacement and recomputes both rates from the same resample. The
events that happen only with the method are *induced*, those that happen only without it *resolved*.

Events (a run's ownship, from its metrics):

- ``loss_of_separation``: minimum separation (to obstacles and vehicles) < R0;
- ``loss_of_separation_vehicles``: minimum separation to the other vehicles < R0;
- ``nmac``: minimum separation to the other vehicles < ``parameters.nmac_radius`` (500 ft by default).

Runs that failed, or whose separation was already lost at t = 0, are left out (in both members of the
pair).
"""
from __future__ import annotations

import math

import numpy as np

EVENTS = ("loss_of_separation", "loss_of_separation_vehicles", "nmac")
KEY = ("campaign", "config_hash", "run")


def event_indicator(df, event: str) -> np.ndarray:
    """Boolean array: did each row's run have ``event``?"""
    if event == "loss_of_separation_vehicles":
        d = df["min_separation_vehicles_m"].to_numpy(dtype=float, na_value=np.nan)
        r0 = df["R0_m"].to_numpy(dtype=float, na_value=np.nan)
        return np.nan_to_num(d, nan=np.inf) < r0
    if event in ("loss_of_separation", "nmac"):
        return df[event].fillna(False).to_numpy(dtype=bool)
    raise ValueError(f"risk event {event!r}: unknown (known: {', '.join(EVENTS)})")


def _ratio(a, b):
    if b == 0:
        return math.nan if a == 0 else math.inf
    return a / b


def paired_risk_ratio(with_method, without, *, n_boot: int = 2000, confidence: float = 0.95, seed: int = 0) -> dict:
    """Risk ratio of paired event indicators with its bootstrap interval and induced / resolved counts.

    Parameters
    ----------
    with_method, without : array_like of bool, shape (n,)
        Event of encounter i with the method and without it (unequipped).

    Returns
    -------
    dict
        ``encounters``, ``events_with``, ``events_without``, ``rate_with``, ``rate_without``, ``risk_ratio``
        (None when no encounter has the event unequipped), ``ci_low``, ``ci_high`` (percentile bootstrap
        over encounters), ``induced``, ``resolved``, ``unresolved``.

    Examples
    --------
    >>> paired_risk_ratio([True, False, False, False], [True, True, False, False])["risk_ratio"]
    0.5
    """
    a = np.asarray(with_method, dtype=bool).ravel()
    b = np.asarray(without, dtype=bool).ravel()
    if a.shape != b.shape:
        raise ValueError(f"paired_risk_ratio: {a.size} and {b.size} encounters")
    n = a.size
    out = {"encounters": int(n), "events_with": int(a.sum()), "events_without": int(b.sum()),
           "rate_with": float(a.mean()) if n else None, "rate_without": float(b.mean()) if n else None,
           "risk_ratio": None, "ci_low": None, "ci_high": None,
           "induced": int(np.sum(a & ~b)), "resolved": int(np.sum(~a & b)), "unresolved": int(np.sum(a & b))}
    if n == 0 or b.sum() == 0:
        return out
    out["risk_ratio"] = float(a.sum() / b.sum())
    rng = np.random.default_rng(seed)
    idx = rng.integers(0, n, size=(int(n_boot), n))
    sa, sb = a[idx].sum(axis=1), b[idx].sum(axis=1)
    with np.errstate(divide="ignore", invalid="ignore"):
        r = np.where(sb > 0, sa / np.where(sb > 0, sb, 1), np.where(sa > 0, np.inf, np.nan))
    r = r[~np.isnan(r)]
    if r.size:
        alpha = (1 - confidence) / 2
        lo, hi = np.quantile(r, [alpha, 1 - alpha], method="inverted_cdf")
        out["ci_low"] = float(lo) if math.isfinite(lo) else None
        out["ci_high"] = float(hi) if math.isfinite(hi) else None  # None: unbounded
    return out


def risk_ratios(df, reference=None, *, reference_method: str = "straight", events=EVENTS, by=None,
                n_boot: int = 2000, confidence: float = 0.95, seed: int = 0):
    """Risk ratios of every method of ``df`` against the unequipped runs of the same encounters.

    Parameters
    ----------
    df : pandas.DataFrame
        Result rows (`load_results`); rows of ``reference_method`` in it are used as the reference when
        ``reference`` is None.
    reference : pandas.DataFrame, optional
        The reference rows (``load_results(dir, reference=True)`` holds both).
    events : sequence of str
        Among ``loss_of_separation``, ``loss_of_separation_vehicles``, ``nmac``.
    by : sequence of str, optional
        Further columns to group by (e.g. ``["sigma"]``); the campaign always is.
    n_boot, confidence, seed
        Bootstrap resamples, interval level and seed.

    Returns
    -------
    pandas.DataFrame
        One row per (campaign, by..., method, event) with the fields of `paired_risk_ratio`, plus
        ``excluded`` (encounters left out: failed, separation lost at t = 0, or not flown unequipped).
    """
    import pandas as pd

    by = list(by or [])
    if reference is not None and len(reference):
        ref_all = reference[reference["method"] == reference_method]
        df_all = pd.concat([df[df["method"] != reference_method], ref_all], ignore_index=True)
    else:
        df_all = df
    ref = df_all[df_all["method"] == reference_method]
    rows = []
    if not len(df_all):
        return pd.DataFrame(rows)
    for (campaign,), cdf in df_all.groupby(["campaign"], sort=True):
        cref = ref[ref["campaign"] == campaign]
        for method in sorted(set(cdf["method"]) - {reference_method}):
            mdf = cdf[cdf["method"] == method]
            merged = mdf.merge(cref, on=list(KEY), suffixes=("", "_ref"), how="left")
            valid = ((merged["status"] == "ok") & (merged["status_ref"] == "ok")
                     & ~merged["initial_separation_lost"].fillna(False).astype(bool)
                     & ~merged["initial_separation_lost_ref"].fillna(False).astype(bool))
            groups = merged[valid].groupby(by, sort=True, dropna=False) if by else [((), merged[valid])]
            for gkey, g in groups:
                gkey = gkey if isinstance(gkey, tuple) else (gkey,)
                total = int(np.sum(merged[by].eq(pd.Series(gkey, index=by)).all(axis=1))) if by else len(merged)
                refcols = g[[c for c in g.columns if c.endswith("_ref")]].rename(columns=lambda c: c[:-4])
                for event in events:
                    r = paired_risk_ratio(event_indicator(g, event), event_indicator(refcols, event),
                                          n_boot=n_boot, confidence=confidence, seed=seed)
                    row = {"campaign": campaign, **dict(zip(by, gkey)), "method": method,
                           "reference": reference_method, "event": event, **r, "excluded": total - len(g)}
                    rows.append(row)
    return pd.DataFrame(rows)


def records(df) -> list:
    """A DataFrame as a list of JSON-ready dicts (NaN -> None, numpy scalars -> Python)."""
    out = []
    for rec in df.to_dict(orient="records"):
        clean = {}
        for k, v in rec.items():
            if isinstance(v, (np.generic,)):
                v = v.item()
            if isinstance(v, float) and not math.isfinite(v):
                v = None
            clean[k] = v
        out.append(clean)
    return out
