"""The .fsm writer: text that parses back to an equal machine."""

from __future__ import annotations

from pathlib import Path

import pytest
from hypothesis import given, settings

from fsmcheck.errors import FsmUsageError
from fsmcheck.lang.loader import load_file, load_text
from fsmcheck.model.expr import Signal
from fsmcheck.model.fsm_text import to_fsm_text, without_lines
from fsmcheck.model.machine import Machine

from .strategies import machines

SPECS = Path(__file__).resolve().parents[2] / "specs"


@pytest.mark.parametrize("file,name", [("traffic_light.fsm", "TrafficLight"),
                                       ("cars.fsm", "Cars"), ("light_order.fsm", "LightOrder")])
def test_seed_machines_round_trip(file: str, name: str) -> None:
    m = load_file(SPECS / file).machine(name)
    back = load_text(to_fsm_text(m)).machine(name)
    assert without_lines(back) == without_lines(m)


def test_variables_and_stutter_round_trip() -> None:
    text = """machine Env {
    input go
    output timeR, isCar
    var count : 0..7 = 0
    var car : bool = true
    initial run
    stutter
    run -> run when count == 7 && go / timeR do count := 0, car := !car
    run -> run else do count := count + 1
}
"""
    m = load_text(text).machine("Env")
    written = to_fsm_text(m)
    assert without_lines(load_text(written).machine("Env")) == without_lines(m)
    assert "var car : bool = true" in written and "stutter" in written


def test_unwritable_names_are_refused() -> None:
    m = Machine.build("M", inputs=["a"], outputs=[], states=["red.x"], initial=["red.x"],
                      transitions=[("red.x", "red.x", Signal("a"), [])])
    with pytest.raises(FsmUsageError, match=r"state name 'red\.x' is not an identifier"):
        to_fsm_text(m)


@settings(max_examples=100, deadline=None)
@given(machines())
def test_random_machines_round_trip(m: Machine) -> None:
    back = load_text(to_fsm_text(m)).machine(m.name)
    assert without_lines(back) == without_lines(m)
