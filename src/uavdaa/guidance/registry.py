"""Guidance laws by name, configured from a scenario's parameters."""
from __future__ import annotations

import importlib

# name -> (module, class); modules are imported on first use
LAWS = {
    "dgc": ("uavdaa.guidance.dgc", "DGC"),
    "straight": ("uavdaa.guidance.straight", "Straight"),
    "apf": ("uavdaa.guidance.apf", "APF"),
    "pso": ("uavdaa.guidance.pso", "PSO"),
    "vo": ("uavdaa.guidance.vo", "VelocityObstacle"),
    "mvp": ("uavdaa.guidance.mvp", "MVP"),
}


def law_class(name: str):
    if name not in LAWS:
        raise ValueError(f"method: unknown guidance law {name!r} (known: {', '.join(LAWS)})")
    mod, cls = LAWS[name]
    try:
        return getattr(importlib.import_module(mod), cls)
    except (ImportError, AttributeError):
        raise ValueError(f"method: guidance law {name!r} is not available in this version") from None


def available_laws():
    out = []
    for name in LAWS:
        try:
            law_class(name)
            out.append(name)
        except ValueError:
            pass
    return out


def make_law(name: str, parameters, **overrides):
    """A law instance for ``name`` with the scenario's parameters (and keyword overrides)."""
    cls = law_class(name)
    if hasattr(cls, "from_parameters"):
        law = cls.from_parameters(parameters, **overrides) if overrides else cls.from_parameters(parameters)
        return law
    return cls(**overrides)
