"""``system`` blocks to :class:`~fsmcheck.model.system.System`: members resolved,
signals renamed, the composition validated, the checks lowered; errors located.

A system is a machine everywhere else: :class:`Machines` is the mapping a
:class:`~fsmcheck.lang.loader.Spec` exposes, in which a system's name gives its
flattened product machine (built the first time it is asked for).
"""

from __future__ import annotations

from collections.abc import Iterator, Mapping

from ..compose.build import make_system
from ..compose.flatten import flatten
from ..errors import Diagnostic, did_you_mean
from ..model.machine import Machine, Variable
from ..model.signals import groups, signal_of, split, valued
from ..model.system import (
    Member,
    System,
    align_enumerations,
    composition_problems,
    rename_machine,
    rename_system,
)
from .ast import SystemAst
from .lower import CheckSpec, _Errors, _lower_check, make_scope, with_fairness


class Machines(Mapping[str, Machine]):
    """Machines by name, systems included as their flattened machines (lazily)."""

    def __init__(self, plain: Mapping[str, Machine], systems: Mapping[str, System]):
        self._plain = dict(plain)
        self._systems = dict(systems)
        self._flat: dict[str, Machine] = {}

    @property
    def systems(self) -> Mapping[str, System]:
        """The systems among the machines, by name (not flattened)."""
        return self._systems

    def __getitem__(self, name: str) -> Machine:
        if name in self._plain:
            return self._plain[name]
        if name in self._systems:
            if name not in self._flat:
                self._flat[name] = flatten(self._systems[name])
            return self._flat[name]
        raise KeyError(name)

    def __iter__(self) -> Iterator[str]:
        yield from self._plain
        yield from (s for s in self._systems if s not in self._plain)

    def __len__(self) -> int:
        return len(set(self._plain) | set(self._systems))

    def __contains__(self, name: object) -> bool:
        return name in self._plain or name in self._systems


def member_states(system: System) -> dict[str, tuple[str, ...]]:
    """The states of every member, and of the members of members that are systems
    (``Lights.l1``), as checks can name them."""
    out: dict[str, tuple[str, ...]] = {}

    def add(path: str, states: tuple[str, ...]) -> None:
        out[path] = states
        inner: dict[str, dict[str, None]] = {}
        for st in states:
            for sub, part in getattr(st, "parts", ()):
                inner.setdefault(sub, {})[part] = None
        for sub, parts in inner.items():
            add(f"{path}.{sub}", tuple(parts))

    for m in system.members:
        add(m.name, m.machine.states)
    return out


# Feedback loops are checked for constructiveness on the reachable part when the file is
# loaded; beyond this many states the loop is reported as undecided rather than accepted.
CONSTRUCTIVE_STATE_LIMIT = 200_000


def _not_constructive(system: System) -> str | None:
    """Why ``system``'s feedback loops are not constructive, or None if they are."""
    from ..engine.model import NotConstructive, StateSpace
    from ..engine.search import Limits, explore

    space = StateSpace(system)
    cycles = "; ".join(system.cycles)
    try:
        search = explore(space, Limits(max_states=CONSTRUCTIVE_STATE_LIMIT),
                         stop_on_violation=False)
    except NotConstructive as err:
        state, vals = space.show(err.code)
        where = str(state) + (" with " + ", ".join(f"{k}={str(v).lower()}" for k, v in vals)
                              if vals else "")
        inputs = "{" + ", ".join(sorted(err.inputs)) + "}" if err.inputs else "absent"
        return (f"cycle of instantaneous dependencies in {system.name}: {cycles}; it is "
                f"not constructive in state {where} on input {inputs}: "
                f"{', '.join(sorted(err.unknown))} can be neither shown present nor absent")
    if not search.complete:
        return (f"cycle of instantaneous dependencies in {system.name}: {cycles}; "
                f"constructiveness is undecided after {search.count:,} states")
    return None


def lower_system(s: SystemAst, visible: Machines, errors_out: list[Diagnostic],
                 names: list[str]) -> tuple[System | None, list[CheckSpec]]:
    """Build the :class:`System` of one ``system`` block (None if it has errors).

    ``visible`` maps the names of machines (and systems, flattened) it may compose.
    """
    errors = _Errors()
    name = s.name.text
    if not s.compose:
        errors.add(f"system {name} composes nothing", s.name.span,
                   "add a line 'compose A, B'")
    modes = {is_async for is_async, _i, _sp in s.compose}
    if len(modes) > 1:
        errors.add(f"system {name} mixes 'compose' and 'compose async'", s.compose[-1][2])
    asynchronous = bool(modes) and modes.pop()
    members: list[Member] = []
    for _a, instances, _sp in s.compose:
        for inst in instances:
            base = visible.get(inst.machine.text)
            if base is None or inst.machine.text == name:
                hint = did_you_mean(inst.machine.text, [n for n in visible if n != name])
                errors.add(f"unknown machine '{inst.machine.text}' in system {name}",
                           inst.machine.span, hint or "define it in this file or import "
                           "the file that defines it")
                continue
            signals = [*base.inputs, *base.outputs]
            declared = list(dict.fromkeys(map(signal_of, signals)))
            enums = groups(signals)
            renames: dict[str, str] = {}
            renamed: set[str] = set()
            for old, new in inst.renames:
                if old.text not in declared:
                    errors.add(f"'{old.text}' is not a signal of {base.name}", old.span,
                               did_you_mean(old.text, declared))
                elif old.text in renamed:
                    errors.add(f"'{old.text}' is renamed twice", old.span)
                else:
                    renamed.add(old.text)
                    for n in enums.get(old.text, (old.text,)):  # every value of x
                        parts = split(n)
                        renames[n] = new.text if parts is None else valued(new.text,
                                                                           parts[1])
            after = [renames.get(x, x) for x in signals]
            clash = sorted({x for x in after if after.count(x) > 1})
            if clash:
                errors.add(f"renaming gives {base.name} two signals called '{clash[0]}'",
                           inst.span)
                continue
            alias = inst.alias.text if inst.alias else base.name
            inner = visible.systems.get(inst.machine.text)
            members.append(Member(alias, rename_machine(base, alias, renames), inst.span,
                                  None if inner is None
                                  else rename_system(inner, alias, renames)))
    emitted = groups(o for m in members for o in m.machine.outputs)
    hidden = frozenset(n for h in s.hides
                       for n in emitted.get(h.text, (h.text,)))  # `hide y`: all its values
    if not errors.items and not asynchronous:
        aligned, problems = align_enumerations(tuple(members))
        members = list(aligned)
        for message, i in problems:
            errors.add(message, members[i].span if i is not None else s.name.span)
    if not errors.items:
        for message, i in composition_problems(tuple(members), hidden, asynchronous):
            span = members[i].span if i is not None else None
            if span is None:
                span = next((h.span for h in s.hides if h.text in message), s.name.span)
            errors.add(message, span)
    if errors.items:
        errors_out.extend(errors.items)
        return None, []
    system = make_system(name, tuple(members), hidden, asynchronous, s.span)
    if system.cycles:
        problem = _not_constructive(system)
        if problem is not None:
            errors_out.append(Diagnostic(problem, s.compose[0][2],
                                         "break the loop, or make a machine on it emit the "
                                         "loop signal whatever the others do"))
            return None, []
    variables: dict[str, Variable] = {
        f"{m.name}.{v.name}": v for m in members for v in m.machine.variables}
    scope = make_scope(name, system.inputs, system.outputs, variables, (), True,
                       member_states(system))
    checks = with_fairness([_lower_check(c, name, scope, errors, names) for c in s.checks],
                           s.fairness, scope, errors)
    errors_out.extend(errors.items)
    if errors.items:
        return None, []
    return system, [c for c in checks if c is not None]
