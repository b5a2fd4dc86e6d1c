"""A system, flattened, as ``.fsm`` text (``fsmcheck compose``).

The product machine's states are tuples and its variables are called ``Member.name``;
neither is a name the language can write, so they are spelled as identifiers
(``run_red_pedRed``, ``Environment_count``), and comments map them back.
"""

from __future__ import annotations

import re
from collections.abc import Iterable

from ..model import expr as E
from ..model.fsm_text import KEYWORDS, is_identifier, to_fsm_text
from ..model.machine import Assignment, Machine, ProductState, Transition, Variable
from ..model.system import System
from .flatten import flatten


def _spell(raw: str, taken: set[str]) -> str:
    name = re.sub(r"[^A-Za-z0-9_]+", "_", raw).strip("_") or "s"
    if not re.match(r"[A-Za-z_]", name):
        name = "s_" + name
    base, k = name, 2
    while name in taken or name in KEYWORDS or not is_identifier(name):
        name, k = f"{base}_{k}", k + 1
    taken.add(name)
    return name


def _rename_vars(e: E.Expr, names: dict[str, str]) -> E.Expr:
    if isinstance(e, E.Var):
        return E.Var(names[e.name])
    if isinstance(e, (E.Not, E.Neg)):
        return type(e)(_rename_vars(e.arg, names))
    if isinstance(e, (E.And, E.Or)):
        return type(e)(tuple(_rename_vars(a, names) for a in e.args))
    if isinstance(e, (E.Arith, E.Compare)):
        return type(e)(e.op, _rename_vars(e.left, names),  # type: ignore[arg-type]
                       _rename_vars(e.right, names))
    return e


def writable(machine: Machine) -> tuple[Machine, list[str]]:
    """``machine`` with its state and variable names spelled as identifiers, and the
    comments that say what each spelled name stands for."""
    taken: set[str] = {*machine.inputs, *machine.outputs, machine.name}
    var_names = {v.name: _spell(v.name, taken) for v in machine.variables}
    state_names = {s: _spell("_".join(p for _m, p in s.parts) if isinstance(s, ProductState)
                             else s, taken) for s in machine.states}
    transitions = tuple(
        Transition(state_names[t.source], state_names[t.target],
                   _rename_vars(t.guard, var_names), t.outputs, False,
                   tuple(Assignment(var_names[a.name], _rename_vars(a.expr, var_names))
                         for a in t.assignments), t.line)
        for t in machine.transitions)
    variables = tuple(Variable(var_names[v.name], v.low, v.high, v.initial, v.is_bool)
                      for v in machine.variables)
    out = Machine(machine.name, machine.inputs, machine.outputs,
                  tuple(state_names[s] for s in machine.states),
                  tuple(state_names[s] for s in machine.initial), transitions,
                  machine.stutter, variables)
    notes: list[str] = []
    members = _members(machine.states)
    if members:  # a state `run_red_pedRed` is (Environment, TrafficLight, ...) = (run, red, ...)
        notes.append("a state is the members' states joined by '_': "
                     "(" + ", ".join(members) + ")")
    notes.extend(f"variable {new} = {old}" for old, new in var_names.items() if old != new)
    return out, notes


def _members(states: Iterable[str]) -> list[str]:
    for s in states:
        if isinstance(s, ProductState):
            return [m for m, _p in s.parts]
    return []


def reachable_modes(system: System, machine: Machine) -> Machine:
    """The flattened ``machine`` of ``system`` without the combinations of member states
    that no run reaches (the engine decides which): the same behaviors, fewer states.

    A transition is kept when it leaves a reachable combination; its target is kept too.
    """
    from ..engine.model import StateSpace
    from ..engine.search import explore

    space = StateSpace(system)
    search = explore(space, stop_on_violation=False)
    reached = {space.show(code)[0] for code in search.states}
    transitions = tuple(t for t in machine.transitions if t.source in reached)
    keep = reached | {t.target for t in transitions}
    return Machine(machine.name, machine.inputs, machine.outputs,
                   tuple(st for st in machine.states if st in keep), machine.initial,
                   transitions, machine.stutter, machine.variables, machine.span)


def system_fsm_text(system: System, all_states: bool = False) -> str:
    """The flattened ``system`` as a ``machine`` block that parses back to a machine with
    the same behaviors; only the reachable combinations of member states unless
    ``all_states``.

    Examples
    --------
    >>> from fsmcheck.lang.loader import load_file
    >>> text = system_fsm_text(load_file("specs/intersection.fsm").systems["Intersection"])
    >>> text.splitlines()[4]
    'machine Intersection {'
    """
    flat = flatten(system)
    machine, notes = writable(flat if all_states else reachable_modes(system, flat))
    how = ("by interleaving (async)" if system.asynchronous else
           "synchronously, feedback resolved constructively" if system.cycles else
           "synchronously (cascade)")
    head = [f"The system {system.name}, flattened: {', '.join(m.name for m in system.members)}",
            f"composed {how}"
            + ("." if all_states else "; the combinations of states that no run reaches "
                                      "are left out.")]
    if system.hidden:
        head.append(f"hidden: {', '.join(sorted(system.hidden))}")
    return to_fsm_text(machine, [*head, *notes])
