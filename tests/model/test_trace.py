"""Traces: the seed's notation and the cli.md JSON shape, both ways."""

from __future__ import annotations

import json

from hypothesis import given, settings
from hypothesis import strategies as st

from fsmcheck.analyses.simulate import iter_traces
from fsmcheck.model.trace import Step, Trace, format_symbol, trace_table

from ..random_machines import input_sequences, machines


def test_format_symbol() -> None:
    assert format_symbol(frozenset()) == "absent"
    assert format_symbol(frozenset({"timeR", "isCar"})) == "{isCar, timeR}"
    assert format_symbol(frozenset({"isCar", "timeR"}), ["timeR", "isCar"]) == "{timeR, isCar}"


def test_json_shape_of_cli_md() -> None:
    t = Trace((Step("red", frozenset({"timeR"}), frozenset({"sigR"})),
               Step("red", frozenset({"timeR", "isCar"}), frozenset({"sigG"}))), "green")
    assert t.to_json() == {
        "steps": [{"state": "red", "input": ["timeR"], "output": ["sigR"], "vars": {}},
                  {"state": "red", "input": ["isCar", "timeR"], "output": ["sigG"],
                   "vars": {}}],
        "final": "green",
        "loop_start": None,
    }
    assert Trace.from_json(json.loads(json.dumps(t.to_json()))) == t
    assert t.seed_notation(["timeR", "isCar"]) == \
        "({timeR}, red, {sigR}), ({timeR, isCar}, red, {sigG})"
    assert trace_table(t, inputs=["timeR", "isCar"]) == [
        ["0", "red", "{timeR}", "{sigR}"], ["1", "red", "{timeR, isCar}", "{sigG}"]]


def test_variables_in_json() -> None:
    t = Trace((Step("run", frozenset(), frozenset(), (("count", 0), ("car", False))),),
              "run", (("count", 1), ("car", True)), loop_start=0)
    data = t.to_json()
    assert data["steps"][0]["vars"] == {"count": 0, "car": False}
    assert data["final_vars"] == {"count": 1, "car": True} and data["loop_start"] == 0
    back = Trace.from_json(json.loads(json.dumps(data)))
    assert dict(back.steps[0].vars) == dict(t.steps[0].vars)
    assert dict(back.final_vars) == dict(t.final_vars) and back.loop_start == 0


@settings(max_examples=100)
@given(st.data())
def test_json_round_trip_of_generated_traces(data: st.DataObject) -> None:
    m = data.draw(machines())
    inputs = data.draw(input_sequences(m, max_size=4))
    for t in list(iter_traces(m, inputs))[:20]:
        back = Trace.from_json(json.loads(json.dumps(t.to_json())))
        assert back.inputs == t.inputs and back.outputs == t.outputs
        assert back.states == t.states
