"""z3 against brute force: determinacy and receptiveness of small random machines.

Brute force follows the seed's definitions literally: enumerate all 2^n input symbols,
evaluate every guard with ``holds``, count the enabled transitions (on ``absent`` a
``stutter`` machine has exactly one reaction, the stuttering one).
"""

from __future__ import annotations

from collections.abc import Callable

from hypothesis import given, settings

from fsmcheck.analyses.determinacy import (
    check_deterministic,
    check_receptive,
    find_nondeterminism,
    find_unreceptive,
)
from fsmcheck.model.expr import holds
from fsmcheck.model.machine import Machine, Symbol

from ..random_machines import all_symbols, machines


def enabled(machine: Machine, state: str, x: Symbol) -> list[int]:
    """Source lines of the transitions of ``state`` enabled on ``x``, by evaluation."""
    return [t.line for t in machine.transitions if t.source == state and holds(t.guard, x)]


def stutters(machine: Machine, x: Symbol) -> bool:
    return machine.stutter and not x


def overlapping_pairs(machine: Machine) -> set[tuple[str, int, int]]:
    """(state, line, line) for every two transitions some input symbol enables together."""
    pairs = set()
    for s in machine.states:
        for x in all_symbols(machine.inputs):
            if stutters(machine, x):
                continue
            lines = enabled(machine, s, x)
            pairs |= {(s, a, b) for i, a in enumerate(lines) for b in lines[i + 1:]}
    return pairs


def unreceptive_states(machine: Machine) -> set[str]:
    return {s for s in machine.states for x in all_symbols(machine.inputs)
            if not stutters(machine, x) and not enabled(machine, s, x)}


@settings(max_examples=300)
@given(machines())
def test_determinacy_agrees_with_brute_force(m: Machine) -> None:
    pairs = overlapping_pairs(m)
    result = check_deterministic(m)
    assert result.holds == (not pairs and len(m.initial) == 1)
    witnesses = find_nondeterminism(m)
    reported = set()
    for w in witnesses:
        if w.state is None:  # several initial states
            assert w.initial == m.initial and len(m.initial) > 1
            continue
        a, b = w.transitions
        # Genuine: both named transitions leave the state and are enabled on the input.
        lines = enabled(m, w.state, w.input)
        assert a in lines and b in lines, (w, lines)
        assert not stutters(m, w.input)
        assert w.input <= set(m.inputs)
        reported.add((w.state, a, b))
    # Complete: every overlapping pair (hence every offending state) is reported, once.
    assert reported == pairs
    assert len([w for w in witnesses if w.state is not None]) == len(pairs)
    assert sum(w.state is None for w in witnesses) == (len(m.initial) > 1)
    assert set(result.witnesses) == set(witnesses)


@settings(max_examples=300)
@given(machines())
def test_receptiveness_agrees_with_brute_force(m: Machine) -> None:
    bad = unreceptive_states(m)
    result = check_receptive(m)
    assert result.holds == (not bad)
    witnesses = find_unreceptive(m)
    for w in witnesses:
        assert w.state is not None and w.transitions == ()
        # Genuine: nothing is enabled there, and it is not the stuttering absent.
        assert enabled(m, w.state, w.input) == [], w
        assert not stutters(m, w.input)
    # Complete: one witness for every state that is not receptive.
    assert [w.state for w in witnesses] == [s for s in m.states if s in bad]
    assert set(result.witnesses) == set(witnesses)


@settings(max_examples=100)
@given(machines())
def test_witnesses_are_minimal(m: Machine) -> None:
    """No present signal of a witness can be dropped: it would still witness."""
    for w in find_nondeterminism(m):
        if w.state is None:
            continue
        a, b = w.transitions
        for sig in w.input:
            fewer = w.input - {sig}
            lines = enabled(m, w.state, fewer)
            assert not (a in lines and b in lines and not stutters(m, fewer)), (w, sig)
    for w in find_unreceptive(m):
        assert w.state is not None
        for sig in w.input:
            fewer = w.input - {sig}
            assert enabled(m, w.state, fewer) or stutters(m, fewer), (w, sig)


def canonical(machine: Machine, wanted: Callable[[Symbol], bool]) -> Symbol:
    """The witness fsmcheck promises: signals decided in declaration order, each absent
    whenever some wanted symbol agrees with the decisions so far (brute force)."""
    symbols = [x for x in all_symbols(machine.inputs) if wanted(x)]
    present: set[str] = set()
    for k, sig in enumerate(machine.inputs):
        decided = machine.inputs[:k]

        def agrees(x: Symbol, with_sig: bool, decided: tuple[str, ...] = decided,
                   sig: str = sig) -> bool:
            return (all((d in x) == (d in present) for d in decided)
                    and (sig in x) == with_sig)

        if not any(agrees(x, False) for x in symbols):
            present.add(sig)
    return frozenset(present)


def overlap_at(m: Machine, state: str, a: int, b: int) -> Callable[[Symbol], bool]:
    return lambda x: not stutters(m, x) and {a, b} <= set(enabled(m, state, x))


def gap_at(m: Machine, state: str) -> Callable[[Symbol], bool]:
    return lambda x: not stutters(m, x) and not enabled(m, state, x)


@settings(max_examples=300)
@given(machines())
def test_witnesses_are_canonical(m: Machine) -> None:
    """The witness depends only on the machine, never on which model z3 found first."""
    for w in find_nondeterminism(m):
        if w.state is not None:
            a, b = w.transitions
            assert w.input == canonical(m, overlap_at(m, w.state, a, b))
    for w in find_unreceptive(m):
        assert w.state is not None
        assert w.input == canonical(m, gap_at(m, w.state))
