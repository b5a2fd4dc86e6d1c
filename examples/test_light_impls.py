"""The controllers of ``light_impls.py`` against the seed's specifications, with
fsmcheck's pytest helpers (docs/implementations.md)."""

from __future__ import annotations

from pathlib import Path

from examples.light_impls import Light
from fsmcheck.testing import assert_conforms, assert_refines

SPECS = Path(__file__).resolve().parent.parent / "specs"


def test_light_refines_traffic_light() -> None:
    # TrafficLight is deterministic: the light passes its complete (HSI) test suite.
    assert_refines(Light, f"{SPECS / 'traffic_light.fsm'}:TrafficLight")


def test_a_recorded_run_conforms_to_light_order() -> None:
    light = Light()
    inputs = [{"timeR"}, {"timeR", "isCar"}, set(), {"timeG"}, {"timeY"}]
    log = [(x, light.react(x)) for x in inputs]
    assert_conforms(log, f"{SPECS / 'light_order.fsm'}:LightOrder")
