"""What both engines set up the same way: zones in force, initial states, the step count, the laws.

`uavdaa.sim.engine` (the readable step loop) and `uavdaa.sim.fleet` (the compiled stepper) both
start from `setup`, so a scenario feature decided here holds on both paths.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from uavdaa.guidance.base import PolygonSet
from uavdaa.guidance.registry import SCRIPTED, law_name, make_law

# laws that draw random numbers get their own stream, spawned from the run's seed and the vehicle's
# index with this key, apart from the sensor noise of the same seed
LAW_STREAM_KEY = 0x50534F


def as_scenario(scenario):
    """The `Scenario` itself, or one validated from a dict in the file format; a name or path is an error
    (loading files belongs at the edges: `uavdaa.load_scenario`)."""
    from uavdaa.scenario.model import Scenario, scenario_from_dict

    if isinstance(scenario, Scenario):
        return scenario
    if isinstance(scenario, dict):
        return scenario_from_dict(scenario)
    raise TypeError(f"scenario: expected a uavdaa Scenario or a scenario dict, got {type(scenario).__name__} "
                    f"(load a name or file with uavdaa.load_scenario({scenario!r}))")


def steps_max(parameters) -> int:
    """Number of steps within the time limit."""
    return int(math.ceil(parameters.time_limit / parameters.dt - 1e-9))


def zones_in_force(scenario) -> list:
    """The obstacles a 2-D run flies among: all, or those whose vertical limits hold ``parameters.altitude``.

    A 3-D run (``parameters.h0`` set) takes all of them and chooses per step by altitude
    (`zones_in_band`)."""
    if scenario.parameters.h0 is not None:
        return list(scenario.obstacles)
    alt = scenario.parameters.altitude
    return [o for o in scenario.obstacles if alt is None or (
        (o.lower_limit_m is None or o.lower_limit_m <= alt) and (o.upper_limit_m is None or alt <= o.upper_limit_m))]


def zones_in_band(obstacles, z, h0, reference=None) -> np.ndarray:
    """Which zones block a vehicle at altitude ``z`` (m): those whose vertical limits meet its band.

    A zone blocks while the band [z - h0, z + h0] overlaps its [lower_limit_m, upper_limit_m]
    (a missing limit is open; limits inclusive), so a vehicle may overfly a low zone by more than h0
    and pass under a high one. A zone whose ``vertical_reference`` is given and differs from
    ``reference`` (the scenario's ``parameters.altitude_reference``, when set) blocks at every altitude:
    AGL, AMSL and WGS84 are not converted into each other (terrain and geoid are unknown), so the
    cautious reading holds.

    Returns
    -------
    ndarray of bool
        One flag per zone.
    """
    out = np.ones(len(obstacles), dtype=bool)
    for j, o in enumerate(obstacles):
        if reference is not None and o.vertical_reference is not None \
                and o.vertical_reference.upper() != reference.upper():
            continue
        lo = -np.inf if o.lower_limit_m is None else o.lower_limit_m
        hi = np.inf if o.upper_limit_m is None else o.upper_limit_m
        out[j] = (z - h0 <= hi) and (z + h0 >= lo)
    return out


def polygon_set(scenario) -> PolygonSet:
    """The zones in force, packed for the kernels, with the scenario's recognition factor."""
    obs = zones_in_force(scenario)
    return PolygonSet([o.vertices for o in obs], [o.name for o in obs],
                      recognition_factor=scenario.parameters.recognition_range_obstacle_factor)


def initial_headings(scenario) -> np.ndarray:
    """Each vehicle's heading at t = 0: its own, else towards its goal (rad)."""
    return np.array([v.heading if v.heading is not None else math.atan2(*(v.goal - v.start)[::-1])
                     for v in scenario.vehicles], dtype=float)


def law_rng(seed: int, index: int) -> np.random.Generator:
    """The generator handed to vehicle ``index``'s law at `reset`."""
    return np.random.default_rng(np.random.SeedSequence(entropy=int(seed), spawn_key=(LAW_STREAM_KEY, int(index))))


def vehicle_parameters(scenario, index: int):
    """The parameters vehicle ``index``'s law is configured from: the scenario's, with a JSBSim vehicle's
    ``turn_rate_limit`` g tan(bank limit) / V when the scenario gives none and the law is to know it."""
    p = scenario.parameters
    v = scenario.vehicles[index]
    d = v.dynamics
    if d is None or p.turn_rate_limit is not None or not d.law_knows_limit:
        return p
    return replace(p, turn_rate_limit=d.turn_rate_limit(v.speed))


@dataclass(frozen=True)
class Laws:
    """The law of every vehicle: ``names[i]`` ('scripted' for a recorded track) and ``objects[i]`` (None then)."""

    names: tuple
    objects: tuple


def resolve_laws(scenario, *, method=None, laws=None, law_overrides=None, fleet_law_overrides=None) -> Laws:
    """The law each vehicle flies.

    Parameters
    ----------
    method : str or law, optional
        The ownship's law (vehicle 0), by name or as an object, overriding the scenario's.
    laws : mapping, optional
        ``{vehicle index or id: name or law}`` for any vehicle.
    law_overrides : dict, optional
        Keyword overrides of the ownship's law.
    fleet_law_overrides : dict, optional
        ``{law name: {keyword: value}}`` for every vehicle flying that law by name.
    """
    vs = scenario.vehicles
    chosen = [v.guidance for v in vs]
    if method is not None:
        chosen[0] = method
    ids = {v.id: i for i, v in enumerate(vs)}
    for key, law in (laws or {}).items():
        if isinstance(key, str):
            if key not in ids:
                raise ValueError(f"laws: no vehicle with id {key!r} (vehicles: {', '.join(ids)})")
            i = ids[key]
        else:
            i = int(key)
            if not 0 <= i < len(vs):
                raise ValueError(f"laws: vehicle index {i} out of range (0..{len(vs) - 1})")
        if vs[i].guidance == SCRIPTED:
            raise ValueError(f"laws: vehicles[{i}] ('{vs[i].id}') flies a recorded trajectory and takes no law")
        chosen[i] = law
    names, objects, cache = [], [], {}
    fleet_ov = fleet_law_overrides or {}
    for i, g in enumerate(chosen):
        if isinstance(g, str) and g == SCRIPTED:
            names.append(SCRIPTED)
            objects.append(None)
            continue
        name = law_name(g)
        kw = dict(fleet_ov.get(name, {})) if isinstance(g, str) else {}
        if i == 0 and law_overrides:
            kw.update(law_overrides)
        params = vehicle_parameters(scenario, i)
        if isinstance(g, str):
            key = (g, tuple(sorted(kw.items(), key=lambda t: t[0])), params.turn_rate_limit)
            try:
                hash(key)
            except TypeError:
                key = None
            if key is None or key not in cache:
                law = make_law(g, params, **kw)
                if key is not None:
                    cache[key] = law
            else:
                law = cache[key]
        else:
            law = make_law(g, params, **kw)
        for member in ("command", "reset"):
            if not callable(getattr(law, member, None)):
                raise TypeError(f"vehicles[{i}] ('{vs[i].id}'): law {name!r} has no {member}() method (a law implements "
                                f"uavdaa.GuidanceLaw; subclass uavdaa.LawBase, and check it with uavdaa.check_law)")
        names.append(name)
        objects.append(law)
    return Laws(tuple(names), tuple(objects))
