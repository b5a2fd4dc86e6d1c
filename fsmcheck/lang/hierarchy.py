"""Hierarchical state machines, and their meaning as one flat :class:`Machine`.

Lee & Seshia, "Hierarchical State Machines": a state may be *refined* by a machine of
its own (an OR-state), or by several *regions* that react together, synchronously, as
``compose`` composes machines (an AND-state); refinements nest to any depth. The
semantics, which docs/statecharts.md states with examples:

- In every reaction the active states react from the top down. A transition out of a
  refined state is *non-preemptive* by default: the refinement reacts first, in the same
  reaction, and the outputs of both are merged (the outer one's value wins for an
  enumerated output, its assignment for a variable both assign). A *preemptive*
  transition is tested first, and when it is taken the refinement does not react.
- When no transition of a refined state is enabled, it stays, and its refinement reacts.
  A region (refined or not) with no enabled transition has no reaction: like a member of
  a system, it blocks the reaction of the whole machine.
- Entering a refined state resets its refinement (to its initial state, at every depth);
  a *history* transition resumes it where it was left, at every depth.
- A final state of a region stays, silently; ``done`` in a guard of a refined state holds
  when every region of its refinement is in a final state (at the start of the reaction,
  like ``in(...)``).
- ``in(Region.state)`` in a guard reads the configuration at the start of the reaction.
- Regions of an AND-state are composed by :mod:`fsmcheck.compose`: an output of one
  drives the same-named inputs of the others in the same reaction, and feedback loops
  between regions get the constructiveness check of systems.

:func:`flatten_hierarchy` builds the flat machine, whose states are the reachable
*configurations*, named as the seed writes states: ``run.{Traffic: green, Ped: pedRed}``
(``run`` refined by the regions Traffic and Ped), ``normal.yellow`` (an OR-state), and
the memory of a state entered by history while it is not active: ``maintenance
H(normal.yellow)``.
"""

from __future__ import annotations

from collections import deque
from collections.abc import Iterable, Mapping
from dataclasses import dataclass, replace

from ..compose.build import make_system
from ..compose.flatten import flatten
from ..errors import Span
from ..model import expr as E
from ..model.machine import Assignment, Machine, ProductState, Transition, Variable
from ..model.rewrite import specialise
from ..model.signals import signal_of, split
from ..model.system import Member, System
from .lower_system import _not_constructive


@dataclass(frozen=True, slots=True)
class HTransition:
    """A transition of one region; ``in(...)`` and ``done`` are ``InState(state, region
    key)`` atoms of its guard."""

    source: str
    target: str
    guard: E.Expr
    outputs: frozenset[str] = frozenset()
    is_else: bool = False
    assignments: tuple[Assignment, ...] = ()
    line: int = 0
    span: Span | None = None
    history: bool = False
    preemptive: bool = False


@dataclass(frozen=True, slots=True)
class Region:
    """One sequential machine of the hierarchy: the top level, the body of an OR-state,
    or one region of an AND-state. ``key`` names it in ``in(key.state)`` and in
    configurations; keys are unique in a machine."""

    key: str
    states: tuple[str, ...]
    initial: tuple[str, ...]
    transitions: tuple[HTransition, ...]
    refinements: tuple[tuple[str, Refinement], ...] = ()
    finals: frozenset[str] = frozenset()
    variables: tuple[Variable, ...] = ()

    def refinement(self, state: str) -> Refinement | None:
        return dict(self.refinements).get(state)


@dataclass(frozen=True, slots=True)
class Refinement:
    """What refines a state: one region (``parallel`` False: an OR-state) or several
    that react together (an AND-state)."""

    regions: tuple[Region, ...]
    parallel: bool
    span: Span | None = None


@dataclass(frozen=True, slots=True)
class HierarchicalMachine:
    name: str
    inputs: tuple[str, ...]
    outputs: tuple[str, ...]
    top: Region
    stutter: bool = False
    span: Span | None = None


def regions_of(region: Region) -> Iterable[Region]:
    """``region`` and every region inside it, parents first."""
    yield region
    for _s, ref in region.refinements:
        for r in ref.regions:
            yield from regions_of(r)


@dataclass(frozen=True)
class Flattened:
    """The flat machine of a hierarchical one, and for each of its states the active
    state of every active region (by region key)."""

    machine: Machine
    active: Mapping[str, Mapping[str, str]]
    source: HierarchicalMachine | None = None  # what was flattened (for pictures)

    def states_where(self, key: str, state: str) -> list[str]:
        """The flat states (configurations) in which region ``key`` is in ``state``."""
        return [s for s in self.machine.states if self.active[s].get(key) == state]

    def atom(self, key: str, state: str) -> E.Expr:
        """``in(key.state)`` over the flat machine's states."""
        return E.disj(*(E.InState(s) for s in self.states_where(key, state)))


class HierarchyError(Exception):
    """The regions of an AND-state cannot be composed, or form a feedback loop that is
    not constructive (found while flattening; ``span`` is the refinement's)."""

    def __init__(self, message: str, span: Span | None):
        super().__init__(message)
        self.span = span


def flatten_hierarchy(h: HierarchicalMachine) -> Flattened:
    """The flat machine of ``h`` (its reachable configurations; see the module text).

    Raises
    ------
    HierarchyError
        When the regions of an AND-state cannot be composed, or have a feedback loop
        that is not constructive.
    """
    order = {s: i for i, s in enumerate((*h.inputs, *h.outputs))}
    level = _flatten_region(h.top, order)
    m = level.machine
    for t in m.transitions:  # every `in(...)` is inside the top region
        assert not any(isinstance(x, E.InState) for x in E.walk(t.guard)), t
    machine = Machine(h.name, h.inputs, h.outputs, m.states, m.initial, m.transitions,
                      h.stutter, m.variables, h.span)
    return Flattened(machine, level.active, h)


# -- one level ---------------------------------------------------------------------------


@dataclass(frozen=True)
class _Level:
    """The flat machine of a region or a refinement, its configurations' active states,
    and the keys of the regions inside it (whose ``in(...)`` atoms it decides)."""

    machine: Machine
    active: dict[str, dict[str, str]]
    keys: frozenset[str]


# A configuration of one region: its state, the state of that state's refinement (a
# flat state of the refinement's level, None for an unrefined state), and the memories
# of the states entered by history, in order (None while the state is active, "" before
# its first visit when its refinement has several initial states).
_Config = tuple[str, str | None, tuple[str | None, ...]]


def _resolve_states(e: E.Expr, active: Mapping[str, str], keys: frozenset[str]) -> E.Expr:
    """``e`` with the ``in(...)`` atoms of the regions ``keys`` decided by ``active``."""
    if isinstance(e, E.InState):
        if e.member in keys:
            return E.Const(active.get(e.member) == e.state)
        return e
    if isinstance(e, E.Not):
        return E.negate(_resolve_states(e.arg, active, keys))
    if isinstance(e, (E.And, E.Or)):
        args = [_resolve_states(a, active, keys) for a in e.args]
        return E.conj(*args) if isinstance(e, E.And) else E.disj(*args)
    if isinstance(e, E.Compare):
        return specialise(E.Compare(e.op, _resolve_states(e.left, active, keys),
                                    _resolve_states(e.right, active, keys)), {}, {})
    return e


def _resolve_else(transitions: tuple[HTransition, ...]) -> tuple[HTransition, ...]:
    """``else`` as the complement of the other guards leaving its source."""
    return tuple(
        replace(t, guard=E.negate(E.disj(*(u.guard for u in transitions
                                            if u.source == t.source and not u.is_else))))
        if t.is_else else t for t in transitions)


def _merge_outputs(inner: frozenset[str], outer: frozenset[str]) -> frozenset[str]:
    """Both levels' outputs; an enumerated output that the outer level emits has the
    outer level's value."""
    valued = {signal_of(o) for o in outer if split(o) is not None}
    return outer | {o for o in inner if split(o) is None or signal_of(o) not in valued}


def _merge_assignments(inner: tuple[Assignment, ...],
                       outer: tuple[Assignment, ...]) -> tuple[Assignment, ...]:
    mine = {a.name for a in outer}
    return (*(a for a in inner if a.name not in mine), *outer)


def _ordered(names: Iterable[str], order: Mapping[str, int]) -> tuple[str, ...]:
    return tuple(sorted(set(names), key=lambda n: (order.get(n, len(order)), n)))


# One way a region can react: guard, outputs, assignments, target configuration, and the
# flat transitions / region transitions taken (for line numbers).
_Reaction = tuple[E.Expr, frozenset[str], tuple[Assignment, ...], _Config,
                  tuple[Transition | HTransition, ...]]


class _RegionFlattener:
    def __init__(self, region: Region, order: Mapping[str, int]):
        self.region = region
        self.children = {s: _flatten_refinement(ref, order) for s, ref in region.refinements}
        self.transitions = _resolve_else(region.transitions)
        self.keeps = tuple(dict.fromkeys(t.target for t in self.transitions
                                         if t.history and t.target in self.children))
        self.order = order

    def fresh_memories(self) -> list[str | None]:
        out: list[str | None] = []
        for k in self.keeps:
            initial = self.children[k].machine.initial
            out.append(initial[0] if len(initial) == 1 else "")
        return out

    def initial(self) -> list[_Config]:
        out: list[_Config] = []
        for s in self.region.initial:
            mem = self.fresh_memories()
            if s in self.keeps:
                mem[self.keeps.index(s)] = None
            child = self.children.get(s)
            for sub in (child.machine.initial if child else (None,)):
                out.append((s, sub, tuple(mem)))
        return out

    def name(self, c: _Config) -> str:
        s, sub, mem = c
        text = s if sub is None else f"{s}.{sub}"
        for k, m in zip(self.keeps, mem, strict=True):
            if m:
                text += f" H({k}.{m})"
        return text

    def active(self, c: _Config) -> dict[str, str]:
        s, sub, _mem = c
        out = {self.region.key: s}
        if sub is not None:
            out.update(self.children[s].active[sub])
        return out

    def enter(self, t: HTransition, c: _Config, left: str | None) -> list[_Config]:
        """The configurations ``t`` leads to from ``c``, the refinement of the source
        left in state ``left``."""
        s, _sub, memories = c
        mem = list(memories)
        if s in self.keeps:
            mem[self.keeps.index(s)] = left
        child = self.children.get(t.target)
        if child is None:
            return [(t.target, None, tuple(mem))]
        subs: tuple[str, ...] = child.machine.initial
        if t.target in self.keeps:
            i = self.keeps.index(t.target)
            kept = mem[i]
            if t.history and kept:
                subs = (kept,)
            mem[i] = None
        return [(t.target, sub, tuple(mem)) for sub in subs]

    def reactions(self, c: _Config) -> list[_Reaction]:
        s, sub, mem = c
        own = [t for t in self.transitions if t.source == s]
        if s in self.region.finals:  # a final state stays, silently
            return [(E.TRUE, frozenset(), (), c, ())]
        child = self.children.get(s)
        if child is None or sub is None:
            return [(t.guard, t.outputs, t.assignments, target, (t,))
                    for t in own for target in self.enter(t, c, None)]
        out: list[_Reaction] = []
        preemptive = [t for t in own if t.preemptive]
        others = [t for t in own if not t.preemptive]
        for t in preemptive:  # the refinement does not react
            out.extend((t.guard, t.outputs, t.assignments, target, (t,))
                       for target in self.enter(t, c, sub))
        not_preempted = E.negate(E.disj(*(t.guard for t in preemptive)))
        stays = E.negate(E.disj(*(t.guard for t in others)))
        for ct in child.machine.transitions_from(sub):
            for t in others:
                for target in self.enter(t, c, ct.target):
                    out.append((E.conj(not_preempted, ct.guard, t.guard),
                                _merge_outputs(ct.outputs, t.outputs),
                                _merge_assignments(ct.assignments, t.assignments),
                                target, (t, ct)))
            out.append((E.conj(not_preempted, ct.guard, stays), ct.outputs,
                        ct.assignments, (s, ct.target, mem), (ct,)))
        return out

    def level(self) -> _Level:
        keys = frozenset({self.region.key}.union(*(c.keys for c in self.children.values())))
        names: dict[_Config, str] = {}
        active: dict[str, dict[str, str]] = {}
        queue: deque[_Config] = deque()

        def visit(c: _Config) -> str:
            if c not in names:
                names[c] = self.name(c)
                active[names[c]] = self.active(c)
                queue.append(c)
            return names[c]

        initial = [visit(c) for c in self.initial()]
        transitions: list[Transition] = []
        while queue:
            c = queue.popleft()
            source = names[c]
            for guard, outputs, assigns, target, taken in self.reactions(c):
                g = _resolve_states(guard, active[source], keys)
                if g == E.FALSE:
                    continue
                first = taken[0] if taken else None
                origin = tuple((self.region.key, x.line) for x in taken if x.line)
                transitions.append(Transition(
                    source, visit(target), g, outputs, False, assigns,
                    first.line if first else 0, first.span if first else None, origin))
        reads = [x for t in transitions for x in E.signals_of(t.guard)]
        emits = [o for t in transitions for o in t.outputs]
        variables = (*self.region.variables,
                     *(v for ch in self.children.values() for v in ch.machine.variables))
        machine = Machine(self.region.key, _ordered(reads, self.order),
                          _ordered(emits, self.order), tuple(active), tuple(initial),
                          tuple(transitions), False, variables)
        return _Level(machine, active, keys)


def _flatten_region(region: Region, order: Mapping[str, int]) -> _Level:
    return _RegionFlattener(region, order).level()


def _flatten_refinement(ref: Refinement, order: Mapping[str, int]) -> _Level:
    levels = [_flatten_region(r, order) for r in ref.regions]
    if not ref.parallel:
        return levels[0]
    members = tuple(Member(r.key, lv.machine, None)
                    for r, lv in zip(ref.regions, levels, strict=True))
    try:
        system = make_system("{" + ", ".join(r.key for r in ref.regions) + "}", members)
    except ValueError as err:
        raise HierarchyError(str(err), ref.span) from None
    if system.cycles:
        _check_constructive(system, ref.span)
    product = flatten(system)
    keys = frozenset().union(*(lv.keys for lv in levels))
    by_key = {r.key: lv for r, lv in zip(ref.regions, levels, strict=True)}
    names: dict[str, str] = {}
    active: dict[str, dict[str, str]] = {}
    for ps in product.states:
        assert isinstance(ps, ProductState)
        parts = ps.parts
        names[ps] = "{" + ", ".join(f"{k}: {s}" for k, s in parts) + "}"
        active[names[ps]] = {k: v for key, s in parts for k, v in by_key[key].active[s].items()}
    transitions = []
    for t in product.transitions:
        source = names[t.source]
        g = _resolve_states(t.guard, active[source], keys)
        if g != E.FALSE:
            transitions.append(replace(t, source=source, target=names[t.target], guard=g))
    machine = Machine(product.name, product.inputs, product.outputs,
                      tuple(names[s] for s in product.states),
                      tuple(names[s] for s in product.initial), tuple(transitions), False,
                      product.variables)
    return _Level(machine, active, keys)


def _check_constructive(system: System, span: Span | None) -> None:
    """Reject a feedback loop between regions as a system's would be rejected."""
    for m in system.members:
        if any(isinstance(x, E.InState) for t in m.machine.transitions
               for x in E.walk(t.guard)):
            raise HierarchyError(
                f"regions {', '.join(x.name for x in system.members)} form a feedback loop "
                f"({'; '.join(system.cycles)}) and region {m.name} reads 'in(...)' of "
                "another: such a loop cannot be decided", span)
    problem = _not_constructive(system)
    if problem is not None:
        raise HierarchyError(problem, span)
