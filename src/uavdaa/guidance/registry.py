"""Guidance laws by name: the built-in ones and those other packages register.

The one list of law names. A package adds its own law under the entry-point group
``uavdaa.guidance``; in its ``pyproject.toml``::

    [project.entry-points."uavdaa.guidance"]
    mylaw = "mypackage.law:MyLaw"

after which ``uavdaa run paper --method mylaw``, ``montecarlo --methods dgc,mylaw`` and a scenario's
``"guidance": "mylaw"`` find it. A registered class should satisfy `uavdaa.check_law`; it is built
with ``cls.from_parameters(scenario_parameters, **overrides)`` when it has that class method
(every `LawBase` law has), else ``cls(**overrides)``.
"""
from __future__ import annotations

import importlib

from uavdaa.errors import ValidationError

ENTRY_POINT_GROUP = "uavdaa.guidance"

# name -> (module, class); modules are imported on first use
BUILTIN_LAWS = {
    "dgc": ("uavdaa.guidance.dgc", "DGC"),
    "dgc-coop": ("uavdaa.guidance.dgc_coop", "DGCCoop"),
    "straight": ("uavdaa.guidance.straight", "Straight"),
    "apf": ("uavdaa.guidance.apf", "APF"),
    "pso": ("uavdaa.guidance.pso", "PSO"),
    "vo": ("uavdaa.guidance.vo", "VelocityObstacle"),
    "mvp": ("uavdaa.guidance.mvp", "MVP"),
    "orca": ("uavdaa.guidance.orca", "ORCA"),
}
# the vehicle that flies a recorded track; not a law
SCRIPTED = "scripted"


class UnknownLawError(ValidationError):
    """A law name that is neither built in nor registered (or whose registration fails to load)."""


def _entry_points() -> dict:
    from importlib.metadata import entry_points

    return {ep.name: ep for ep in entry_points(group=ENTRY_POINT_GROUP)}


def law_names() -> list:
    """Every law name: the built-in ones, then the registered ones (sorted)."""
    extra = sorted(n for n in _entry_points() if n not in BUILTIN_LAWS)
    return list(BUILTIN_LAWS) + extra


def is_law_name(name) -> bool:
    return isinstance(name, str) and (name in BUILTIN_LAWS or name in _entry_points())


def law_class(name: str):
    """The class of law ``name``; ``UnknownLawError`` (a ValueError) names what is known."""
    if name in BUILTIN_LAWS:
        mod, cls = BUILTIN_LAWS[name]
        return getattr(importlib.import_module(mod), cls)
    eps = _entry_points()
    if name not in eps:
        raise UnknownLawError(f"method: unknown guidance law {name!r} (known: {', '.join(law_names())}; "
                              f"packages add laws under the entry-point group '{ENTRY_POINT_GROUP}')")
    try:
        return eps[name].load()
    except Exception as e:  # noqa: BLE001 - a broken plug-in is reported by name, not as a crash
        raise UnknownLawError(f"method: guidance law {name!r} is registered by {eps[name].value!r} but does not "
                              f"load: {type(e).__name__}: {e}") from None


def available_laws() -> list:
    """The names of the laws that load in this environment."""
    out = []
    for name in law_names():
        try:
            law_class(name)
            out.append(name)
        except UnknownLawError:
            pass
    return out


def make_law(name_or_law, parameters, **overrides):
    """A law instance: ``name_or_law`` as a name configured from the scenario's parameters (and
    keyword overrides), or a law object as it is (overrides are then an error)."""
    if not isinstance(name_or_law, str):
        if overrides:
            law = name_or_law
            if hasattr(law, "replace"):
                return law.replace(**overrides)
            raise TypeError(f"law {getattr(law, 'name', law)!r}: overrides {sorted(overrides)} given for a law object "
                            f"that has no replace()")
        return name_or_law
    cls = law_class(name_or_law)
    if hasattr(cls, "from_parameters"):
        return cls.from_parameters(parameters, **overrides)
    return cls(**overrides)


def law_name(name_or_law) -> str:
    """The name of a law given by name or as an object."""
    if isinstance(name_or_law, str):
        return name_or_law
    name = getattr(name_or_law, "name", None)
    if not isinstance(name, str) or not name:
        raise TypeError(f"law {name_or_law!r}: has no 'name' (a law needs a non-empty string attribute 'name')")
    return name
