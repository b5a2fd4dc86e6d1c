"""The machine model: validated on construction, ``else`` resolved per the seed."""

from __future__ import annotations

import dataclasses

import pytest
from hypothesis import given, settings

from fsmcheck.errors import ModelError
from fsmcheck.model import expr as E
from fsmcheck.model.machine import Machine, Transition, Variable, resolve_else

from ..random_machines import machines


def toggle(**changes: object) -> Machine:
    m = Machine.build("Toggle", inputs=["t"], outputs=["on"], states=["off", "lit"],
                      initial=["off"], transitions=[("off", "lit", E.Signal("t"), ["on"]),
                                                    ("off", "off", None, []),
                                                    ("lit", "off", E.Signal("t"), [])],
                      else_of=frozenset({1}))
    return dataclasses.replace(m, **changes) if changes else m  # type: ignore[arg-type]


def test_else_is_the_complement_of_the_other_guards() -> None:
    m = toggle()
    other, otherwise = m.transitions_from("off")
    assert otherwise.is_else and otherwise.guard == E.Not(E.Signal("t"))
    assert other.guard == E.Signal("t")


def test_else_alone_is_true_and_else_of_several_guards() -> None:
    ts = resolve_else([
        Transition("s", "s", E.TRUE, is_else=True),
        Transition("u", "u", E.Signal("a")),
        Transition("u", "u", E.Signal("b")),
        Transition("u", "s", E.TRUE, is_else=True),
    ])
    assert ts[0].guard == E.TRUE
    assert ts[3].guard == E.Not(E.Or((E.Signal("a"), E.Signal("b"))))
    for x in (frozenset(), frozenset("a"), frozenset("b"), frozenset("ab")):
        assert E.holds(ts[3].guard, x) == (not x)


def test_machine_is_immutable_and_hashable() -> None:
    m = toggle()
    with pytest.raises(dataclasses.FrozenInstanceError):
        m.name = "Other"  # type: ignore[misc]
    assert hash(m) == hash(toggle()) and m == toggle()


@pytest.mark.parametrize(("changes", "message"), [
    ({"inputs": ("t", "t")}, "input 't' is declared twice"),
    ({"outputs": ("t",)}, "signal 't' is both an input and an output"),
    ({"initial": ()}, "no initial state"),
    ({"initial": ("nowhere",)}, "initial state 'nowhere' is not a state"),
    ({"states": ("off",)}, "transition off -> lit names an unknown state"),
    ({"inputs": ()}, "guard reads 't', which is not an input"),
    ({"outputs": ()}, "transition emits 'on', which is not an output"),
    ({"variables": (Variable("n", 0, 3, 7),)}, "variable 'n' starts at 7, outside its range"),
])
def test_validation_names_what_is_wrong(changes: dict[str, object], message: str) -> None:
    with pytest.raises(ModelError) as info:
        toggle(**changes)
    assert info.value.diagnostics[0].message == f"machine 'Toggle': {message}"


def test_two_else_from_one_state_are_rejected() -> None:
    with pytest.raises(ModelError, match="two else transitions leave 'off'"):
        Machine("M", (), (), ("off",), ("off",), (
            Transition("off", "off", E.TRUE, is_else=True),
            Transition("off", "off", E.TRUE, is_else=True)))


def test_transition_label_in_seed_notation() -> None:
    m = toggle()
    assert [t.label for t in m.transitions] == ["t / on", "else", "t"]
    t = Transition("red", "green", E.And((E.Signal("timeR"), E.Signal("isCar"))),
                   frozenset({"sigG"}))
    assert t.label == "timeR ∧ isCar / sigG"


@settings(max_examples=60, deadline=None)
@given(machines())
def test_transitions_from_is_the_filter_in_order(m: Machine) -> None:
    """The index of transitions by source (built once) gives what a scan gives, also
    after ``dataclasses.replace`` (the index is rebuilt, never copied)."""
    for s in m.states:
        assert m.transitions_from(s) == tuple(t for t in m.transitions if t.source == s)
    kept = m.transitions[: len(m.transitions) // 2]
    half = dataclasses.replace(m, transitions=kept)
    for s in m.states:
        assert half.transitions_from(s) == tuple(t for t in kept if t.source == s)
