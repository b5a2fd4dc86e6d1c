"""The component's successor table: its bit-operation path (guards that are
conjunctions of literals) gives exactly the rows of the general path (guards rewritten
signal by signal), and its per-mode transitions are member_transitions'."""

from __future__ import annotations

from dataclasses import replace

import pytest
from hypothesis import given, settings

from fsmcheck.engine.component import Component
from fsmcheck.model import expr as E
from fsmcheck.model.machine import Machine, member_transitions

from ..refine.strategies import machines

ENUM = ("x=a", "x=b", "x=c", "go")


def _rows(m: Machine, general: bool, monkeypatch: pytest.MonkeyPatch) -> list[object]:
    with monkeypatch.context() as mp:
        if general:
            mp.setattr(Component, "_literal_rows", lambda *_a: None)
        bits = {s: i for i, s in enumerate((*m.inputs, *m.outputs))}
        c = Component(m, bits)
        return [c.cubes(code) for code in range(c.size)]


@settings(max_examples=300, deadline=None)
@given(machines(inputs=("a", "b", "c"), max_states=3))
def test_the_literal_path_gives_the_general_rows(m: Machine) -> None:
    mp = pytest.MonkeyPatch()
    try:
        assert _rows(m, False, mp) == _rows(m, True, mp)
    finally:
        mp.undo()


@settings(max_examples=300, deadline=None)
@given(machines(inputs=ENUM, outputs=("y",), max_states=3))
def test_the_literal_path_keeps_one_value_per_signal(m: Machine) -> None:
    mp = pytest.MonkeyPatch()
    try:
        fast = _rows(m, False, mp)
        assert fast == _rows(m, True, mp)
    finally:
        mp.undo()
    mates = {0: 0b110, 1: 0b101, 2: 0b011}  # x=a, x=b, x=c are bits 0, 1, 2
    for rows in fast:
        for care, value, _rs in rows:  # type: ignore[attr-defined]
            for b, others in mates.items():
                if value >> b & 1:
                    assert care & others == others and not value & others


@settings(max_examples=200, deadline=None)
@given(machines(max_states=4))
def test_transitions_by_mode_are_member_transitions(m: Machine) -> None:
    """The same transitions as ``member_transitions``, with guards that hold on the same
    input symbols (stuttering is written in literals: ``!a && !b`` for ``!(a || b)``)."""
    c = Component(m, {s: i for i, s in enumerate((*m.inputs, *m.outputs))})
    symbols = [frozenset(s for k, s in enumerate(m.inputs) if n >> k & 1)
               for n in range(1 << len(m.inputs))]
    for mode in m.states:
        ours, theirs = c.transitions(mode)[0], member_transitions(m, mode)
        assert [replace(t, guard=E.TRUE) for t in ours] == \
            [replace(t, guard=E.TRUE) for t in theirs]
        for t, u in zip(ours, theirs, strict=True):
            assert [E.holds(t.guard, x, {}) for x in symbols] == \
                [E.holds(u.guard, x, {}) for x in symbols]
