"""Recorded trajectories (encounter files, ADS-B) and their conversion to a scenario.

Conversion rules (``tracks_to_scenario``):

- every recorded aircraft but the ownship flies as a scripted intruder along its recording:
  ``"guidance": "scripted", "sees": "none", "trajectory": {"t", "xy"[, "sigma_xy"]}`` with t = 0 at the
  first recorded time of the whole encounter;
- the encounter's ownship (a track with ``role == "ownship"``) becomes the FIRST vehicle, flying DGC
  (``"sees": "all"``) from where its recording starts to where it ends at its mean recorded ground speed;
- without an ownship (ADS-B alone), a default ownship is made to cross the longest track at right angles:
  it flies straight at that track's mean ground speed on the heading 90 degrees clockwise of the track's
  heading at its mid time, placed so that it reaches the track's mid-time position at the mid time (a
  collision course: the intruder comes from the ownship's right, so the ownship has to give way), and its
  flight lasts as long as the track;
- parameters fit manned traffic: the ``"well_clear"`` separation preset (R0 = 2000 ft = 609.6 m), NMAC
  radius 500 ft = 152.4 m, intruder recognition range 5 nmi = 9260 m, dt = 0.1 s (finer if the recording
  is), time_limit = 1.5 x the encounter's duration (rounded up to 10 s), capture radius
  max(5 m, ownship speed x dt) so that a fast ownship cannot step over its goal;
- sensor: ``sigma = 0``, ``velocity_sigma = 0``, filter ``"none"``: recorded positions are used as they
  are. Per-sample position sigmas from the file (DAIDALUS SUM columns) go to ``sigma_xy``;
- altitudes are kept: an intruder's trajectory has its recorded ``z``, the ownship its recorded first
  altitude (``altitude_m``) and last (``goal_altitude_m``). They are used only when the scenario is 3-D
  (``parameters.h0`` set, e.g. ``--set parameters.h0=137.16``); ``about`` reports each intruder's
  recorded closest approach and the vertical separation there.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from datetime import datetime, timezone
from pathlib import Path

import numpy as np

from uavdaa.errors import ValidationError

from .errors import ImportFormatError
from .geodesy import LocalProjection

__all__ = ["Track", "tracks_to_scenario"]

SCENARIO_FORMAT = "uavdaa-scenario/1"
FT = 0.3048
NMI = 1852.0
WELL_CLEAR_R0 = 2000 * FT  # 609.6 m
NMAC_RADIUS = 500 * FT  # 152.4 m
RECOGNITION_RANGE = 5 * NMI  # 9260 m
_PRESETS = {"paper": 50.0, "nmac": NMAC_RADIUS, "well_clear": WELL_CLEAR_R0}
_ROUND_XY = 4  # 0.1 mm
_ROUND_T = 6  # 1 microsecond


@dataclass(frozen=True, eq=False)
class Track:
    """One aircraft's recorded trajectory.

    Attributes
    ----------
    id : str
        Aircraft name from the file (DAIDALUS/MIT LL ``NAME``, ADS-B ``icao24``).
    t : ndarray, shape (N,)
        Time (s), strictly increasing, on the file's clock (seconds since the Unix epoch for ADS-B).
    xy : ndarray, shape (N, 2), or None
        Position (m), x east, y north, for files in local Cartesian coordinates.
    lonlat : ndarray, shape (N, 2), or None
        Position in degrees ``[lon, lat]`` (WGS84), for geodetic files. Exactly one of xy, lonlat is set.
    alt : ndarray, shape (N,), or None
        Altitude (m) as recorded (barometric for ADS-B), or as converted by the ADS-B readers.
    alt_reference : str or None
        The reference of ``alt`` when a reader converted it (``"AMSL"``, ``"WGS84"``); it becomes the
        scenario's ``parameters.altitude_reference``. None: as recorded, reference unstated.
    velocity : ndarray, shape (N, 2), or None
        Ground velocity (m/s), east and north at the sample.
    sigma_xy : ndarray, shape (N, 2), or None
        Per-sample position standard deviation east and north (m).
    sigma_velocity : ndarray, shape (N, 2), or None
        Per-sample velocity standard deviation east and north (m/s).
    role : str
        ``"ownship"`` or ``"intruder"``.
    source : str
        The file's name.
    notes : tuple of str
        What the reader noticed or chose, for the scenario's ``about``.
    """

    id: str
    t: np.ndarray
    xy: np.ndarray | None = None
    lonlat: np.ndarray | None = None
    alt: np.ndarray | None = None
    velocity: np.ndarray | None = None
    sigma_xy: np.ndarray | None = None
    sigma_velocity: np.ndarray | None = None
    role: str = "intruder"
    source: str = ""
    notes: tuple = field(default=())
    alt_reference: str | None = None

    def __post_init__(self) -> None:
        t = np.asarray(self.t, dtype=float)
        if t.ndim != 1 or t.size == 0:
            raise ValueError("t must be a non-empty 1-D array")
        if np.any(np.diff(t) <= 0):
            raise ValueError("t must be strictly increasing")
        object.__setattr__(self, "t", t)
        if (self.xy is None) == (self.lonlat is None):
            raise ValueError("exactly one of xy and lonlat must be given")
        for name, width in (("xy", 2), ("lonlat", 2), ("velocity", 2), ("sigma_xy", 2), ("sigma_velocity", 2), ("alt", 0)):
            value = getattr(self, name)
            if value is None:
                continue
            arr = np.asarray(value, dtype=float)
            shape = (t.size, width) if width else (t.size,)
            if arr.shape != shape:
                raise ValueError(f"{name} must have shape {shape}, got {arr.shape}")
            object.__setattr__(self, name, arr)
        if self.role not in ("ownship", "intruder"):
            raise ValueError(f"role must be 'ownship' or 'intruder', got {self.role!r}")

    @property
    def geodetic(self) -> bool:
        """True when positions are lon/lat."""
        return self.lonlat is not None

    @property
    def duration(self) -> float:
        """Last minus first time (s)."""
        return float(self.t[-1] - self.t[0])

    @property
    def ground_speed(self) -> np.ndarray | None:
        """(N,) recorded ground speed (m/s), or None."""
        return None if self.velocity is None else np.hypot(self.velocity[:, 0], self.velocity[:, 1])

    def local_xy(self, projection: LocalProjection | None = None) -> np.ndarray:
        """(N, 2) positions in metres: ``xy`` as it is, or ``lonlat`` through ``projection``."""
        if self.xy is not None:
            return self.xy
        if projection is None:
            raise ValueError(f"track {self.id!r} is in lon/lat: a projection is needed")
        return projection.forward_points(self.lonlat)

    def mean_ground_speed(self, xy: np.ndarray | None = None) -> float:
        """Mean of the recorded ground speed (its finite samples), else path length / duration (m/s)."""
        gs = self.ground_speed
        if gs is not None and np.any(np.isfinite(gs)):
            return float(np.mean(gs[np.isfinite(gs)]))
        if xy is None:
            xy = self.xy
        if xy is None or self.duration <= 0:
            return float("nan")
        return float(np.sum(np.hypot(*np.diff(xy, axis=0).T)) / self.duration)


# ------------------------------------------------------------------------------------------ helpers


def _bbox_centre_lonlat(tracks) -> tuple[float, float]:
    every = np.concatenate([tr.lonlat for tr in tracks])
    lon = every[:, 0]
    lat = every[:, 1]
    return (0.5 * (float(lon.min()) + float(lon.max())), 0.5 * (float(lat.min()) + float(lat.max())))


def _interp_xy(t_query, t, xy) -> np.ndarray:
    return np.column_stack([np.interp(t_query, t, xy[:, 0]), np.interp(t_query, t, xy[:, 1])])


def _closest_approach(own_t, own_xy, own_alt, t, xy, alt) -> tuple[float, float, float | None] | None:
    """(distance m, time on the file clock, vertical separation m or None) over the common time span."""
    mask = (t >= own_t[0]) & (t <= own_t[-1])
    if not np.any(mask):
        return None
    tq = t[mask]
    own_q = _interp_xy(tq, own_t, own_xy)
    d = np.hypot(*(xy[mask] - own_q).T)
    i = int(np.argmin(d))
    dz = None
    if own_alt is not None and alt is not None:
        dz = float(abs(alt[mask][i] - np.interp(tq[i], own_t, own_alt)))
    return float(d[i]), float(tq[i]), dz


def _heading_at(t, xy, t_mid) -> np.ndarray:
    """Unit direction of travel around ``t_mid`` (east, north)."""
    half = min(10.0, 0.25 * float(t[-1] - t[0]))
    a, b = _interp_xy(np.array([t_mid - half, t_mid + half]), t, xy)
    d = b - a
    if np.hypot(*d) < 1e-6:
        d = xy[-1] - xy[0]
    if np.hypot(*d) < 1e-6:
        return np.array([0.0, 1.0])
    return d / np.hypot(*d)


def _unique_id(wanted: str, used: set) -> str:
    base = str(wanted).strip() or "aircraft"
    candidate = base
    k = 1
    while candidate in used:
        k += 1
        candidate = f"{base}_{k}"
    used.add(candidate)
    return candidate


def _utc(t: float) -> str:
    """``", 2019-05-24T21:18:39Z"`` for a time that reads as Unix seconds (after 1980), else ``""``."""
    if 3.2e8 < t < 4.1e9:
        stamp = datetime.fromtimestamp(round(t, 3), tz=timezone.utc)
        spec = "seconds" if stamp.microsecond == 0 else "milliseconds"
        return ", " + stamp.replace(tzinfo=None).isoformat(timespec=spec) + "Z"
    return ""


def _fmt_s(value: float) -> str:
    return f"{value:.1f}".rstrip("0").rstrip(".")


# ------------------------------------------------------------------------------------------ scenario


def tracks_to_scenario(
    tracks,
    *,
    origin=None,
    name: str | None = None,
    zones=None,
    separation: str | None = "well_clear",
    recognition_range: float = RECOGNITION_RANGE,
    fmt_label: str | None = None,
) -> dict:
    """A scenario dict from recorded tracks (an encounter, or ADS-B traffic alone).

    Parameters
    ----------
    tracks : sequence of Track
        All geodetic or all local. At most one has ``role == "ownship"``; without one, a default ownship
        crossing the longest track is made (see the module notes).
    origin : (float, float), optional
        ``(lon, lat)`` of the local plane's origin. Default: for geodetic tracks ``zones.origin_lonlat``
        when zones are given, else the centre of the recorded positions' lon/lat bounding box; local
        tracks keep their own frame (an origin given then only declares where that frame is).
    name : str, optional
        Scenario name; default the source file's stem.
    zones : ZoneSet, optional
        Zones to add as obstacles; they must share the origin.
    separation : str or None
        Preset for ``parameters.separation``: ``"well_clear"`` (default, manned traffic), ``"nmac"``,
        ``"paper"`` or None.
    recognition_range : float
        ``parameters.recognition_range_intruder`` (m); default 5 nmi.
    fmt_label : str, optional
        How ``about`` names the file format (e.g. ``"DAIDALUS"``).

    Returns
    -------
    dict
        In the ``uavdaa-scenario/1`` format; every choice is stated in ``about``.

    Raises
    ------
    ImportFormatError
        The ownship's recording is too short to give a start, a goal and a speed.
    ValueError
        Mixed geodetic and local tracks, several ownships, no tracks.
    """
    tracks = list(tracks)
    if not tracks:
        raise ValidationError("no tracks")
    if separation is not None and separation not in _PRESETS:
        raise ValidationError(f"separation must be one of {sorted(_PRESETS)} or None, got {separation!r}")
    geodetic = {tr.geodetic for tr in tracks}
    if len(geodetic) > 1:
        raise ValidationError("tracks mix lon/lat and local coordinates")
    geodetic = geodetic.pop()
    owners = [tr for tr in tracks if tr.role == "ownship"]
    if len(owners) > 1:
        raise ValidationError(f"{len(owners)} tracks claim to be the ownship")
    source = tracks[0].source or "tracks"
    about: list[str] = []

    # ---- frame
    origin_lonlat = None
    if geodetic:
        if origin is not None:
            origin_lonlat = (float(origin[0]), float(origin[1]))
            origin_note = "as given"
        elif zones is not None:
            origin_lonlat = tuple(zones.origin_lonlat)
            origin_note = "the zones' origin"
        else:
            origin_lonlat = _bbox_centre_lonlat(tracks)
            origin_note = "the centre of the recorded positions"
        projection = LocalProjection(*origin_lonlat)
        frame = (
            f"Positions: lon/lat projected to local East-North metres (azimuthal equidistant, WGS84) about "
            f"origin_lonlat ({origin_lonlat[0]:.7f}, {origin_lonlat[1]:.7f}), {origin_note}."
        )
    else:
        projection = None
        frame = "Positions: the file's local Cartesian frame (x east, y north), converted to metres."
        if origin is not None:
            origin_lonlat = (float(origin[0]), float(origin[1]))
            frame += " origin_lonlat is as given: the file does not say where its frame is."
    if zones is not None and origin_lonlat is not None and tuple(zones.origin_lonlat) != tuple(origin_lonlat):
        raise ValidationError("zones and tracks use different origins; read the zones with the same origin")
    xy_of = {id(tr): tr.local_xy(projection) for tr in tracks}

    # ---- times
    t0 = min(float(tr.t[0]) for tr in tracks)
    t_end = max(float(tr.t[-1]) for tr in tracks)
    duration = t_end - t0
    intervals = np.concatenate([np.diff(tr.t) for tr in tracks if tr.t.size > 1] or [np.array([0.1])])
    dt = float(min(0.1, round(float(np.median(intervals)), 6)))

    used_ids: set = set()
    vehicles: list[dict] = []
    about.append(
        f"Recorded traffic from {source}" + (f" ({fmt_label})" if fmt_label else "")
        + f": {len(tracks)} aircraft, {_fmt_s(duration)} s recorded; t = 0 at the first recorded time"
        + (f" ({_fmt_s(t0)} s on the file's clock{_utc(t0)})." if t0 != 0 else ".")
    )
    about.append(frame)

    # ---- ownship
    intruders = [tr for tr in tracks if tr.role != "ownship"]
    if owners:
        own = owners[0]
        own_xy = xy_of[id(own)]
        if own.t.size < 2 or math.dist(own_xy[0], own_xy[-1]) <= 1e-3:
            raise ImportFormatError(source, f"ownship {own.id!r} has no recorded displacement to give a start and a goal")
        speed = own.mean_ground_speed(own_xy)
        speed_note = "mean recorded ground speed" if own.ground_speed is not None else "recorded path length / duration"
        if not (math.isfinite(speed) and speed > 0):
            raise ImportFormatError(source, f"ownship {own.id!r} has no positive recorded ground speed")
        own_id = _unique_id(own.id, used_ids)
        vehicles.append({
            "id": own_id,
            "start": np.round(own_xy[0], _ROUND_XY).tolist(),
            "goal": np.round(own_xy[-1], _ROUND_XY).tolist(),
            "speed": round(speed, 6),
            "guidance": "dgc",
            "sees": "all",
        })
        if own.alt is not None:
            vehicles[-1]["altitude_m"] = round(float(own.alt[0]), _ROUND_XY)
            if float(own.alt[-1]) != float(own.alt[0]):
                vehicles[-1]["goal_altitude_m"] = round(float(own.alt[-1]), _ROUND_XY)
        about.append(
            f"Ownship {own_id!r} (the file's ownship) flies DGC straight from where its recording starts to where "
            f"it ends at its {speed_note}, {speed:.2f} m/s, instead of its recorded path."
        )
        own_t = own.t
        own_alt = own.alt
    else:
        if not intruders:
            raise ValidationError("no tracks")
        ref = max(intruders, key=lambda tr: (tr.duration, tr.t.size))
        ref_xy = xy_of[id(ref)]
        if ref.t.size < 2:
            raise ImportFormatError(source, f"track {ref.id!r} has a single sample: no crossing ownship can be made")
        speed = ref.mean_ground_speed(ref_xy)
        speed_note = f"the mean ground speed of track {ref.id!r}"
        if not (math.isfinite(speed) and speed > 0.5):
            speed = 14.0
            speed_note = f"a default speed (track {ref.id!r} hardly moves)"
        t_mid = 0.5 * (float(ref.t[0]) + float(ref.t[-1]))
        p_mid = _interp_xy(np.array([t_mid]), ref.t, ref_xy)[0]
        heading = _heading_at(ref.t, ref_xy, t_mid)
        # 90 degrees clockwise of the track's direction: the intruder comes from the ownship's right.
        u = np.array([heading[1], -heading[0]])
        start = p_mid - u * speed * (t_mid - t0)
        goal = p_mid + u * speed * (float(ref.t[-1]) - t_mid)
        own_id = _unique_id("ownship", used_ids | {tr.id for tr in intruders})
        vehicles.append({
            "id": own_id,
            "start": np.round(start, _ROUND_XY).tolist(),
            "goal": np.round(goal, _ROUND_XY).tolist(),
            "speed": round(speed, 6),
            "guidance": "dgc",
            "sees": "all",
        })
        track_deg = math.degrees(math.atan2(heading[0], heading[1])) % 360.0
        about.append(
            f"No ownship in the file: a default ownship {own_id!r} (edit it for your mission) flies DGC in a straight "
            f"line at {speed_note}, {speed:.2f} m/s, on heading {(track_deg + 90.0) % 360.0:.1f} deg, 90 deg clockwise "
            f"of the track's heading {track_deg:.1f} deg at its mid time, so that both would reach the "
            f"track's mid-time position at t = {_fmt_s(t_mid - t0)} s (a collision course with the intruder on the "
            f"ownship's right); its flight lasts {_fmt_s(ref.duration)} s like the track's."
        )
        own_t = ref.t
        own_alt = None

    # ---- intruders
    dropped = []
    cpa_notes = []
    sigma_sources = []
    for tr in intruders:
        if tr.t.size < 2:
            dropped.append(tr.id)
            continue
        xy = xy_of[id(tr)]
        trajectory = {
            "t": np.round(tr.t - t0, _ROUND_T).tolist(),
            "xy": np.round(xy, _ROUND_XY).tolist(),
        }
        if tr.sigma_xy is not None:
            trajectory["sigma_xy"] = np.round(tr.sigma_xy, _ROUND_XY).tolist()
            sigma_sources.append(tr.id)
        if tr.alt is not None and np.all(np.isfinite(tr.alt)):
            trajectory["z"] = np.round(tr.alt, _ROUND_XY).tolist()
        vid = _unique_id(tr.id, used_ids)
        vehicles.append({"id": vid, "guidance": "scripted", "sees": "none", "trajectory": trajectory})
        if owners:
            cpa = _closest_approach(own_t, xy_of[id(owners[0])], own_alt, tr.t, xy, tr.alt)
            if cpa is not None:
                d, tc, dz = cpa
                cpa_notes.append(
                    f"{vid!r} {d:.0f} m at t = {_fmt_s(tc - t0)} s"
                    + (f" (vertical separation {dz:.0f} m = {dz / FT:.0f} ft)" if dz is not None else "")
                )
    n_intruders = len(vehicles) - 1
    about.append(
        (f"{n_intruders} intruders fly their recorded tracks" if n_intruders != 1 else "1 intruder flies its recorded track")
        + " as recorded (guidance 'scripted', sees 'none')."
    )
    if dropped:
        about.append(f"Left out (a single sample, no trajectory): {', '.join(map(repr, dropped))}.")
    if cpa_notes:
        about.append("Recorded closest horizontal approach to the ownship's recording: " + "; ".join(cpa_notes) + ".")
    about.append("Recorded altitudes are kept (trajectory z, the ownship's altitude_m); they are used when the "
                 "scenario is 3-D: set parameters.h0 (the vertical separation, m) to fly it in 3-D.")

    # ---- parameters
    time_limit = 10.0 * math.ceil(1.5 * max(duration, 1.0) / 10.0)
    own_speed = vehicles[0]["speed"]
    capture_radius = max(5.0, round(own_speed * dt, 3))
    parameters: dict = {}
    if separation is not None:
        parameters["separation"] = separation
    references = {tr.alt_reference for tr in tracks if tr.alt is not None}
    if len(references) > 1:
        raise ValidationError(f"tracks' altitudes have different references: {sorted(map(str, references))}")
    reference = references.pop() if references else None
    if reference is not None:
        parameters["altitude_reference"] = reference
    parameters.update({
        "nmac_radius": NMAC_RADIUS,
        "dt": dt,
        "recognition_range_intruder": float(recognition_range),
        "capture_radius": capture_radius,
        "time_limit": time_limit,
        "sensor": {"sigma": 0.0, "velocity_sigma": 0.0, "filter": "none"},
    })
    if separation == "well_clear":
        sep_note = "separation preset 'well_clear' (R0 = 2000 ft = 609.6 m, the DAA well-clear distance for manned aircraft)"
    elif separation is None:
        sep_note = "no separation preset (R0 default)"
    else:
        sep_note = f"separation preset {separation!r} (R0 = {_PRESETS[separation]:g} m)"
    about.append(
        f"Parameters for manned traffic: {sep_note}, NMAC radius 500 ft = 152.4 m, intruder recognition range "
        f"{recognition_range:g} m ({recognition_range / NMI:g} nmi), dt = {dt:g} s, time_limit = {time_limit:.0f} s "
        f"(1.5 x the recorded duration), capture radius {capture_radius:g} m (at least the ownship's step)."
    )
    sensor_note = "Sensor: sigma 0 and no filter, since the recorded positions are used as they are"
    if sigma_sources:
        sensor_note += (
            "; the file's per-sample position standard deviations are the intruders' sigma_xy "
            f"(for {', '.join(map(repr, sigma_sources))}), used in eq. (3)"
        )
    if owners and owners[0].sigma_xy is not None:
        sensor_note += (
            f"; the ownship's own recorded sigmas (mean {float(np.mean(owners[0].sigma_xy)):.1f} m) are not carried: "
            "the format has per-intruder sigma_xy only"
        )
    about.append(sensor_note + ".")
    seen = set()
    for tr in tracks:
        for note in tr.notes:
            if note not in seen:
                seen.add(note)
                about.append(note + ("" if note.endswith(".") else "."))

    scenario: dict = {
        "format": SCENARIO_FORMAT,
        "name": name or Path(source).stem or "encounter",
        "about": " ".join(about),
    }
    if origin_lonlat is not None:
        scenario["origin_lonlat"] = [origin_lonlat[0], origin_lonlat[1]]
    scenario["parameters"] = parameters
    if zones is not None:
        scenario["obstacles"] = [dict(o) for o in zones.obstacles]
        scenario["about"] += f" Obstacles: {len(zones.obstacles)} zones from {zones.source}."
    scenario["vehicles"] = vehicles
    return scenario
