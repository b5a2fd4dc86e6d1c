"""The public strategies (fsmcheck.strategies): guarantees, shrinking, validation."""

from __future__ import annotations

import pytest
from hypothesis import Phase, find, given, settings
from hypothesis import strategies as st
from hypothesis.stateful import run_state_machine_as_test

from fsmcheck.analyses.determinacy import check_deterministic, check_receptive
from fsmcheck.analyses.simulate import is_trace
from fsmcheck.lang.loader import load_text
from fsmcheck.model.fsm_text import to_fsm_text, without_lines
from fsmcheck.model.machine import Machine
from fsmcheck.strategies import (
    ConformanceFailure,
    conformance_machine,
    input_sequences,
    machines,
    minimal_inputs,
    traces,
)

FEW = settings(max_examples=25, deadline=None)

FLAGS = [(d, r) for d in (True, False, None) for r in (True, False, None)]


@pytest.mark.parametrize("variables", [False, True])
@pytest.mark.parametrize(("det", "rec"), FLAGS)
def test_machines_have_the_properties_asked_for(det: bool | None, rec: bool | None,
                                                variables: bool) -> None:
    @FEW
    @given(machines(max_states=3, max_inputs=2, deterministic=det, receptive=rec,
                    variables=variables))
    def check(m: Machine) -> None:
        if det is not None:
            assert check_deterministic(m).holds is det, to_fsm_text(m)
        if rec is not None:
            assert check_receptive(m).holds is rec, to_fsm_text(m)
        assert bool(m.variables) is variables

    check()


@FEW
@given(machines(variables=True))
def test_machines_are_valid_fsm_text(m: Machine) -> None:
    back = load_text(to_fsm_text(m)).machine(m.name)
    assert without_lines(back) == without_lines(m)


def test_machines_shrink_to_few_states_and_transitions() -> None:
    m = find(machines(), lambda m: len(m.transitions) >= 2)
    # Transitions are drawn per source state, so the shrinker may stop at two states with
    # one transition each instead of one state with two (it does in the derandomised
    # CI profile); either is a minimal-size example for this condition.
    assert len(m.states) <= 2 and len(m.transitions) == 2
    m = find(machines(deterministic=True, receptive=True), lambda m: len(m.states) >= 3)
    assert len(m.states) == 3 and len(m.transitions) == 3  # one `true` transition each
    assert {t.target for t in m.transitions} == {"s0"}


def test_from_type_draws_machines() -> None:
    @FEW
    @given(st.from_type(Machine))
    def check(m: Machine) -> None:
        assert isinstance(m, Machine)

    check()


@FEW
@given(st.data())
def test_input_sequences_and_traces(data: st.DataObject) -> None:
    m = data.draw(machines(variables=True))
    xs = data.draw(input_sequences(m, max_len=4, min_len=1))
    assert 1 <= len(xs) <= 4 and all(x <= set(m.inputs) for x in xs)
    t = data.draw(traces(m, max_len=5))
    assert len(t.steps) <= 5
    assert is_trace(m, t) is None


@pytest.mark.parametrize(("call", "error", "message"), [
    (lambda: machines(max_states="3"), TypeError,
     "expected an int for max_states but got max_states='3' (str)"),
    (lambda: machines(min_states=0), ValueError,
     "expected min_states at least 1 but got min_states=0"),
    (lambda: machines(min_states=4, max_states=2), ValueError,
     "expected min_states <= max_states but got min_states=4 and max_states=2"),
    (lambda: machines(max_inputs=9), ValueError, "expected max_inputs between 0 and 8"),
    (lambda: machines(deterministic="yes"), TypeError,
     "expected True, False or None for deterministic but got deterministic='yes' (str)"),
    (lambda: machines(variables=1), TypeError, "expected a bool for variables"),
    (lambda: machines(name="not a name"), ValueError, "expected an identifier for name"),
    (lambda: input_sequences("M"), TypeError,
     "expected a Machine for machine but got machine='M' (str)"),
    (lambda: input_sequences(Machine.build("M", inputs=[], outputs=[], initial=["s"],
                                           transitions=[]), max_len=-1), ValueError,
     "expected max_len at least 0 but got max_len=-1"),
    (lambda: conformance_machine(Machine.build("M", inputs=[], outputs=[], initial=["s"],
                                               transitions=[]), 3), TypeError,
     "expected a callable for factory but got factory=3 (int)"),
])
def test_arguments_are_validated_eagerly(call: object, error: type[Exception],
                                         message: str) -> None:
    with pytest.raises(error) as exc:
        call()  # type: ignore[operator]
    assert message in str(exc.value)


COUNTER = load_text("""
machine Counter {
    input tick
    output wrap
    states c0, c1, c2
    initial c0
    c0 -> c1 when tick
    c1 -> c2 when tick
    c2 -> c0 when tick / wrap
    c0 -> c0 else
    c1 -> c1 else
    c2 -> c2 else
}
""").machine("Counter")


class _Counter:
    def __init__(self, modulus: int = 3) -> None:
        self.n, self.modulus = 0, modulus

    def react(self, inputs: frozenset[str]) -> list[str]:
        if "tick" not in inputs:
            return []
        self.n = (self.n + 1) % self.modulus
        return ["wrap"] if self.n == 0 else []


def test_a_conforming_implementation_passes() -> None:
    run_state_machine_as_test(conformance_machine(COUNTER, _Counter),
                              settings=settings(max_examples=30, deadline=None))


def test_a_failure_shrinks_to_the_shortest_input_sequence() -> None:
    conform = conformance_machine(COUNTER, lambda: _Counter(modulus=4))
    with pytest.raises(ConformanceFailure) as exc:
        run_state_machine_as_test(conform, settings=settings(
            max_examples=200, deadline=None, database=None,
            phases=[Phase.generate, Phase.shrink]))
    text = str(exc.value)
    # Three ticks: the specification wraps, the modulo-4 counter does not.
    assert "at step 2, on input {tick} it output absent" in text, text
    assert text.count("{tick}") == 4  # the three steps listed, plus the message


def test_a_non_deterministic_specification_allows_each_of_its_behaviors() -> None:
    spec = load_text("""
machine Either {
    input go
    output p, q
    initial s
    s -> s when go / p
    s -> s when go / q
    s -> s else
}
""").machine("Either")

    class Alternating:
        def __init__(self) -> None:
            self.flip = False

        def react(self, inputs: frozenset[str]) -> set[str]:
            if not inputs:
                return set()
            self.flip = not self.flip
            return {"p"} if self.flip else {"q"}

    run_state_machine_as_test(conformance_machine(spec, Alternating),
                              settings=settings(max_examples=30, deadline=None))


def test_minimal_inputs_drops_every_reaction_and_signal_it_can() -> None:
    tick, both = frozenset({"tick"}), frozenset({"tick", "other"})
    spec = load_text(
        "machine C {\n input tick, other\n output wrap\n states c0, c1\n initial c0\n"
        " c0 -> c1 when tick\n c1 -> c0 when tick / wrap\n c0 -> c0 else\n"
        " c1 -> c1 else\n}\n").machine("C")
    seq = [frozenset(), both, frozenset({"other"}), both, tick, tick]
    assert minimal_inputs(spec, lambda: _Counter(modulus=3), seq) == [tick, tick]
    assert minimal_inputs(spec, lambda: _Counter(modulus=2), seq) == seq  # conforms: kept
