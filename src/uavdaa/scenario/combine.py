"""Adding real zones and recorded traffic to a scenario (``uavdaa run --zones / --traffic``)."""
from __future__ import annotations

from uavdaa.scenario.model import Scenario, ScenarioError, scenario_from_dict


def _origin(sc: Scenario, what: str, path) -> tuple:
    if sc.origin_lonlat is None:
        raise ScenarioError(f"{path}: cannot place {what} in scenario '{sc.name}': it has no origin_lonlat")
    return sc.origin_lonlat


def add_zones(sc: Scenario, path) -> Scenario:
    """The scenario with the zones of a GeoJSON / ED-269 / ED-318 file added as obstacles.

    The zones are projected about the scenario's origin. When the scenario gives a flight altitude
    (parameters.altitude), only the zones whose vertical limits contain it are kept.
    """
    from uavdaa.scenario.importers import import_file, zones_at_altitude

    d = sc.to_dict()
    imported = import_file(path, origin=_origin(sc, "zones", path))
    zones = imported.get("obstacles", [])
    if not zones:
        raise ScenarioError(f"{path}: holds no zones")
    if sc.parameters.altitude is not None:
        zones = zones_at_altitude(zones, sc.parameters.altitude)
    names = {o["name"] for o in d.get("obstacles", [])}
    for z in zones:
        base, k = z["name"], 2
        while z["name"] in names:
            z["name"] = f"{base} ({k})"
            k += 1
        names.add(z["name"])
    d["obstacles"] = list(d.get("obstacles", [])) + zones
    return scenario_from_dict(d, where=f"{sc.name} + {path}")


def add_traffic(sc: Scenario, path) -> Scenario:
    """The scenario with the recorded intruders of an encounter or track file added as scripted vehicles.

    The file's recorded ownship, if it has one, is dropped: the scenario's own ownship flies instead.
    """
    from uavdaa.scenario.importers import import_file

    d = sc.to_dict()
    imported = import_file(path, origin=_origin(sc, "traffic", path))
    tracks = [v for v in imported.get("vehicles", []) if v.get("guidance") == "scripted"]
    if not tracks:
        raise ScenarioError(f"{path}: holds no recorded traffic")
    ids = {v["id"] for v in d["vehicles"]}
    for v in tracks:
        base, k = v["id"], 2
        while v["id"] in ids:
            v["id"] = f"{base}-{k}"
            k += 1
        ids.add(v["id"])
    d["vehicles"] = list(d["vehicles"]) + tracks
    return scenario_from_dict(d, where=f"{sc.name} + {path}")


def fleet_overrides(d: dict, law: str) -> list:
    """``--set``-style overrides that make every guided vehicle of scenario dict ``d`` fly ``law``
    (``uavdaa run --fleet LAW``); a law that shares intent (class attribute ``shares_intent``)
    also makes them ``cooperative``. Recorded tracks ('scripted') are left as they are."""
    from uavdaa.guidance.registry import SCRIPTED, law_class

    coop = bool(getattr(law_class(law), "shares_intent", False))
    out = []
    for i, v in enumerate(d.get("vehicles", [])):
        if v.get("guidance") == SCRIPTED:
            continue
        out.append((["vehicles", str(i), "guidance"], law))
        if coop:
            out.append((["vehicles", str(i), "cooperative"], True))
    return out
