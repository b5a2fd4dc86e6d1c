"""Replaying a trace of a system through the plain simulator, member by member.

Every counterexample the engine finds for a system passes through
:func:`is_system_trace` before it is reported: each member's part of each step must be
a reaction the simulator (:func:`fsmcheck.analyses.simulate.reactions`) allows, with the
internal signals as the other members emit them.
"""

from __future__ import annotations

import itertools
from collections.abc import Iterator

from ..model.machine import ProductState, Symbol
from ..model.system import System
from ..model.trace import Trace, Valuation, format_symbol
from .simulate import Reaction, reactions


def _split(system: System, state: str, vals: Valuation) -> list[tuple[str, Valuation]] | None:
    if not isinstance(state, ProductState):
        return None
    modes = dict(state.parts)
    if sorted(modes) != sorted(m.name for m in system.members):
        return None
    by_name = dict(vals)
    out: list[tuple[str, Valuation]] = []
    for m in system.members:
        try:
            own = tuple((v.name, by_name[f"{m.name}.{v.name}"]) for v in m.machine.variables)
        except KeyError:
            return None
        out.append((modes[m.name], own))
    return out


def _sync_choices(system: System, here: list[tuple[str, Valuation]], symbol: Symbol,
                  cyclic: bool) -> Iterator[tuple[Reaction | None, ...]]:
    """Every combination of member reactions to ``symbol`` in which each member sees the
    internal signals the chosen reactions of the others emit."""
    members = system.members
    internal = system.internal
    if cyclic:
        # A feedback loop: guess the internal signals, keep the guesses that the
        # members' reactions confirm (every constructive answer is among them).
        names = sorted(internal)
        for k in range(len(names) + 1):
            for guess in itertools.combinations(names, k):
                g = frozenset(guess)
                per_member = [reactions(m.machine, mode, (symbol | g) & frozenset(
                    m.machine.inputs), vals) for m, (mode, vals) in zip(members, here,
                                                                        strict=True)]
                for combo in itertools.product(*per_member):
                    emitted = frozenset().union(*(r.output for r in combo)) & internal
                    if emitted == g:
                        yield combo
        return

    def go(k: int, emitted: frozenset[str],
           chosen: dict[int, Reaction]) -> Iterator[tuple[Reaction | None, ...]]:
        if k == len(members):
            yield tuple(chosen[i] for i in range(len(members)))
            return
        i = system.order[k]
        m = members[i].machine
        mine = (symbol | emitted) & frozenset(m.inputs)
        mode, vals = here[i]
        for r in reactions(m, mode, mine, vals):
            chosen[i] = r
            yield from go(k + 1, emitted | (r.output & internal), chosen)
        chosen.pop(i, None)

    yield from go(0, frozenset(), {})


def is_system_trace(system: System, trace: Trace) -> str | None:
    """None if ``trace`` is a trace of ``system``, else the reason it is not.

    A trace that ends ``blocked`` by a range violation must end with a reaction whose
    assignments do leave a range.
    """
    cyclic = not system.asynchronous and bool(system.cycles)
    states = [s.state for s in trace.steps] + [trace.final]
    vals = [s.vars for s in trace.steps] + [trace.final_vars]
    parts = [_split(system, s, v) for s, v in zip(states, vals, strict=True)]
    if any(p is None for p in parts):
        return "a state or valuation does not name every member of the system"
    first = parts[0]
    assert first is not None
    for m, (mode, v) in zip(system.members, first, strict=True):
        if mode not in m.machine.initial:
            return f"step 0: {mode} is not an initial state of {m.name}"
        if v != tuple((x.name, x.initial) for x in m.machine.variables):
            return f"step 0: the variables of {m.name} do not start at their initial values"
    for i, step in enumerate(trace.steps):
        here, there = parts[i], parts[i + 1]
        assert here is not None and there is not None
        if not any(_matches(system, c, here, there, step.output)
                   for c in _choices(system, here, step.input, cyclic)):
            return (f"step {i}: {step.state} on {format_symbol(step.input)} cannot give "
                    f"{format_symbol(step.output)} and {states[i + 1]}")
    if trace.blocked is not None:
        last = parts[-1]
        assert last is not None
        if not any(any(r is not None and r.violation for r in c)
                   for c in _choices(system, last, trace.blocked.input, cyclic)):
            return f"step {len(trace.steps)}: no reaction there leaves a variable's range"
    return None


def _choices(system: System, here: list[tuple[str, Valuation]], symbol: Symbol,
             cyclic: bool) -> Iterator[tuple[Reaction | None, ...]]:
    if not system.asynchronous:
        yield from _sync_choices(system, here, symbol, cyclic)
        return
    for i, m in enumerate(system.members):
        mode, vals = here[i]
        for r in reactions(m.machine, mode, symbol & frozenset(m.machine.inputs), vals):
            yield tuple(r if j == i else None for j in range(len(system.members)))


def _matches(system: System, choice: tuple[Reaction | None, ...],
             here: list[tuple[str, Valuation]], there: list[tuple[str, Valuation]],
             output: Symbol) -> bool:
    emitted: frozenset[str] = frozenset()
    for r, before, after in zip(choice, here, there, strict=True):
        if r is None:  # async: a member that does not react stays where it is
            if before != after:
                return False
            continue
        if r.violation is not None or (r.target, r.valuation) != after:
            return False
        emitted |= r.output
    return emitted - system.hidden == output
