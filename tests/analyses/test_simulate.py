"""The simulator: update, runs, every trace, seeded traces, and replay with is_trace."""

from __future__ import annotations

import dataclasses
from itertools import product

import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from fsmcheck.analyses.determinacy import check_deterministic
from fsmcheck.analyses.simulate import (
    NondeterministicRunError,
    all_traces,
    is_trace,
    iter_traces,
    random_trace,
    reactions,
    run,
)
from fsmcheck.errors import FsmUsageError
from fsmcheck.lang.loader import load_file, load_text
from fsmcheck.model.expr import holds
from fsmcheck.model.machine import Machine, Symbol
from fsmcheck.model.trace import Step, Trace

from ..conftest import SPECS
from ..random_machines import OUTPUT_POOL, deterministic_machines, input_sequences, machines


def seed_updates(m: Machine, s: str, x: Symbol) -> set[tuple[str, Symbol]]:
    """possibleUpdates(s, x) straight from the definitions, not through the simulator."""
    if m.stutter and not x:
        return {(s, frozenset())}
    return {(t.target, t.outputs) for t in m.transitions if t.source == s and holds(t.guard, x)}


def seed_traces(m: Machine, xs: list[Symbol]) -> set[tuple[str, ...]]:
    """State sequences of full-length traces, by enumerating every choice."""
    out: set[tuple[str, ...]] = set()
    frontier = [(s0,) for s0 in m.initial]
    for x in xs:
        frontier = [(*p, t) for p in frontier for (t, _y) in seed_updates(m, p[-1], x)]
    out.update(frontier)
    return out


# -- properties ------------------------------------------------------------------------------


@settings(max_examples=200)
@given(st.data())
def test_run_agrees_with_iter_traces_on_deterministic_machines(data: st.DataObject) -> None:
    m = data.draw(deterministic_machines())
    assert check_deterministic(m).holds
    xs = data.draw(input_sequences(m))
    traces = list(iter_traces(m, xs))
    assert len(traces) == 1
    assert run(m, xs) == traces[0]
    assert random_trace(m, xs, seed=data.draw(st.integers(0, 1000))) == traces[0]
    assert is_trace(m, traces[0]) is None


@settings(max_examples=200)
@given(st.data())
def test_iter_traces_are_exactly_the_seed_traces(data: st.DataObject) -> None:
    m = data.draw(machines(max_states=3))
    xs = data.draw(input_sequences(m, max_size=4))
    traces = list(iter_traces(m, xs))
    full = [t for t in traces if t.blocked is None]
    assert {t.states for t in full} == seed_traces(m, xs)
    for t in traces:
        assert is_trace(m, t) is None
        if t.blocked is not None:  # blocked exactly where no update exists
            b = t.blocked
            assert b.step == len(t.steps) and b.state == t.final
            assert not seed_updates(m, b.state, xs[b.step])


@settings(max_examples=200)
@given(st.data())
def test_is_trace_rejects_a_mutated_trace(data: st.DataObject) -> None:
    m = data.draw(machines(max_states=3))
    xs = data.draw(input_sequences(m, max_size=4).filter(bool))
    full = [t for t in iter_traces(m, xs) if t.blocked is None]
    assume(full)
    t = data.draw(st.sampled_from(full))
    i = data.draw(st.integers(0, len(t.steps) - 1))
    step = t.steps[i]
    nxt = t.steps[i + 1].state if i + 1 < len(t.steps) else t.final
    allowed = seed_updates(m, step.state, step.input)
    # Another output, or another next state, that possibleUpdates does not allow.
    outputs = [frozenset(c for c, keep in zip(OUTPUT_POOL, bits, strict=True) if keep)
               for bits in product([False, True], repeat=len(OUTPUT_POOL))]
    bad_outputs = [y for y in outputs if (nxt, y) not in allowed]
    bad_states = [s for s in m.states if (s, step.output) not in allowed]
    choices = [("output", y) for y in bad_outputs] + [("state", s) for s in bad_states]
    assume(choices)
    kind, value = data.draw(st.sampled_from(choices))
    steps = list(t.steps)
    final = t.final
    if kind == "output":
        steps[i] = dataclasses.replace(step, output=value)  # type: ignore[arg-type]
    elif i + 1 < len(steps):
        steps[i + 1] = dataclasses.replace(steps[i + 1], state=value)  # type: ignore[arg-type]
    else:
        final = value  # type: ignore[assignment]
    mutated = Trace(tuple(steps), final)
    assert is_trace(m, mutated) is not None


@settings(max_examples=100)
@given(st.data())
def test_random_trace_is_a_trace_and_reproducible(data: st.DataObject) -> None:
    m = data.draw(machines(max_states=3))
    xs = data.draw(input_sequences(m))
    seed = data.draw(st.integers(0, 2**32))
    t = random_trace(m, xs, seed)
    assert t == random_trace(m, xs, seed)
    assert is_trace(m, t) is None
    assert t in list(iter_traces(m, xs))


# -- examples --------------------------------------------------------------------------------


TOGGLE = """machine T {
    input go
    output on
    initial idle
    idle -> busy when go / on
    busy -> idle when !go
}
"""


def test_blocked_run_says_where() -> None:
    m = load_text(TOGGLE).machine("T")
    t = run(m, [frozenset({"go"}), frozenset({"go"}), frozenset()])
    assert len(t.steps) == 1 and t.final == "busy"
    assert t.blocked is not None and t.blocked.step == 1 and t.blocked.state == "busy"
    assert t.blocked.reason == ("no transition of T is enabled in state busy on input {go}: "
                                "the machine is not receptive there")
    assert is_trace(m, t) is None


def test_run_refuses_non_determinism() -> None:
    m = load_file(SPECS / "light_order.fsm").machine("LightOrder")
    with pytest.raises(NondeterministicRunError) as info:
        run(m, [frozenset({"timeR"})])
    assert str(info.value) == ("at step 0, update(red, {timeR}) has 2 possible updates "
                               "(lines 10 and 11)")
    cars = load_file(SPECS / "cars.fsm").machine("Cars")
    with pytest.raises(NondeterministicRunError) as info:
        run(cars, [frozenset()])
    assert str(info.value) == "it has 2 initial states (noCar, car)"
    assert run(cars, [], initial="car").final == "car"


def test_unknown_signals_are_usage_errors() -> None:
    m = load_text(TOGGLE).machine("T")
    with pytest.raises(FsmUsageError) as info:
        run(m, [frozenset({"og"})])
    assert info.value.render() == "error: 'og' is not an input of T\nhint: did you mean 'go'?"
    with pytest.raises(FsmUsageError, match="'on' is not an input of T"):
        list(iter_traces(m, [frozenset({"on"})]))


def test_all_traces_truncates() -> None:
    m = load_file(SPECS / "light_order.fsm").machine("LightOrder")
    traces, truncated = all_traces(m, [frozenset()] * 6, max_traces=10)
    assert len(traces) == 10 and truncated
    traces, truncated = all_traces(m, [frozenset()] * 6, max_traces=64)
    assert len(traces) == 64 and not truncated


def test_variables_are_updated_simultaneously_and_checked() -> None:
    m = load_text("""machine Swap {
    var x : 0..3 = 1
    var y : 0..3 = 2
    initial s
    s -> s when x < 3 do x := y, y := x
    s -> s when x == 3 do x := x + 1
}""").machine("Swap")
    t = run(m, [frozenset()] * 2)
    assert [dict(s.vars) for s in t.steps] == [{"x": 1, "y": 2}, {"x": 2, "y": 1}]
    assert dict(t.final_vars) == {"x": 1, "y": 2}
    assert is_trace(m, t) is None
    (r,) = reactions(m, "s", frozenset(), (("x", 3), ("y", 0)))
    assert r.violation == "x := 4 leaves the range 0..3 of 'x' (line 6)"


def test_is_trace_reasons() -> None:
    m = load_text(TOGGLE).machine("T")
    ok = run(m, [frozenset({"go"})])
    assert is_trace(m, ok) is None
    assert is_trace(m, Trace((), "busy")) == "busy is not an initial state"
    wrong_start = Trace((Step("busy", frozenset(), frozenset()),), "idle")
    assert is_trace(m, wrong_start) == "step 0: busy is not an initial state of T"
    wrong_output = Trace((Step("idle", frozenset({"go"}), frozenset()),), "busy")
    assert is_trace(m, wrong_output) == \
        "step 0: (busy, absent) is not a possible update of (idle, {go})"
