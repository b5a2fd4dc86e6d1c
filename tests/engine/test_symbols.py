"""Counting the input symbols the reactions cover (what SPIN-style tools count as
transitions): per state and per frontier alike, and equal to a brute-force count over
every valid input symbol with the plain simulator."""

from __future__ import annotations

from hypothesis import given, settings

from fsmcheck.analyses.simulate import reactions
from fsmcheck.engine.model import StateSpace
from fsmcheck.engine.search import explore
from fsmcheck.model.machine import Machine
from fsmcheck.model.signals import symbols

from ..compose.helpers import lights
from ..refine.strategies import machines


def test_lights_cover_every_symbol_once_per_state() -> None:
    # Deterministic and receptive: every state reacts once to each of the 2^N symbols.
    space = StateSpace(lights(3, 3).systems["Lights"])
    per_state = explore(space, vector=False, count_symbols=True)
    per_frontier = explore(space, vector=True, count_symbols=True)
    assert per_state.count == per_frontier.count == 9 ** 3
    assert per_state.symbol_transitions == per_frontier.symbol_transitions == 9 ** 3 * 8
    assert per_state.transitions == per_frontier.transitions < 9 ** 3 * 8
    assert explore(space).symbol_transitions is None  # counted only when asked


ENUM = ("x=a", "x=b", "x=c", "go")


def _brute_force(m: Machine, codes: list[int], space: StateSpace) -> int:
    total = 0
    for code in codes:
        state, _vals = space.show(code)
        for x in symbols(m.inputs):
            total += len(reactions(m, str(state), x))
    return total


@settings(max_examples=150, deadline=None)
@given(machines(inputs=ENUM, outputs=("y",), max_states=4))
def test_symbol_count_is_the_brute_force_count(m: Machine) -> None:
    space = StateSpace(m)
    s = explore(space, vector=False, count_symbols=True)
    assert s.complete
    assert s.symbol_transitions == _brute_force(m, list(s.states), space)
    v = explore(space, vector=True, count_symbols=True)
    assert v.symbol_transitions == s.symbol_transitions
