"""The result store of a results folder: one Parquet part per run, written atomically, and the replays."""
from __future__ import annotations

import os
import re
from pathlib import Path

from uavdaa.errors import ValidationError
from uavdaa.files import atomic_write_bytes


# ---------------------------------------------------------------- the result store
#
# A results folder DIR holds:
#   DIR/results/part-<campaign>-<config hash>-<method>-<run>.parquet   one row per run (the dataset)
#   DIR/.reference/part-...parquet.ref the unequipped reference runs (method 'straight') flown only
#                                      for the risk ratios: Parquet files too, kept out of the dataset by the
#                                      leading dot (pyarrow skips names starting with '.' or '_') and by the
#                                      suffix (globs such as DIR/**/*.parquet in DuckDB or polars miss them)
#   DIR/_summary/ ...                  summaries of `uavdaa montecarlo` (out of the dataset too)
#   DIR/_replays/<campaign>/<method>-<run>.json.gz   the replay of a run (`SimResult.replay_data`), gzipped
#                                      JSON, written before the run's part (so a stored row has its replay)
# Every part has the same fixed schema, so readers that take the schema from the first file (pyarrow,
# polars, DuckDB) see every column. A part is written to a hidden temporary file and renamed, so a
# kill at any moment leaves either the whole part or none; its name is the run's identity, so a
# rerun can neither double nor lose a row.
#
# `ResultStore.compact` (``uavdaa compact DIR``) merges the parts of a folder into one file,
# DIR/results/compacted-<n>.parquet (DIR/.reference/compacted-<n>.parquet.ref), and removes them: a
# campaign of 10 000 runs then leaves one file. The store reads compacted files as it reads parts, and
# their rows count as done on resume. A row found in a part and in a compacted file (a compaction
# killed between writing its file and removing the parts) is read once, from the part.

RESULTS_DIR = "results"
REFERENCE_DIR = ".reference"
SUMMARY_DIR = "_summary"
REPLAYS_DIR = "_replays"
_REPLAY_FILE = re.compile(r"^(?P<method>.+)-(?P<run>\d+)\.json\.gz$")

# (column, arrow type) -- identity and bookkeeping, the campaign's varied parameters, then the metrics
# of `SimResult.metrics()` under the names of `uavdaa run --json`.
_ID_COLUMNS = [
    ("campaign", "string"), ("method", "string"), ("run", "int64"), ("seed", "int64"),
    ("config_hash", "string"), ("status", "string"), ("error", "string"), ("wall_time_s", "float64"),
]
PARAMETER_COLUMNS = [
    ("sigma", "float64"), ("n_vehicles", "int64"), ("intruder_angle", "float64"), ("ring_radius", "float64"),
    ("repetition", "int64"), ("encounter", "string"), ("nmac_radius_m", "float64"),
]
METRIC_COLUMNS = [
    ("scenario", "string"), ("engine", "string"),
    ("min_separation_m", "float64"), ("min_separation_obstacles_m", "float64"),
    ("min_separation_vehicles_m", "float64"), ("fleet_min_separation_m", "float64"),
    ("fleet_min_separation_obstacles_m", "float64"), ("fleet_min_separation_vehicles_m", "float64"),
    ("flight_time_s", "float64"), ("arrived", "bool"), ("fleet_arrived", "bool"), ("path_length_m", "float64"),
    ("detour_ratio", "float64"), ("time_separation_lost_s", "float64"), ("loss_of_separation", "bool"),
    ("nmac", "bool"), ("initial_separation_lost", "bool"), ("side_switches", "int64"),
    ("resolution_episodes", "int64"),
    ("compute_time_s", "float64"), ("fleet_compute_time_s", "float64"), ("decisions", "int64"),
    ("fleet_decisions", "int64"), ("steps", "int64"), ("vehicles", "int64"), ("R0_m", "float64"),
]
RESULT_COLUMNS = _ID_COLUMNS + PARAMETER_COLUMNS + METRIC_COLUMNS
# columns that measure the machine, not the flight: they differ between reruns and executors
TIMING_COLUMNS = ("wall_time_s", "compute_time_s", "fleet_compute_time_s")


class StoreError(Exception):
    """The results folder cannot be used (missing, read-only, full); one line for the user."""


def result_schema():
    """The fixed Arrow schema of every result part."""
    import pyarrow as pa

    types = {"string": pa.string(), "int64": pa.int64(), "float64": pa.float64(), "bool": pa.bool_()}
    return pa.schema([(name, types[typ]) for name, typ in RESULT_COLUMNS])


RESULT_SUFFIX = ".parquet"
REFERENCE_SUFFIX = ".parquet.ref"


def _part_name(campaign: str, config_hash: str, method: str, run: int, *, reference: bool = False) -> str:
    suffix = REFERENCE_SUFFIX if reference else RESULT_SUFFIX
    return f"part-{campaign}-{config_hash}-{method}-{int(run):06d}{suffix}"


COMPACTED_PREFIX = "compacted-"


def _is_compacted(name: str) -> bool:
    return name.startswith(COMPACTED_PREFIX) and name.endswith((RESULT_SUFFIX, REFERENCE_SUFFIX))


def _compacted_files(folder: Path) -> list:
    if not folder.is_dir():
        return []
    return sorted((p for p in folder.iterdir() if _is_compacted(p.name)), key=lambda p: p.name)


def _parse_part(name: str):
    """(campaign, config_hash, method, run) of a part file name (result or reference), or None."""
    suffix = next((x for x in (RESULT_SUFFIX, REFERENCE_SUFFIX) if name.endswith(x)), None)
    if not name.startswith("part-") or suffix is None:
        return None
    body = name[len("part-"):-len(suffix)]
    # a configuration hash (12 hex digits) anchors the split, so a method may hold '-' ('dgc-coop')
    m = _PART.match(body)
    if m is not None:
        return m["campaign"], m["hash"], m["method"], int(m["run"])
    parts = body.rsplit("-", 3)
    if len(parts) != 4 or not parts[3].isdigit():
        return None
    return parts[0], parts[1], parts[2], int(parts[3])


_PART = re.compile(r"^(?P<campaign>.+)-(?P<hash>[0-9a-f]{12})-(?P<method>.+)-(?P<run>\d+)$")


def safe_name(text: str) -> str:
    """A campaign or method name usable in a file name (letters, digits, '_', '.', '-')."""
    out = "".join(c if (c.isalnum() or c in "_.-") else "_" for c in str(text)).strip(".")
    if not out:
        raise ValidationError(f"campaign name {text!r}: needs at least one letter or digit")
    return out


class ResultStore:
    """The Parquet store of a results folder: one file per run, written atomically.

    Parameters
    ----------
    root : str or path
        The results folder DIR; the dataset is ``DIR/results``, reference runs ``DIR/.reference``.
    """

    def __init__(self, root):
        self.root = Path(root)
        self.results = self.root / RESULTS_DIR
        self.reference = self.root / REFERENCE_DIR

    def _dir(self, reference: bool) -> Path:
        return self.reference if reference else self.results

    # -------------------------------------------------------------- setup
    def prepare(self, *, min_free_bytes: int = 1 << 20) -> None:
        """Create the folders, check they can be written, and remove stray temporary files.

        Raises `StoreError` when the folder cannot be created or written or the disk is (nearly) full.
        """
        for d in (self.results, self.reference):
            try:
                d.mkdir(parents=True, exist_ok=True)
            except OSError as e:
                raise StoreError(f"{self.root}: cannot create the results folder: {e.strerror or e}") from None
        probe = self.results / f".probe-{os.getpid()}.tmp"
        try:
            with open(probe, "wb") as f:
                f.write(b"\0" * 65536)
                f.flush()
                os.fsync(f.fileno())
        except OSError as e:
            raise StoreError(f"{self.root}: cannot write results here: {e.strerror or e}") from None
        finally:
            try:
                probe.unlink()
            except OSError:
                pass
        try:
            import shutil

            free = shutil.disk_usage(self.results).free
        except OSError:
            free = None
        if free is not None and free < min_free_bytes:
            raise StoreError(f"{self.root}: the disk is full ({free} bytes free)")
        self.remove_temporary()

    def remove_temporary(self) -> int:
        """Delete temporary files left by an interrupted write (hidden ``.*.tmp``); return how many."""
        n = 0
        for d in (self.results, self.reference):
            if not d.is_dir():
                continue
            for p in d.iterdir():
                if p.name.startswith(".") and p.name.endswith(".tmp"):
                    try:
                        p.unlink()
                        n += 1
                    except OSError:
                        pass
        return n

    # -------------------------------------------------------------- identities
    def identities(self, *, reference: bool = False):
        """Set of (campaign, config_hash, method, run) of the rows present (parts and compacted files)."""
        import pyarrow.parquet as pq

        d = self._dir(reference)
        if not d.is_dir():
            return set()
        out = set()
        for p in d.iterdir():
            ident = _parse_part(p.name)
            if ident is not None:
                out.add(ident)
        for p in _compacted_files(d):
            t = pq.read_table(p, columns=list(_IDENTITY))
            out.update(zip(*(t.column(c).to_pylist() for c in _IDENTITY)))
        return out

    def discard_other_configs(self, campaign: str, config_hash: str) -> int:
        """Remove the rows of ``campaign`` written with another configuration; return how many."""
        import pyarrow.compute as pc
        import pyarrow.parquet as pq

        n = 0
        for reference in (False, True):
            d = self._dir(reference)
            if not d.is_dir():
                continue
            for p in d.iterdir():
                ident = _parse_part(p.name)
                if ident is not None and ident[0] == campaign and ident[1] != config_hash:
                    p.unlink()
                    n += 1
            for p in _compacted_files(d):
                t = pq.read_table(p, schema=result_schema())
                stale = pc.and_(pc.equal(t["campaign"], campaign), pc.not_equal(t["config_hash"], config_hash))
                k = pc.sum(pc.cast(stale, "int64")).as_py() or 0
                if k:
                    _write_table(p, t.filter(pc.invert(stale)))
                    n += k
        return n

    # -------------------------------------------------------------- compaction
    def compact(self) -> dict:
        """Merge every part (and earlier compacted file) of the folder into one Parquet file per folder.

        The new file is written atomically before anything is removed, so a kill at any moment loses
        no row (a row then in two files is read once). Returns ``{"results": (files before, rows),
        "reference": (files before, rows)}``.
        """
        out = {}
        for reference in (False, True):
            d = self._dir(reference)
            parts = [p for p in d.iterdir() if _parse_part(p.name) is not None] if d.is_dir() else []
            old = _compacted_files(d)
            if not parts and len(old) <= 1:
                out["reference" if reference else "results"] = (len(parts) + len(old), _rows(old))
                continue
            table = _read_table(d)
            k = max((int(p.name[len(COMPACTED_PREFIX):].split(".")[0]) for p in old
                     if p.name[len(COMPACTED_PREFIX):].split(".")[0].isdigit()), default=0) + 1
            target = d / f"{COMPACTED_PREFIX}{k:06d}{REFERENCE_SUFFIX if reference else RESULT_SUFFIX}"
            _write_table(target, table)
            for p in parts + old:
                p.unlink()
            out["reference" if reference else "results"] = (len(parts) + len(old), table.num_rows)
        return out

    # -------------------------------------------------------------- rows
    def write_row(self, row: dict, *, reference: bool = False) -> Path:
        """Write one run's row as its own Parquet part (atomically); return the part's path."""
        import pyarrow as pa
        import pyarrow.parquet as pq

        table = pa.Table.from_pylist([row], schema=result_schema())
        sink = pa.BufferOutputStream()
        pq.write_table(table, sink)
        path = self._dir(reference) / _part_name(row["campaign"], row["config_hash"], row["method"], row["run"],
                                                 reference=reference)
        atomic_write_bytes(path, sink.getvalue().to_pybytes())
        return path

    def read(self, *, reference: bool = False, campaigns=None):
        """The rows as a pandas DataFrame (``campaigns``: names to keep), sorted by campaign, method, run."""
        return read_parts(self._dir(reference), campaigns=campaigns)


_IDENTITY = ("campaign", "config_hash", "method", "run")


def _rows(files) -> int:
    import pyarrow.parquet as pq

    return sum(pq.ParquetFile(p).metadata.num_rows for p in files)


def _write_table(path, table) -> None:
    import pyarrow as pa
    import pyarrow.parquet as pq

    sink = pa.BufferOutputStream()
    pq.write_table(table, sink)
    atomic_write_bytes(path, sink.getvalue().to_pybytes())


def _read_table(folder: Path, campaigns=None):
    """The rows of a folder's compacted files and parts as one Arrow table, each identity once."""
    import pyarrow as pa
    import pyarrow.compute as pc
    import pyarrow.dataset as ds

    schema = result_schema()
    if folder.is_dir():
        parts = sorted(str(p) for p in folder.iterdir() if _parse_part(p.name) is not None
                       and (campaigns is None or _parse_part(p.name)[0] in set(campaigns)))
    else:
        parts = []
    compacted = [str(p) for p in _compacted_files(folder)]
    files = compacted + parts  # parts last: a part wins over a compacted copy of its row
    if not files:
        return schema.empty_table()
    table = ds.dataset(files, format="parquet", schema=schema).to_table()
    if campaigns is not None and compacted:
        table = table.filter(pc.is_in(table["campaign"], value_set=pa.array(list(campaigns))))
    if compacted and table.num_rows:
        keys = table.select(list(_IDENTITY)).to_pandas()
        keep = ~keys.duplicated(keep="last").to_numpy()
        if not keep.all():
            table = table.filter(pa.array(keep))
    return table


def read_parts(folder, *, campaigns=None):
    """Read a folder of result parts (and compacted files) into a pandas DataFrame with the fixed schema."""
    table = _read_table(Path(folder), campaigns)
    df = table.to_pandas()
    if len(df):
        df = df.sort_values(["campaign", "method", "run"], kind="stable").reset_index(drop=True)
    return df


def read_parts_skipping_unreadable(folder):
    """`read_parts` of the parts that can be read, and the names of those that cannot.

    Returns ``(DataFrame, names)``: the rows of every readable part of ``folder`` (sorted by campaign,
    method, run) and the file names of the parts pyarrow could not read. For a folder with corrupt
    parts, where `read_parts` raises.
    """
    import pandas as pd
    import pyarrow.parquet as pq

    folder = Path(folder)
    frames, bad = [], []
    for p in sorted(folder.iterdir()) if folder.is_dir() else []:
        if _parse_part(p.name) is None:
            continue
        try:
            frames.append(pq.read_table(p, schema=result_schema()).to_pandas())
        except Exception:  # noqa: BLE001 - any unreadable part is left out and named
            bad.append(p.name)
    if not frames:
        return read_parts(folder / "__none__"), bad
    df = pd.concat(frames, ignore_index=True)
    return df.sort_values(["campaign", "method", "run"], kind="stable").reset_index(drop=True), bad


def load_results(path, *, reference: bool = False):
    """The result rows of a results folder as a pandas DataFrame.

    Parameters
    ----------
    path : str or path
        The folder given as ``--out`` (or its ``results`` subfolder).
    reference : bool
        Also include the unequipped reference runs (method ``straight``) flown for the risk ratios.

    Returns
    -------
    pandas.DataFrame
        One row per (campaign, method, run) with the columns of `RESULT_COLUMNS`.

    Examples
    --------
    >>> load_results("no-such-folder").empty
    True
    """
    import pandas as pd

    p = Path(path)
    if p.name == RESULTS_DIR and not (p / RESULTS_DIR).is_dir():
        p = p.parent
    store = ResultStore(p)
    df = store.read()
    if reference:
        ref = store.read(reference=True)
        if len(ref):
            df = pd.concat([df, ref], ignore_index=True) if len(df) else ref
    return df


# ---------------------------------------------------------------- replays
def replay_path(out_dir, campaign: str, method: str, run: int) -> Path:
    """Where a campaign keeps the replay of one run: DIR/_replays/<campaign>/<method>-<run>.json.gz.

    The leading underscore keeps the folder out of a Parquet dataset read over DIR (pyarrow, DuckDB
    and polars skip files and folders whose names start with '_' or '.').
    """
    return Path(out_dir) / REPLAYS_DIR / campaign / f"{method}-{int(run):05d}.json.gz"


def replay_bytes(data: dict) -> bytes:
    """A replay (`SimResult.replay_data`) as the gzip bytes of its compact JSON (no time stamp)."""
    import gzip
    import json

    return gzip.compress(json.dumps(data, separators=(",", ":")).encode("utf-8"), mtime=0)


def save_replay(path, data: dict) -> None:
    """Write a replay as gzipped JSON, atomically."""
    atomic_write_bytes(path, replay_bytes(data))


def load_replay(path) -> dict:
    """Read a replay written by `save_replay` (or a campaign)."""
    import gzip
    import json

    with gzip.open(path, "rt", encoding="utf-8") as f:
        return json.load(f)


def find_replays(out_dir) -> dict:
    """The stored replays of a results folder: {(campaign, method, run): path}, sorted."""
    root = Path(out_dir) / REPLAYS_DIR
    out = {}
    if not root.is_dir():
        return out
    for camp in sorted(p for p in root.iterdir() if p.is_dir()):
        for f in sorted(camp.iterdir()):
            m = _REPLAY_FILE.match(f.name)
            if m and f.is_file():
                out[(camp.name, m["method"], int(m["run"]))] = f
    return out
