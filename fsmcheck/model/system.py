"""Systems: machines composed synchronously (cascade) or by interleaving.

A :class:`System` is a list of members (machine instances with renamed signals) and the
signals it hides. In the synchronous composition every member reacts in every step, and
an output of one member drives every same-named input of the others in the same
reaction; the members react in :attr:`System.order`, the order of the instantaneous
dependencies. In the interleaving (``async``) composition one member reacts per step.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field, replace

from ..errors import Span
from . import expr as E
from .machine import Assignment, Machine, Transition, Variable
from .signals import groups, split, value_text, values_of


@dataclass(frozen=True, slots=True)
class Member:
    """One instance in a system: ``name = Machine(old -> new, ...)``.

    ``machine`` is the instance with its signals already renamed; its ``name`` is the
    member's name. When the member is itself a system, ``machine`` is its flattened
    product and ``system`` the system with the same renaming (what a picture draws as
    nested blocks; None for a plain machine).
    """

    name: str
    machine: Machine
    span: Span | None = field(default=None, compare=False, hash=False)
    system: System | None = field(default=None, compare=False, hash=False, repr=False)


@dataclass(frozen=True, slots=True)
class System:
    """A composition of members; build it with :func:`fsmcheck.compose.build.make_system`."""

    name: str
    members: tuple[Member, ...]
    hidden: frozenset[str] = frozenset()
    asynchronous: bool = False
    order: tuple[int, ...] = ()  # member indices, every dependency going forward
    span: Span | None = field(default=None, compare=False, hash=False)
    # Feedback loops (named, see `describe_cycle`): their signals are resolved by a
    # constructive fixed point in each reaction instead of by the order.
    cycles: tuple[str, ...] = ()

    @property
    def driver(self) -> dict[str, int]:
        """Signal -> the index of the member that emits it."""
        return {o: i for i, m in enumerate(self.members) for o in m.machine.outputs}

    @property
    def inputs(self) -> tuple[str, ...]:
        """Inputs of members that no member drives, in order of first appearance."""
        drv = self.driver if not self.asynchronous else {}
        seen: dict[str, None] = {}
        for m in self.members:
            for i in m.machine.inputs:
                if i not in drv:
                    seen.setdefault(i)
        return tuple(seen)

    @property
    def outputs(self) -> tuple[str, ...]:
        """Every member's outputs, except the hidden ones."""
        return tuple(o for m in self.members for o in m.machine.outputs
                     if o not in self.hidden)

    @property
    def variables(self) -> tuple[Variable, ...]:
        """Every member's variables, named ``member.variable`` (as in the flattened
        machine and in the system's traces)."""
        return tuple(Variable(f"{m.name}.{v.name}", v.low, v.high, v.initial, v.is_bool)
                     for m in self.members for v in m.machine.variables)

    @property
    def internal(self) -> frozenset[str]:
        """Outputs that drive an input of another member in the same reaction."""
        if self.asynchronous:
            return frozenset()
        read = {i for m in self.members for i in m.machine.inputs}
        return frozenset(o for o in self.driver if o in read)


def rename_machine(machine: Machine, name: str, renames: Mapping[str, str]) -> Machine:
    """``machine`` with signals renamed (``old -> new``) and called ``name``.

    >>> from fsmcheck.model.expr import Signal
    >>> m = Machine.build("M", inputs=["a"], outputs=["b"], initial=["s"],
    ...                   transitions=[("s", "s", Signal("a"), ["b"])])
    >>> rename_machine(m, "N", {"b": "c"}).outputs
    ('c',)
    """
    def sig(n: str) -> str:
        return renames.get(n, n)

    def expr(e: E.Expr) -> E.Expr:
        if isinstance(e, E.Signal):
            return E.Signal(sig(e.name))
        if isinstance(e, (E.Not, E.Neg)):
            return type(e)(expr(e.arg))
        if isinstance(e, (E.And, E.Or)):
            return type(e)(tuple(expr(a) for a in e.args))
        if isinstance(e, (E.Arith, E.Compare)):
            return type(e)(e.op, expr(e.left), expr(e.right))  # type: ignore[arg-type]
        return e

    transitions = tuple(
        Transition(t.source, t.target, expr(t.guard), frozenset(sig(o) for o in t.outputs),
                   t.is_else, tuple(Assignment(a.name, expr(a.expr)) for a in t.assignments),
                   t.line, t.span)
        for t in machine.transitions)
    return Machine(name, tuple(sig(i) for i in machine.inputs),
                   tuple(sig(o) for o in machine.outputs), machine.states, machine.initial,
                   transitions, machine.stutter, machine.variables, machine.span)


def rename_system(system: System, name: str, renames: Mapping[str, str]) -> System | None:
    """``system`` with the signals of its interface renamed (``old -> new``) and called
    ``name``, as :func:`rename_machine` renames its flattened machine; None when a new
    name is one of its hidden signals (the renamed wire would meet that one)."""
    if system.hidden & set(renames.values()):
        return None
    members = tuple(replace(m, machine=rename_machine(m.machine, m.name, renames),
                            system=None if m.system is None
                            else rename_system(m.system, m.name, renames))
                    for m in system.members)
    return replace(system, name=name, members=members)


def without_inputs(machine: Machine, absent: frozenset[str]) -> Machine:
    """``machine`` with the inputs ``absent`` removed: every guard and assignment reads
    them as absent (for values of an enumerated input that its driver never emits)."""
    from .rewrite import specialise

    fixed = dict.fromkeys(absent, False)
    transitions = tuple(
        Transition(t.source, t.target, specialise(t.guard, fixed, {}), t.outputs, t.is_else,
                   tuple(Assignment(a.name, specialise(a.expr, fixed, {}))
                         for a in t.assignments), t.line, t.span, t.origin)
        for t in machine.transitions)
    return Machine(machine.name, tuple(i for i in machine.inputs if i not in absent),
                   machine.outputs, machine.states, machine.initial, transitions,
                   machine.stutter, machine.variables, machine.span)


def align_enumerations(members: tuple[Member, ...]
                       ) -> tuple[tuple[Member, ...], list[tuple[str, int | None]]]:
    """Connect enumerated signals of a synchronous composition as wholes.

    An output ``y : {p, q}`` of one member drives the input ``y`` of another, which may
    know more values (``y : {p, q, r}``): the values nobody emits are removed from the
    reader (it reads them as absent, as they are). A value the reader does not know, or
    a pure signal meeting an enumerated one, is a problem ``(message, member index)``.
    """
    problems: list[tuple[str, int | None]] = []
    emitted: dict[str, tuple[int, set[str] | None]] = {}  # signal -> (member, values)
    exact: set[str] = set()
    for i, m in enumerate(members):
        for o in m.machine.outputs:
            parts = split(o)
            sig = o if parts is None else parts[0]
            if o in exact:
                continue  # one name emitted twice: composition_problems says so
            exact.add(o)
            if sig in emitted and emitted[sig][0] != i:
                other = members[emitted[sig][0]].name
                problems.append((f"'{sig}' is an output of both {other} and {m.name}; "
                                 "rename one of them", i))
                continue
            if parts is None:
                emitted[sig] = (i, None)
            else:
                emitted.setdefault(sig, (i, set()))
                values = emitted[sig][1]
                if values is not None:
                    values.add(parts[1])
    out = list(members)
    for j, m in enumerate(members):
        dropped: set[str] = set()
        for sig, names in groups(m.machine.inputs).items():
            if sig not in emitted or emitted[sig][0] == j:
                continue
            i, values = emitted[sig]
            who = members[i].name
            if values is None:
                problems.append((f"'{sig}' is a pure output of {who} but an enumerated "
                                 f"input of {m.name}", j))
                continue
            known = set(values_of(names))
            for v in sorted(values - known):
                problems.append((f"{who} emits {sig} = {value_text(v)}, which is not a "
                                 f"value of the input '{sig}' of {m.name}", j))
            dropped |= {n for n, v in zip(names, values_of(names), strict=True)
                        if v not in values}
        for pure in m.machine.inputs:
            if split(pure) is None and pure in emitted and emitted[pure][1] is not None \
                    and emitted[pure][0] != j:
                problems.append((f"'{pure}' is an enumerated output of "
                                 f"{members[emitted[pure][0]].name} but a pure input of "
                                 f"{m.name}", j))
        if dropped:
            out[j] = replace(m, machine=without_inputs(m.machine, frozenset(dropped)))
    return tuple(out), problems


def reads(machine: Machine) -> frozenset[str]:
    """The inputs whose presence can change what ``machine`` does in a reaction.

    A ``stutter`` machine reads all of its inputs (it must know whether any is present).
    """
    if machine.stutter:
        return frozenset(machine.inputs)
    return frozenset().union(*(E.signals_of(t.guard) for t in machine.transitions))


def dependencies(members: tuple[Member, ...],
                 asynchronous: bool = False) -> list[tuple[int, int, str]]:
    """Instantaneous dependencies ``(emitter, reader, signal)`` between members."""
    if asynchronous:
        return []
    driver = {o: i for i, m in enumerate(members) for o in m.machine.outputs}
    out: list[tuple[int, int, str]] = []
    for j, m in enumerate(members):
        for s in sorted(reads(m.machine), key=m.machine.inputs.index):
            if s in driver:
                out.append((driver[s], j, s))
    return out


def describe_cycle(members: tuple[Member, ...], cycle: list[int],
                   deps: list[tuple[int, int, str]]) -> str:
    """``TrafficLight.sigG -> PedestrianLight.pedG -> TrafficLight``."""
    parts = []
    for k, i in enumerate(cycle):
        j = cycle[(k + 1) % len(cycle)]
        sig = next(s for a, b, s in deps if a == i and b == j)
        parts.append(f"{members[i].name}.{sig}")
    return " -> ".join([*parts, members[cycle[0]].name])


def composition_problems(members: tuple[Member, ...], hidden: frozenset[str],
                         asynchronous: bool) -> list[tuple[str, int | None]]:
    """What is wrong with composing ``members``: ``(message, member index or None)``.

    Cycles of instantaneous dependencies are not problems here (see
    :func:`fsmcheck.compose.build.feedback_cycles`).
    """
    problems: list[tuple[str, int | None]] = []
    names: dict[str, int] = {}
    for i, m in enumerate(members):
        if m.name in names:
            problems.append((f"two members are called '{m.name}'; name one of them: "
                             f"'other = {m.machine.name}(...)'", i))
        names.setdefault(m.name, i)
    emitter: dict[str, int] = {}
    for i, m in enumerate(members):
        for o in m.machine.outputs:
            if o in emitter:
                problems.append((f"'{o}' is an output of both {members[emitter[o]].name} and "
                                 f"{m.name}; rename one of them", i))
            emitter.setdefault(o, i)
    if asynchronous:
        for i, m in enumerate(members):
            for s in m.machine.inputs:
                if s in emitter and emitter[s] != i:
                    problems.append((f"in an async composition outputs do not drive "
                                     f"inputs, but '{s}' is an output of "
                                     f"{members[emitter[s]].name} and an input of {m.name}",
                                     i))
    for h in sorted(hidden - set(emitter)):
        problems.append((f"cannot hide '{h}': it is not an output of any member", None))
    return problems
