"""Unit names of encounter files and their factors to SI.

The table holds every unit name the DAIDALUS readers know (``gov.nasa.larcfm.Util.Units``: the names a
DAIDALUS ``.daa``/``.xyz`` units row may carry, e.g. ``[deg] [nmi] [knot] [fpm] [nmi/s] [none]``), plus
``ftps`` (feet per second, as spelt by the MIT Lincoln Laboratory encounter files) and ``kt``. A name is
looked up exactly, then case-insensitively when that is unambiguous. An unknown name is an error for the
caller to report: units are read from the file, never guessed.
"""

from __future__ import annotations

import math

__all__ = ["LENGTH", "ANGLE", "SPEED", "TIME", "DIMENSIONLESS", "UNSPECIFIED", "OTHER", "lookup_unit", "clean_unit"]

LENGTH = "length"
ANGLE = "angle"
SPEED = "speed"
TIME = "time"
DIMENSIONLESS = "dimensionless"
UNSPECIFIED = "unspecified"
OTHER = "other"  # a known unit of a quantity the importers never convert (pressure, mass, ...)

_FT = 0.3048
_NM = 1852.0
_MI = 5280.0 * _FT
_HOUR = 3600.0

_TABLE: dict[str, tuple[str, float]] = {}


def _add(dimension: str, factor: float, *names: str) -> None:
    for name in names:
        _TABLE[name] = (dimension, factor)


_add(LENGTH, 1.0, "m", "metre", "meter")
_add(LENGTH, 1e-3, "mm")
_add(LENGTH, 1e3, "km", "kilometer", "kilometre")
_add(LENGTH, _FT, "ft", "foot", "feet")
_add(LENGTH, _FT / 12.0, "in", "inch")
_add(LENGTH, 3.0 * _FT, "yard")
_add(LENGTH, _NM, "NM", "nm", "nmi", "nautical_mile")
_add(LENGTH, _MI, "mi", "mile")
_add(ANGLE, 1.0, "rad", "radian")
_add(ANGLE, math.pi / 180.0, "deg", "degree", "\u00b0")
_add(TIME, 1.0, "s", "second")
_add(TIME, 1e-3, "ms")
_add(TIME, 1e-9, "ns")
_add(TIME, 60.0, "min", "minute")
_add(TIME, _HOUR, "h", "hour", "hr")
_add(TIME, 24.0 * _HOUR, "d", "day")
_add(SPEED, 1.0, "m/s", "meter_per_second", "metre_per_second")
_add(SPEED, 1000.0 / _HOUR, "km/h", "kph", "kilometer_per_hour", "kilometre_per_hour")
_add(SPEED, _FT, "ft/s", "fps", "foot_per_second", "feet_per_second", "feet/second", "ftps")
_add(SPEED, _NM / _HOUR, "knot", "kn", "kts", "kt")
_add(SPEED, _MI / _HOUR, "mph")
_add(SPEED, _FT / 60.0, "ft/min", "fpm", "foot_per_minute", "feet_per_minute")
_add(SPEED, _NM, "NM/s", "nmi/s", "nautical_mile_per_second")
_add(DIMENSIONLESS, 1.0, "unitless", "none")
_add(UNSPECIFIED, 1.0, "unspecified", "internal")
# Known to DAIDALUS, accepted in extra columns, never converted here.
_add(
    OTHER, 1.0,
    "Hz", "hertz", "rad/s", "deg/s", "hertzAngular", "degree/s", "rad/s^2", "deg/s^2", "radian/s^2",
    "degree/s^2", "kg", "slug", "lbm", "kilogram", "pound_mass", "K", "degreeK", "degreeC", "degreeF",
    "\u00b0C", "\u00b0F", "\u00b0R", "degreeR", "Rankine", "m/s^2", "ft/s^2", "G", "m^2", "ft^2", "in^2",
    "meter2", "metre2", "foot2", "inch2", "m^3", "ft^3", "in^3", "L", "gal", "meter3", "metre3", "foot3",
    "gallon", "liter", "litre", "inch3", "N", "lbf", "newton", "pound_force", "J", "joule", "ft-lbf", "N-m",
    "lbf-ft", "kg-m^2", "slug-ft^2", "A", "ampere", "W", "watt", "kW", "kilowatt", "kWh", "kilowatt-hour",
    "V", "volt", "C", "coulomb", "ohm", "F", "farad", "Pa", "psi", "psf", "atm", "mmHg", "inHg", "bar",
    "mbar", "pascal", "kg/m^3", "slug/ft^3", "kg/m^3-s", "slug/ft^3-s",
)


def _build_folded() -> dict[str, tuple[str, float]]:
    folded: dict[str, tuple[str, float]] = {}
    clashes: set[str] = set()
    for name, value in _TABLE.items():
        key = name.casefold()
        if key in folded and folded[key] != value:
            clashes.add(key)
        folded.setdefault(key, value)
    for key in clashes:
        del folded[key]
    return folded


_FOLDED = _build_folded()


def clean_unit(token: str) -> str:
    """``" [ nmi ] "`` -> ``"nmi"``; a lone ``-`` means unitless (DAIDALUS convention)."""
    text = token.strip()
    if text.startswith("["):
        text = text[1:]
    if text.endswith("]"):
        text = text[:-1]
    text = text.strip()
    return "unitless" if text == "-" else text


def lookup_unit(name: str) -> tuple[str, float] | None:
    """``(dimension, factor to SI)`` for a cleaned unit name, or None when it is unknown.

    Examples
    --------
    >>> lookup_unit("knot")
    ('speed', 0.5144444444444445)
    >>> lookup_unit("furlong") is None
    True
    """
    if name in _TABLE:
        return _TABLE[name]
    return _FOLDED.get(name.casefold())
