"""Loading scenarios from built-in names, files (JSON or YAML) and dicts, with overrides."""
from __future__ import annotations

import copy
import json
from pathlib import Path

from uavdaa.scenario.builtin import builtin_dict
from uavdaa.scenario.combine import add_traffic, add_zones
from uavdaa.scenario.model import Scenario, ScenarioError, scenario_from_dict


def parse_override(text: str):
    """``key.path=value`` -> (["key", "path"], value); the value is read as JSON, else kept as text."""
    if "=" not in text:
        raise ScenarioError(f"--set {text!r}: expected key=value, e.g. parameters.sensor.sigma=20")
    key, raw = text.split("=", 1)
    key = key.strip()
    if not key:
        raise ScenarioError(f"--set {text!r}: empty key")
    try:
        value = json.loads(raw)
    except json.JSONDecodeError:
        value = raw
    return key.split("."), value


def apply_overrides(d: dict, overrides) -> dict:
    """Apply ``key.path=value`` overrides to a scenario dict (a copy); list items by index."""
    d = copy.deepcopy(d)
    for text in overrides:
        path, value = parse_override(text) if isinstance(text, str) else text
        node = d
        for i, part in enumerate(path[:-1]):
            where = ".".join(path[: i + 1])
            if isinstance(node, list):
                try:
                    node = node[int(part)]
                except (ValueError, IndexError):
                    raise ScenarioError(f"--set {'.'.join(path)}: no item {part!r} at {where}") from None
            elif isinstance(node, dict):
                if part not in node:
                    node[part] = {}
                node = node[part]
            else:
                raise ScenarioError(f"--set {'.'.join(path)}: {where} is not an object")
        last = path[-1]
        if isinstance(node, list):
            try:
                node[int(last)] = value
            except (ValueError, IndexError):
                raise ScenarioError(f"--set {'.'.join(path)}: no item {last!r}") from None
        elif isinstance(node, dict):
            node[last] = value
        else:
            raise ScenarioError(f"--set {'.'.join(path)}: parent is not an object")
    return d


STDIN = "-"


def read_scenario_file(path) -> dict:
    """Read a scenario file (JSON, or YAML through the safe loader) into a dict.

    ``"-"`` reads standard input: JSON, else YAML (``uavdaa import f.daa | uavdaa run -``).
    """
    if str(path) == STDIN:
        import sys

        text = sys.stdin.read()
        if not text.strip():
            raise ScenarioError("stdin: empty (expected a scenario in JSON or YAML)")
        return _parse_scenario_text(text, "stdin", yaml_first=not text.lstrip().startswith(("{", "[")))
    p = Path(path)
    try:
        text = p.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise ScenarioError(f"{path}: no such file or built-in scenario") from None
    except IsADirectoryError:
        raise ScenarioError(f"{path}: is a folder, not a scenario file") from None
    except (OSError, UnicodeDecodeError) as e:
        raise ScenarioError(f"{path}: cannot read: {e}") from None
    return _parse_scenario_text(text, path, yaml_first=p.suffix.lower() in (".yaml", ".yml"))


def _parse_scenario_text(text: str, path, *, yaml_first: bool):
    if yaml_first:
        import yaml

        try:
            return yaml.safe_load(text)
        except yaml.YAMLError as e:
            mark = getattr(e, "problem_mark", None)
            where = f" line {mark.line + 1}" if mark is not None else ""
            raise ScenarioError(f"{path}{where}: invalid YAML: {getattr(e, 'problem', e)}") from None
    try:
        return json.loads(text)
    except json.JSONDecodeError as e:
        raise ScenarioError(f"{path} line {e.lineno}: invalid JSON: {e.msg}") from None


def scenario_source_dict(spec) -> tuple[dict, str]:
    """The raw dict of a scenario spec (built-in name, path or dict) and a label for messages."""
    if isinstance(spec, Scenario):
        return spec.to_dict(), spec.name
    if isinstance(spec, dict):
        return copy.deepcopy(spec), spec.get("name", "scenario") if isinstance(spec.get("name"), str) else "scenario"
    text = str(spec)
    d = builtin_dict(text)
    if d is not None:
        return d, text
    return read_scenario_file(text), text


REFERENCE_KEYS = ("zones_files", "traffic_files")


def _referenced_files(d: dict, base: Path, label: str):
    """Pop ``zones_files`` / ``traffic_files`` from a scenario dict and resolve them against ``base``.

    A referenced path may not leave the scenario's folder (no ``..`` out of it, no absolute path
    elsewhere): a scenario file cannot make the tool read arbitrary files. Paths given on the
    command line (``--zones``, ``--traffic``) have no such limit.
    """
    out = {}
    root = base.resolve()
    for key in REFERENCE_KEYS:
        if key not in d:
            continue
        items = d.pop(key)
        if not isinstance(items, list) or not all(isinstance(x, str) and x for x in items):
            raise ScenarioError(f"{label}: {key}: expected a list of file paths")
        paths = []
        for i, rel in enumerate(items):
            p = (root / rel).resolve()
            if not p.is_relative_to(root):
                raise ScenarioError(f"{label}: {key}[{i}]: {rel!r} is outside the scenario's folder {root}")
            if not p.is_file():
                raise ScenarioError(f"{label}: {key}[{i}]: no such file {rel!r}")
            paths.append(p)
        out[key] = paths
    return out


def load_scenario(spec, *, overrides=()) -> Scenario:
    """A validated `Scenario` from a built-in name (see ``uavdaa scenarios``), a file or a dict.

    ``overrides`` are ``key.path=value`` strings applied before validation
    (``parameters.sensor.sigma=20``, ``vehicles.1.speed=20``). A scenario may name zone and traffic
    files to add (``zones_files``, ``traffic_files``), relative to its own folder (to the working
    folder for a dict), never outside it.
    """
    if isinstance(spec, Scenario) and not overrides:
        return spec
    d, label = scenario_source_dict(spec)
    if overrides:
        d = apply_overrides(d, overrides)
    where = label if not isinstance(spec, (dict, Scenario)) else ""
    base = Path.cwd()
    if not isinstance(spec, (dict, Scenario)) and builtin_dict(str(spec)) is None:
        base = Path(spec).parent
    refs = _referenced_files(d, base, where or "scenario") if isinstance(d, dict) else {}
    sc = scenario_from_dict(d, where=where)
    if refs:
        for p in refs.get("zones_files", []):
            sc = add_zones(sc, p)
        for p in refs.get("traffic_files", []):
            sc = add_traffic(sc, p)
    return sc


def write_scenario(scenario, path) -> None:
    """Write a scenario (or dict) as JSON, atomically."""
    from uavdaa.files import atomic_write_text

    d = scenario.to_dict() if isinstance(scenario, Scenario) else scenario
    atomic_write_text(path, json.dumps(d, indent=2) + "\n")


def fleet_override_list(spec, law) -> list:
    """The ``--set`` overrides that make every guided vehicle of scenario ``spec`` fly ``law``
    (`uavdaa.scenario.combine.fleet_overrides`); an unknown law is a `ValidationError`."""
    from uavdaa.errors import as_validation_error
    from uavdaa.guidance.registry import law_class
    from uavdaa.scenario.combine import fleet_overrides

    with as_validation_error():
        law_class(law)
    d, _ = scenario_source_dict(spec)
    return fleet_overrides(d, law)
