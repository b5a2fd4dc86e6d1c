"""Minimisation: the quotient of a machine's reachable part by bisimilarity.

Examples
--------
>>> from fsmcheck.lang.loader import load_text
>>> m = load_text('''machine Twice {
...   input t
...   output on
...   initial a
...   a -> b when t / on
...   a -> a else
...   b -> a when t / on
...   b -> b else
... }''').machine("Twice")
>>> r = minimise(m)
>>> r.classes
(('a', 'b'),)
>>> r.machine.states
('a',)
"""

from __future__ import annotations

from dataclasses import dataclass

from ..engine.limits import Budget, Limits, as_budget
from ..model import expr as E
from ..model.machine import Machine, Transition, resolve_else
from .partition import bisimulation_blocks
from .refinement import CubeTable, require_pure


@dataclass(frozen=True, slots=True)
class Minimised:
    """The quotient machine, and the states of the original each of its states stands
    for (unreachable states are dropped and listed in ``unreachable``)."""

    machine: Machine
    classes: tuple[tuple[str, ...], ...]
    unreachable: tuple[str, ...]


def minimise(machine: Machine, limits: Limits | Budget | None = None) -> Minimised:
    """The quotient of ``machine``'s reachable part by bisimilarity.

    Each state of the quotient is named after the first state (in declaration order) of
    its class, and has that state's transitions, retargeted to classes; for a
    deterministic machine this is the minimal machine with the same behaviors.

    Raises
    ------
    LimitReached
        When a limit (by default the current ones) stops the search of the reachable
        part or the partition refinement.
    """
    require_pure(machine, "minimisation")
    budget = as_budget(limits)
    t = CubeTable(machine, machine.inputs)
    seen = t.reachable(budget)
    reach = sorted(seen)
    local = {s: i for i, s in enumerate(reach)}
    block = bisimulation_blocks([t], [(0, s) for s in reach], budget)
    classes: dict[int, list[str]] = {}
    for s in reach:
        classes.setdefault(block[local[s]], []).append(t.states[s])
    rep = {name: members[0] for members in classes.values() for name in members}
    out: list[Transition] = []
    for members in classes.values():
        r = members[0]
        kept: set[tuple[str, E.Expr, frozenset[str], bool]] = set()
        for tr in machine.transitions_from(r):
            if tr.target not in rep:
                continue  # never enabled: its target would be reachable otherwise
            key = (rep[tr.target], tr.guard, tr.outputs, tr.is_else)
            if key in kept and not tr.is_else:
                continue
            kept.add(key)
            out.append(Transition(r, rep[tr.target], tr.guard, tr.outputs, tr.is_else,
                                  tr.assignments, tr.line, tr.span))
    states = tuple(members[0] for members in classes.values())
    order = {s: i for i, s in enumerate(machine.states)}
    states = tuple(sorted(states, key=order.__getitem__))
    initial = tuple(dict.fromkeys(rep[s] for s in machine.initial))
    by_state = sorted(out, key=lambda tr: order[tr.source])
    quotient = Machine(machine.name, machine.inputs, machine.outputs, states, initial,
                       resolve_else(by_state), machine.stutter, (), machine.span)
    ordered = tuple(sorted((tuple(m) for m in classes.values()), key=lambda c: order[c[0]]))
    unreachable = tuple(s for s in machine.states if s not in rep)
    return Minimised(quotient, ordered, unreachable)


__all__ = ["Minimised", "minimise"]
