"""One contract checker over every registered guidance law (as Gymnasium's ``check_env`` over envs).

For each law of `registry.available_laws()`: same seed -> the same flight, bit for bit; no NaN in
commands or positions; the law's own heading rate within the scenario's turn-rate limit (checked
before the engine's clip); arrival on an empty sky; an unknown keyword is a TypeError; and the law
satisfies the `GuidanceLaw` protocol under its registry name.
"""
import math

import numpy as np
import pytest

import uavdaa.sim.engine as engine
from uavdaa.guidance.base import GuidanceLaw
from uavdaa.guidance.registry import available_laws, law_class, make_law
from uavdaa.scenario.io import load_scenario
from uavdaa.sim import simulate

LAWS = available_laws()


def test_registry_offers_every_baseline():
    assert {"dgc", "straight", "apf", "pso", "vo", "mvp"} <= set(LAWS)


@pytest.mark.parametrize("name", LAWS)
def test_protocol_and_name(name):
    law = make_law(name, load_scenario("crossing").parameters)
    assert isinstance(law, GuidanceLaw)
    assert law.name == name


@pytest.mark.parametrize("name", LAWS)
def test_unknown_keyword_is_rejected(name):
    cls = law_class(name)
    with pytest.raises(TypeError):
        cls(no_such_parameter=1.0)
    if name != "straight":  # Straight.from_parameters takes no overrides
        with pytest.raises(TypeError):
            cls.from_parameters(load_scenario("crossing").parameters, no_such_parameter=1.0)


@pytest.mark.parametrize("name", LAWS)
def test_same_seed_same_flight_and_no_nan(name):
    a = simulate("crossing", method=name, seed=7)
    b = simulate("crossing", method=name, seed=7)
    np.testing.assert_array_equal(a.positions, b.positions)
    np.testing.assert_array_equal(a.commands, b.commands)
    np.testing.assert_array_equal(a.headings, b.headings)
    assert a.steps == b.steps
    own = a.positions[:, 0]
    assert np.all(np.isfinite(own)), "ownship position NaN while flying"
    assert np.all(np.isfinite(a.commands[:-1, 0])), "NaN heading-rate command"
    assert np.all(np.isfinite(a.headings[:, 0]))


class _Recorder:
    """Wraps a law and keeps its raw commands (before the engine clips them)."""

    def __init__(self, law, sink):
        self._law = law
        self._sink = sink
        self.name = law.name

    def __getattr__(self, attr):  # plan() and anything else pass through
        return getattr(self._law, attr)

    def command(self, own, world, memory=None):
        c = self._law.command(own, world, memory)
        self._sink.append(c.heading_rate)
        return c


@pytest.mark.parametrize("name", LAWS)
def test_heading_rate_within_its_limit(name, monkeypatch):
    raw = []
    real = engine.make_law

    def recording(g, p, **kw):
        law = real(g, p, **kw)
        return _Recorder(law, raw) if g == name else law

    monkeypatch.setattr(engine, "make_law", recording)
    sc = load_scenario("head-on", overrides=["parameters.turn_rate_limit=0.3"])
    res = simulate(sc, method=name, seed=1)
    assert raw, "the law was never asked"
    u = np.asarray(raw, dtype=float)
    assert np.all(np.isfinite(u))
    assert np.max(np.abs(u)) <= 0.3 + 1e-12
    assert np.nanmax(np.abs(res.commands[:, 0])) <= 0.3 + 1e-12


@pytest.mark.parametrize("name", LAWS)
def test_arrival_on_an_empty_sky(name):
    sc = load_scenario("head-on")
    alone = sc.with_vehicles(sc.vehicles[:1])
    res = simulate(alone, method=name, seed=0)
    assert res.arrived
    straight = math.hypot(*(alone.vehicles[0].goal - alone.vehicles[0].start)) / alone.vehicles[0].speed
    assert res.flight_time <= 1.2 * straight + 1.0
