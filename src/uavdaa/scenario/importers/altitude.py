"""ADS-B altitudes to a scenario's vertical reference: the ISA pressure altitude and the geoid.

ADS-B gives two altitudes per state:

- **barometric** (OpenSky ``baroaltitude``, the ``traffic`` library's ``altitude``): the *pressure
  altitude*, what an altimeter set to the standard 1013.25 hPa reads. It is the ISA (ICAO standard
  atmosphere, Doc 7488) geopotential height at which the standard atmosphere has the pressure measured
  on board. To the altitude above mean sea level (AMSL) it needs the altimeter setting QNH: an
  altimeter set to QNH reads ``H_p(p) - H_p(QNH)``, the pressure altitude less the pressure altitude of
  the setting (the definition of the altimeter setting, e.g. the US National Weather Service's
  ``A = (p^n + K H)^(1/n)``, solved for H). No temperature correction is made: like an altimeter, the
  result is exact in an ISA-temperature atmosphere;
- **geometric** (OpenSky ``geoaltitude``): the GNSS height, taken as the height above the WGS84
  ellipsoid (what ADS-B version 2 transmits, HAE). To AMSL it needs the geoid undulation N
  (AMSL = HAE - N). PROJ gives N from its EGM2008 (or EGM96) grid only when the grid file is installed
  (``projsync``; it is not part of pyproj's wheel and nothing is downloaded at run time); otherwise the
  user gives N in metres, one value for the file (N varies by under a metre over tens of kilometres
  in most places, by up to ~1 m/km in mountains).

QNH: given by the user (hPa), or estimated per aircraft from the states that have both altitudes:
with AMSL = HAE - N, QNH is the ISA pressure at the pressure altitude ``H_p - AMSL``, taken at the
median of ``H_p - AMSL`` over the aircraft's states. The estimate is the setting that makes the
altimeter read the GNSS altitude *where the aircraft flew*: it absorbs the non-standard temperature
(a few metres per 1000 ft per 10 degC), which a meteorological QNH does not, so it is the better one
for the flight recorded, and the user's QNH (a METAR) is the better one when the GNSS altitude is
missing or suspect.

Everything here is pure NumPy (apart from PROJ's grid look-up in `geoid_undulation`); heights in
metres, pressures in pascals unless the name says hPa.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from uavdaa.errors import ValidationError

__all__ = [
    "ALTITUDE_SOURCES", "ALTITUDE_REFERENCES", "AltitudeChoice", "isa_pressure", "isa_pressure_altitude",
    "pressure_altitude_to_amsl", "estimate_qnh", "geoid_undulation", "convert_altitudes",
]

P0 = 101325.0  # Pa, ISA sea-level pressure
G0 = 9.80665  # m/s^2
R_AIR = 287.05287  # J/(kg K), ICAO Doc 7488 (R* / M0)
# ISA layers up to 51 km: (base geopotential height m, base temperature K, lapse rate K/m)
_LAYERS = ((0.0, 288.15, -0.0065), (11000.0, 216.65, 0.0), (20000.0, 216.65, 0.001),
           (32000.0, 228.65, 0.0028), (47000.0, 270.65, 0.0))
QNH_RANGE_HPA = (870.0, 1085.0)  # the lowest and highest sea-level pressures recorded on Earth

ALTITUDE_SOURCES = ("baro", "geometric")
ALTITUDE_REFERENCES = ("AMSL", "WGS84")


def _layer_bases() -> np.ndarray:
    """The ISA pressure at each layer's base (Pa), integrated from sea level."""
    p = [P0]
    for (h0, t0, lapse), (h1, _, _) in zip(_LAYERS[:-1], _LAYERS[1:]):
        p.append(_in_layer(h1 - h0, p[-1], t0, lapse))
    return np.array(p)


def _in_layer(dh, p_base, t_base, lapse):
    if lapse == 0.0:
        return p_base * np.exp(-G0 * dh / (R_AIR * t_base))
    return p_base * (1.0 + lapse * dh / t_base) ** (-G0 / (R_AIR * lapse))


_P_BASES = _layer_bases()


def isa_pressure(h):
    """ISA pressure (Pa) at geopotential height ``h`` (m), from -1000 m to 51 km (arrays work).

    Below sea level the troposphere's law is continued."""
    h = np.asarray(h, dtype=float)
    out = np.empty_like(h)
    bases = np.array([b[0] for b in _LAYERS])
    k = np.clip(np.searchsorted(bases, h, side="right") - 1, 0, len(_LAYERS) - 1)
    for j, (hb, tb, lapse) in enumerate(_LAYERS):
        m = k == j
        if np.any(m):
            out[m] = _in_layer(h[m] - hb, _P_BASES[j], tb, lapse)
    return out if out.ndim else float(out)


def isa_pressure_altitude(p):
    """The geopotential height (m) at which the ISA has pressure ``p`` (Pa): the pressure altitude.

    The inverse of `isa_pressure` (arrays work)."""
    p = np.asarray(p, dtype=float)
    out = np.empty_like(p)
    k = np.clip(np.searchsorted(-_P_BASES, -p, side="right") - 1, 0, len(_LAYERS) - 1)
    for j, (hb, tb, lapse) in enumerate(_LAYERS):
        m = k == j
        if not np.any(m):
            continue
        ratio = p[m] / _P_BASES[j]
        if lapse == 0.0:
            out[m] = hb - R_AIR * tb / G0 * np.log(ratio)
        else:
            out[m] = hb + tb / lapse * (ratio ** (-R_AIR * lapse / G0) - 1.0)
    return out if out.ndim else float(out)


def pressure_altitude_to_amsl(h_pressure, qnh_hpa):
    """What an altimeter set to ``qnh_hpa`` reads (m) where the pressure altitude is ``h_pressure`` (m).

    ``H_p - H_p(QNH)``: the altitude above mean sea level in an atmosphere of ISA temperature."""
    return np.asarray(h_pressure, dtype=float) - isa_pressure_altitude(100.0 * np.asarray(qnh_hpa, dtype=float))


def estimate_qnh(h_pressure, h_amsl) -> tuple:
    """``(QNH hPa, spread m, states used)`` from pressure altitudes and AMSL altitudes of one aircraft.

    QNH is the ISA pressure at the median of ``h_pressure - h_amsl`` over the states where both are
    finite; the spread is the interquartile range of that difference. None for QNH without such a state.
    """
    d = np.asarray(h_pressure, dtype=float) - np.asarray(h_amsl, dtype=float)
    d = d[np.isfinite(d)]
    if d.size == 0:
        return None, None, 0
    q1, med, q3 = np.percentile(d, [25, 50, 75])
    return float(isa_pressure(med)) / 100.0, float(q3 - q1), int(d.size)


_GEOID_TARGETS = (("EPSG:4326+3855", "EGM2008"), ("EPSG:4326+5773", "EGM96"))
_geoid_cache: dict = {}


def _geoid_transformer():
    """(transformer WGS84 3-D -> WGS84 + geoid height, model name), or (None, None) without a grid."""
    if "t" not in _geoid_cache:
        found = (None, None)
        try:
            import warnings

            from pyproj.transformer import TransformerGroup

            for target, label in _GEOID_TARGETS:
                with warnings.catch_warnings():
                    warnings.simplefilter("ignore")
                    group = TransformerGroup("EPSG:4979", target, always_xy=True)
                if group.best_available and group.transformers:
                    found = (group.transformers[0], label)
                    break
        except Exception:  # pyproj missing or its database unreadable: no grid
            found = (None, None)
        _geoid_cache["t"] = found
    return _geoid_cache["t"]


def geoid_undulation(lon, lat):
    """``(N in m per point, model name)`` from PROJ's geoid grid, or ``(None, None)`` when no grid is
    installed (PROJ then offers only a 'ballpark' N = 0, which is not used)."""
    transformer, label = _geoid_transformer()
    if transformer is None:
        return None, None
    lon = np.asarray(lon, dtype=float)
    lat = np.asarray(lat, dtype=float)
    _, _, h_orth = transformer.transform(lon, lat, np.zeros_like(lon), errcheck=True)
    return -np.asarray(h_orth, dtype=float), label


@dataclass(frozen=True)
class AltitudeChoice:
    """Which ADS-B altitude to keep and the reference to convert it to (``uavdaa import --altitude``).

    Attributes
    ----------
    source : str
        ``"baro"`` (pressure altitude) or ``"geometric"`` (GNSS height above the WGS84 ellipsoid).
    reference : str or None
        ``"AMSL"`` or ``"WGS84"``; None keeps the source's own (pressure altitude unconverted, or
        WGS84 for geometric).
    qnh : float, "estimate" or None
        Altimeter setting (hPa) for pressure altitude to AMSL/WGS84, or ``"estimate"`` per aircraft
        from the geometric altitude.
    geoid_undulation : float or None
        N (m, geoid above the ellipsoid) for the whole file, when PROJ has no geoid grid (it is used
        instead of the grid when given).
    """

    source: str = "baro"
    reference: str | None = None
    qnh: float | str | None = None
    geoid_undulation: float | None = None

    def __post_init__(self):
        if self.source not in ALTITUDE_SOURCES:
            raise ValidationError(f"altitude source {self.source!r}: expected one of {', '.join(ALTITUDE_SOURCES)}")
        if self.reference is not None:
            ref = str(self.reference).upper()
            if ref == "AGL":
                raise ValidationError("altitude reference AGL needs terrain heights, which uavdaa does not have; "
                                      "use AMSL or WGS84")
            if ref not in ALTITUDE_REFERENCES:
                raise ValidationError(f"altitude reference {self.reference!r}: expected one of "
                                      f"{', '.join(ALTITUDE_REFERENCES)}")
            object.__setattr__(self, "reference", ref)
        if self.qnh is not None and self.qnh != "estimate":
            q = float(self.qnh)
            if not (QNH_RANGE_HPA[0] <= q <= QNH_RANGE_HPA[1]):
                raise ValidationError(f"QNH {q:g} hPa is outside {QNH_RANGE_HPA[0]:g}-{QNH_RANGE_HPA[1]:g} hPa")
            object.__setattr__(self, "qnh", q)
        if self.geoid_undulation is not None:
            n = float(self.geoid_undulation)
            if not (math.isfinite(n) and -110.0 <= n <= 90.0):
                raise ValidationError(f"geoid undulation {n:g} m is outside -110 to 90 m (Earth's geoid)")
            object.__setattr__(self, "geoid_undulation", n)
        if self.source == "baro" and self.reference is not None and self.qnh is None:
            raise ValidationError(f"barometric altitude to {self.reference} needs the altimeter setting: "
                                  "give a QNH in hPa or 'estimate'")
        if self.qnh is not None and (self.source != "baro" or self.reference is None):
            raise ValidationError("a QNH applies only to barometric altitude converted to AMSL or WGS84")
        if self.geoid_undulation is not None and not self.needs_geoid:
            raise ValidationError("a geoid undulation is used only to convert between geometric (WGS84) heights and "
                                  "AMSL (geometric to AMSL, barometric to WGS84, or QNH 'estimate')")

    @property
    def scenario_reference(self) -> str | None:
        """The scenario's ``parameters.altitude_reference`` for altitudes of this choice."""
        if self.reference is not None:
            return self.reference
        return "WGS84" if self.source == "geometric" else None

    @property
    def needs_geoid(self) -> bool:
        return (self.source == "geometric" and self.reference == "AMSL") or (
            self.source == "baro" and self.reference is not None and (self.reference == "WGS84" or self.qnh == "estimate"))


def _undulation(choice: AltitudeChoice, lon, lat, who: str):
    """(N per sample, how it was found) for one aircraft."""
    if choice.geoid_undulation is not None:
        return np.full(np.shape(lon), choice.geoid_undulation), f"N = {choice.geoid_undulation:g} m as given"
    n, label = geoid_undulation(lon, lat)
    if n is None:
        raise ValidationError(
            f"{who}: converting needs the geoid undulation, and PROJ has no geoid grid installed "
            "(EGM2008/EGM96; uavdaa downloads nothing): give it in metres (--geoid-undulation M)")
    return n, f"N from PROJ's {label} grid ({float(np.min(n)):.2f}-{float(np.max(n)):.2f} m)"


def convert_altitudes(choice: AltitudeChoice, baro, geo, lon, lat, *, who: str) -> tuple:
    """One aircraft's altitudes (m) in the chosen reference, and a note of what was done.

    Parameters
    ----------
    choice : AltitudeChoice
    baro, geo : ndarray
        Pressure altitude and geometric (WGS84 ellipsoid) height per state (m), NaN where missing.
    lon, lat : ndarray
        Position per state (deg).
    who : str
        The aircraft, for messages.

    Returns
    -------
    (ndarray, str)
        Altitude per state (NaN where the source is missing) and a one-sentence note.

    Raises
    ------
    ValidationError
        No state of the aircraft has the chosen altitude; no geoid undulation to be had; QNH
        ``estimate`` without a state having both altitudes.
    """
    baro = np.asarray(baro, dtype=float)
    geo = np.asarray(geo, dtype=float)
    src = baro if choice.source == "baro" else geo
    if not np.any(np.isfinite(src)):
        raise ValidationError(f"{who}: no {'barometric' if choice.source == 'baro' else 'geometric'} altitude in any state")
    if choice.source == "geometric":
        if choice.reference == "AMSL":
            n, how = _undulation(choice, lon, lat, who)
            return geo - n, f"{who}: geometric altitude (WGS84 ellipsoid height) to AMSL with {how}"
        return geo.copy(), f"{who}: geometric altitude as recorded (height above the WGS84 ellipsoid)"
    if choice.reference is None:
        return baro.copy(), f"{who}: barometric (pressure) altitude as recorded, not converted (QNE, 1013.25 hPa)"
    n, how = (None, "")
    if choice.needs_geoid:
        n, how = _undulation(choice, lon, lat, who)
    if choice.qnh == "estimate":
        qnh, spread, used = estimate_qnh(baro, geo - n)
        if qnh is None:
            raise ValidationError(f"{who}: QNH 'estimate' needs states with both barometric and geometric altitude")
        if not (QNH_RANGE_HPA[0] <= qnh <= QNH_RANGE_HPA[1]):
            raise ValidationError(f"{who}: the estimated QNH {qnh:.1f} hPa is not a sea-level pressure "
                                  "(are both altitudes in the same unit?)")
        qnh_note = (f"QNH {qnh:.1f} hPa estimated from {used} states with both altitudes (median of pressure "
                    f"altitude - geometric AMSL; interquartile range {spread:.1f} m; {how})")
    else:
        qnh = choice.qnh
        qnh_note = f"QNH {qnh:g} hPa as given"
    amsl = pressure_altitude_to_amsl(baro, qnh)
    if choice.reference == "AMSL":
        return amsl, f"{who}: barometric (pressure) altitude to AMSL by the ISA with {qnh_note}"
    extra = "" if choice.qnh == "estimate" else f"; {how}"
    return amsl + n, f"{who}: barometric (pressure) altitude to WGS84 ellipsoid height by the ISA with {qnh_note}{extra}"
