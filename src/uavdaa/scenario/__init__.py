"""Scenarios: the ``uavdaa-scenario/1`` format, validation, built-ins and importers."""
from uavdaa.scenario.builtin import builtin_names, ring
from uavdaa.scenario.io import apply_overrides, load_scenario, write_scenario
from uavdaa.scenario.model import (
    SEPARATION_PRESETS,
    Obstacle,
    Parameters,
    Scenario,
    ScenarioError,
    SensorParams,
    Trajectory,
    Vehicle,
    scenario_from_dict,
)

__all__ = [
    "SEPARATION_PRESETS",
    "Obstacle",
    "Parameters",
    "Scenario",
    "ScenarioError",
    "SensorParams",
    "Trajectory",
    "Vehicle",
    "apply_overrides",
    "builtin_names",
    "load_scenario",
    "ring",
    "scenario_from_dict",
    "write_scenario",
]
