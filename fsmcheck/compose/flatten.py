"""A system as one :class:`~fsmcheck.model.machine.Machine`: the product, flattened.

This is how "a system is a machine everywhere" holds: simulation, rendering, refinement
and composing again all take the flattened machine. Its states are
:class:`~fsmcheck.model.machine.ProductState` (one state per member), its variables are
called ``Member.name``, and a transition is one transition of every member (synchronous)
or of one member (async), with the internal signals replaced by what the members
upstream emit, so the guards read system inputs and variables only.

Flattening enumerates every combination of member states, so it is for systems of a
size one would look at; the state-space engine (:mod:`fsmcheck.engine`) explores
systems without flattening them.
"""

from __future__ import annotations

import itertools
from collections.abc import Iterator

from ..model import expr as E
from ..model.machine import (
    Assignment,
    Machine,
    ProductState,
    Transition,
    member_transitions,
)
from ..model.rewrite import specialise
from ..model.system import Member, System


def _var_names(m: Member) -> dict[str, str]:
    return {v.name: f"{m.name}.{v.name}" for v in m.machine.variables}


def flatten(system: System) -> Machine:
    """The flattened product machine of ``system``.

    A system with a feedback loop has no static cascade order: it is flattened from its
    explored reachable part instead (see :func:`_flatten_explored`).
    """
    members = system.members
    if system.cycles:
        return _flatten_explored(system)
    internal = system.internal
    hidden = system.hidden
    renames = [_var_names(m) for m in members]
    variables = system.variables
    states: list[ProductState] = []
    index: dict[tuple[str, ...], ProductState] = {}
    for combo in itertools.product(*(m.machine.states for m in members)):
        ps = ProductState(tuple((m.name, s) for m, s in zip(members, combo, strict=True)))
        states.append(ps)
        index[combo] = ps
    initial = [index[c] for c in itertools.product(*(m.machine.initial for m in members))]

    transitions: list[Transition] = []
    for combo in itertools.product(*(m.machine.states for m in members)):
        source = index[combo]
        parts = (_async_parts(system, combo, renames) if system.asynchronous
                 else _sync_parts(system, combo, renames, internal))
        for guard, chosen, assigns in parts:
            target = index[tuple(t.target if t is not None else s
                                 for t, s in zip(chosen, combo, strict=True))]
            outs = frozenset().union(*(t.outputs for t in chosen if t is not None))
            origin = tuple((m.name, t.line) for m, t in zip(members, chosen, strict=True)
                           if t is not None)
            real = [line for _m, line in origin if line]
            transitions.append(Transition(source, target, guard, outs - hidden, False,
                                          assigns, real[0] if real else 0, None, origin))
    return Machine(system.name, system.inputs, system.outputs, tuple(states),
                   tuple(initial), tuple(transitions), False, variables, system.span)


Part = tuple[E.Expr, list[Transition | None], tuple[Assignment, ...]]


def _assignments(t: Transition, member: Member, rename: dict[str, str],
                 signals: dict[str, bool]) -> list[Assignment]:
    return [Assignment(rename[a.name], specialise(a.expr, signals, rename))
            for a in t.assignments]


def _sync_parts(system: System, combo: tuple[str, ...], renames: list[dict[str, str]],
                internal: frozenset[str]) -> Iterator[Part]:
    members = system.members
    n = len(members)

    def go(k: int, signals: dict[str, bool], guards: list[E.Expr],
           chosen: list[Transition | None], assigns: list[Assignment]) -> Iterator[Part]:
        if k == n:
            yield E.conj(*guards), list(chosen), tuple(assigns)
            return
        i = system.order[k]
        m = members[i]
        for t in member_transitions(m.machine, combo[i]):
            g = specialise(t.guard, signals, renames[i])
            if g == E.FALSE:
                continue
            emitted = dict(signals)
            for o in m.machine.outputs:
                if o in internal:
                    emitted[o] = o in t.outputs
            chosen[i] = t
            yield from go(k + 1, emitted, [*guards, g], chosen,
                          [*assigns, *_assignments(t, m, renames[i], signals)])
        chosen[i] = None

    yield from go(0, {}, [], [None] * n, [])


def _async_parts(system: System, combo: tuple[str, ...],
                 renames: list[dict[str, str]]) -> Iterator[Part]:
    # Interleaving (the seed's later chapters): one member, chosen non-deterministically,
    # reacts to the input; the others stay where they are and do not see it.
    for i, m in enumerate(system.members):
        for t in member_transitions(m.machine, combo[i]):
            chosen: list[Transition | None] = [None] * len(system.members)
            chosen[i] = t
            yield (specialise(t.guard, {}, renames[i]), chosen,
                   tuple(_assignments(t, m, renames[i], {})))


def _flatten_explored(system: System) -> Machine:
    """The product of a system with feedback, from the engine's constructive reactions.

    Every reachable (modes, valuation) contributes one transition per reaction, guarded
    by its valuation (``Member.x == v``) and by its input cube; assignments are the
    members' own, with the loop signals replaced by their resolved values, so that a
    range violation stays a violation.
    """
    from ..engine.model import StateSpace  # the engine builds on this module
    from ..engine.search import explore

    space = StateSpace(system)
    search = explore(space, stop_on_violation=False)
    members = system.members
    renames = [_var_names(m) for m in members]
    variables = system.variables
    states = [ProductState(tuple((m.name, s) for m, s in zip(members, combo, strict=True)))
              for combo in itertools.product(*(m.machine.states for m in members))]
    by_modes = {tuple(p for _m, p in s.parts): s for s in states}
    initial = tuple(dict.fromkeys(space.show(c)[0] for c in space.initial()))
    transitions: dict[tuple[object, ...], Transition] = {}
    for code in search.states:
        source, vals = space.show(code)
        at = [E.Compare("==", E.Var(k), E.Const(v) if isinstance(v, bool) else E.IntLit(v))
              for k, v in vals]
        for e in space.edges(code):
            cube = [E.Signal(s) if e.value >> space.bits[s] & 1 else E.Not(E.Signal(s))
                    for s in space.inputs if e.care >> space.bits[s] & 1]
            present = space.symbol(e.value & e.care)
            assigns: list[Assignment] = []
            targets = []
            for m, r, rename in zip(members, e.choice, renames, strict=True):
                assert r is not None
                t = r.transition
                targets.append(t.target)
                known = {i: i in present for i in m.machine.inputs}
                assigns.extend(Assignment(rename[a.name], specialise(a.expr, known, rename))
                               for a in t.assignments)
            tr = Transition(source, by_modes[tuple(targets)], E.conj(*at, *cube),
                            frozenset(space.symbol(e.outputs & space.visible_mask)), False,
                            tuple(assigns), 0, None,
                            tuple((m.name, r.transition.line) for m, r in
                                  zip(members, e.choice, strict=True) if r is not None))
            transitions.setdefault((tr.source, tr.target, tr.guard, tr.outputs,
                                    tr.assignments), tr)
    return Machine(system.name, system.inputs, system.outputs, tuple(states), initial,
                   tuple(transitions.values()), False, variables, system.span)
