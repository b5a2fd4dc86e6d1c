"""What the page steps through, without a browser: the embedded graph is the simulator's
reactions, traces are matched onto it, and nothing the user named can escape the page's
markup."""

from __future__ import annotations

import html
import itertools
import json
import re
from typing import Any

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from fsmcheck.analyses.simulate import reactions
from fsmcheck.compose.flatten import flatten
from fsmcheck.errors import FsmUsageError
from fsmcheck.explorer import TraceInput, build_data, explorer_html
from fsmcheck.explorer.page import embed_json
from fsmcheck.lang.loader import load_file
from fsmcheck.model.expr import Not, Signal
from fsmcheck.model.machine import Machine
from fsmcheck.model.trace import state_json

from ..compose.helpers import lights
from ..conftest import SPECS
from ..random_machines import machines_with_variables


def symbols(names: tuple[str, ...]) -> list[frozenset[str]]:
    return [frozenset(c) for k in range(len(names) + 1)
            for c in itertools.combinations(names, k)]


def possible(data: dict[str, object], i: int, x: frozenset[str]) -> set[tuple[str, str]]:
    """(target, outputs) of the reactions of state ``i`` that the page offers on ``x``."""
    inputs: list[str] = data["inputs"]  # type: ignore[assignment]
    outputs: list[str] = data["outputs"]  # type: ignore[assignment]
    states: list[dict[str, object]] = data["states"]  # type: ignore[assignment]
    members: list[dict[str, list[str]]] = data["members"]  # type: ignore[assignment]
    bits = sum(1 << inputs.index(s) for s in x)
    out = set()
    for care, value, target, outs, _marks, *_v in states[i]["e"]:  # type: ignore[attr-defined]
        if (bits ^ value) & care:
            continue
        modes = states[target]["m"]  # type: ignore[index]
        name = ",".join(m["states"][k] for m, k in zip(members, modes, strict=True))
        out.add((name, ",".join(sorted(o for j, o in enumerate(outputs) if outs >> j & 1))))
    return out


@pytest.mark.parametrize("name", ["traffic_light.fsm:TrafficLight", "cars.fsm:Cars",
                                  "light_order.fsm:LightOrder"])
def test_the_embedded_reactions_are_the_simulators(name: str) -> None:
    file, machine_name = name.split(":")
    machine = load_file(SPECS / file).machine(machine_name)
    data = build_data(machine)
    assert data["bound"]["complete"]
    for i, row in enumerate(data["states"]):
        mode = machine.states[row["m"][0]]
        for x in symbols(machine.inputs):
            want = {(r.target, ",".join(sorted(r.output))) for r in reactions(machine, mode, x)}
            assert possible(data, i, x) == want, (mode, x)


def test_a_system_graph_is_the_flattened_machines_reactions() -> None:
    spec = load_file(SPECS / "intersection.fsm")
    system = spec.systems["Intersection"]
    flat = flatten(system)
    data = build_data(system)
    assert len(data["states"]) == 16 and data["bound"]["complete"]
    assert [m["name"] for m in data["members"]] == [m.name for m in system.members]
    for i, row in enumerate(data["states"]):
        state = "(" + ", ".join(m["states"][k] for m, k in
                                zip(data["members"], row["m"], strict=True)) + ")"
        vals = tuple(zip([v["name"] for v in data["variables"]], row["v"], strict=True))
        want = {(",".join(r.target.member(m.name) for m in system.members),  # type: ignore[attr-defined]
                 ",".join(sorted(r.output)))
                for r in reactions(flat, state, frozenset(), vals)}
        assert possible(data, i, frozenset()) == want


def test_the_bound_is_reported_and_traces_beyond_it_are_expanded() -> None:
    spec = load_file(SPECS / "intersection.fsm")
    system = spec.systems["Intersection"]
    from fsmcheck.analyses.simulate import run

    trace = run(flatten(system), [frozenset()] * 10)
    data = build_data(system, max_states=3,
                      traces=[TraceInput("ten steps", trace.to_json())])
    assert data["bound"] == {"max_states": 3, "explored": 3, "complete": False,
                             "found": data["bound"]["found"]}
    (t,) = data["traces"]
    assert len(t["steps"]) == 10
    i = t["start"]
    for edge, _x in t["steps"]:
        assert data["states"][i]["e"] is not None  # expanded for the trace
        i = data["states"][i]["e"][edge][2]
    modes = data["states"][i]["m"]
    assert {m["name"]: m["states"][k] for m, k in zip(data["members"], modes, strict=True)} \
        == state_json(trace.final)


def test_a_trace_of_another_machine_is_a_usage_error() -> None:
    machine = load_file(SPECS / "traffic_light.fsm").machine("TrafficLight")
    bad = {"steps": [{"state": "red", "input": ["timeR"], "output": ["sigG"], "vars": {}}],
           "final": "green", "loop_start": None}
    with pytest.raises(FsmUsageError, match="step 0: no reaction of TrafficLight in red"):
        build_data(machine, traces=[TraceInput("t.json", bad)])
    with pytest.raises(FsmUsageError, match="does not start in an initial state"):
        build_data(machine, traces=[TraceInput("t.json", {**bad, "steps": [
            {**bad["steps"][0], "state": "green"}]})])
    with pytest.raises(FsmUsageError, match="'sigR' is not an input"):
        build_data(machine, traces=[TraceInput("t.json", {**bad, "steps": [
            {**bad["steps"][0], "input": ["sigR"]}]})])


def test_embedded_json_cannot_close_its_script_element() -> None:
    text = embed_json({"name": "</script><script>alert(1)</script>&"})
    assert "<" not in text and ">" not in text and "&" not in text
    assert json.loads(text) == {"name": "</script><script>alert(1)</script>&"}


def test_markup_in_names_never_reaches_the_page_as_markup() -> None:
    evil = "<img src=x onerror=alert(1)>"
    m = Machine.build("M<svg onload=alert(3)>", inputs=["a"], outputs=["o"],
                      states=[evil, "b"], initial=[evil],
                      transitions=[(evil, "b", Signal("a"), ["o"]),
                                   (evil, evil, Not(Signal("a")), []), ("b", evil, None, [])])
    page = explorer_html(m)
    assert "<img" not in page and "<svg onload" not in page
    assert "&lt;img src=x onerror=alert(1)&gt;" in page  # in the diagram, as text
    # The only scripts are the data (JSON) and the page's own code, admitted by its hash.
    assert len(re.findall(r"<script", page)) == 2
    found = re.search(r'Content-Security-Policy" content="([^"]*)"', page)
    assert found is not None
    csp = html.unescape(found.group(1))
    assert "default-src 'none'" in csp  # no network at all
    assert re.search(r"script-src 'sha256-[A-Za-z0-9+/=]+'$", csp)  # no inline handlers
    assert not re.search(r"<[a-z]+[^>]*\son[a-z]+=", page)  # no event handler attributes


def test_a_big_state_space_is_embedded_compactly() -> None:
    data = build_data(lights(2, 12).systems["Lights"])
    assert data["bound"]["complete"]
    n = len(data["states"])
    assert n == 36 * 36
    assert len(embed_json(data)) < 200 * n  # a few edges per state, a few bytes each


def test_more_signals_than_a_page_mask_holds_are_refused() -> None:
    # The page keeps a reaction's signals in a JavaScript 32-bit integer.
    letters = [f"i=l{k}" for k in range(32)]
    big = Machine.build("Wide", inputs=letters, outputs=[], initial=["s"],
                        transitions=[("s", "s", Signal(n), []) for n in letters])
    with pytest.raises(FsmUsageError, match="Wide has 32 input signals; the explorer shows "
                                            "at most 31"):
        build_data(big)
    fits = Machine.build("Fits", inputs=letters[:31], outputs=[], initial=["s"],
                         transitions=[("s", "s", Signal(n), []) for n in letters[:31]])
    assert len(build_data(fits)["inputs"]) == 31


def _reachable(m: Machine) -> set[tuple[str, tuple[int | bool, ...]]]:
    """The reachable (mode, values) of ``m``, breadth first over every input symbol with
    the simulator."""
    start = tuple((v.name, v.initial) for v in m.variables)
    seen = {(s, start) for s in m.initial}
    todo = list(seen)
    while todo:
        state, vals = todo.pop()
        for x in symbols(m.inputs):
            if sum(1 for s in x if s.startswith("k=")) > 1:
                continue  # two values of the enumerated input: not an input symbol
            for r in reactions(m, state, x, vals):
                if r.violation is None and (r.target, r.valuation) not in seen:
                    seen.add((r.target, r.valuation))
                    todo.append((r.target, r.valuation))
    return {(s, tuple(v for _n, v in vals)) for s, vals in seen}


@settings(max_examples=60, deadline=None)
@given(machines_with_variables(), st.integers(1, 12))
def test_the_graph_is_the_reachable_states_to_the_bound(m: Machine, bound: int) -> None:
    data = build_data(m, max_states=bound)
    rows: list[dict[str, Any]] = data["states"]
    shown = [(m.states[row["m"][0]], tuple(row["v"])) for row in rows]
    want = _reachable(m)
    assert len(set(shown)) == len(shown) and set(shown) <= want
    b = data["bound"]
    assert b["found"] == len(rows)
    if len(want) <= bound:  # all of it, every state's reactions the simulator's
        assert b == {"max_states": bound, "explored": len(want), "complete": True,
                     "found": len(want)} and data["stopped"] is None
        assert set(shown) == want
    else:  # the first `bound` states breadth first, their successors without reactions
        assert b["explored"] == bound and not b["complete"]
        assert data["stopped"] == "the state limit (--max-states)"
        assert all(row["e"] is not None for row in rows[:bound])
        assert all(row["e"] is None for row in rows[bound:])
        assert all(0 <= e[2] < len(rows) or e[2] == -1 for row in rows[:bound]
                   for e in row["e"])
    inputs = list(m.inputs)
    for i, row in enumerate(rows[:b["explored"]]):
        mode, values = shown[i]
        vals = tuple(zip((v.name for v in m.variables), values, strict=True))
        for x in symbols(tuple(inputs)):
            if sum(1 for s in x if s.startswith("k=")) > 1:
                continue
            want_here = {(r.target, tuple(v for _n, v in r.valuation), ",".join(sorted(r.output)))
                         for r in reactions(m, mode, x, vals) if r.violation is None}
            bits = sum(1 << inputs.index(s) for s in x)
            got = {(*shown[e[2]], ",".join(sorted(o for j, o in enumerate(data["outputs"])
                                                   if e[3] >> j & 1)))
                   for e in row["e"] if not (bits ^ e[1]) & e[0] and e[2] >= 0}
            assert got == want_here, (mode, vals, sorted(x))
