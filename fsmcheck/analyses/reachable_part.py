"""Determinacy and receptiveness of systems and extended machines, on the reachable part.

For a machine with variables, z3 decides both over every valuation in range
(:mod:`.determinacy`); this module adds the answer on the reachable (mode, valuation)
pairs, found by the state-space engine, and the report says which is which. For a
system, every member deterministic (receptive) over all its valuations implies the
system is; otherwise the reachable part of the composition decides, and the witness is a
reachable system state with its valuation, reached by a replayed shortest trace.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import replace

from ..engine.component import LocalReaction
from ..engine.limits import Budget, Limits, as_budget
from ..engine.model import StateSpace, Stuck
from ..engine.search import explore
from ..model.machine import Machine
from ..model.system import System
from ..model.trace import format_symbol
from ..results import CheckResult, Witness
from .determinacy import check_deterministic, check_receptive
from .simulate import reactions
from .statespace import Subject, explored, replayed, stopped, trace_to, unknown


def find_on_reachable_part(subject: Subject, kind: str,
                           limits: Limits | Budget | None = None,
                           ) -> tuple[Witness | None, CheckResult | None, str]:
    """The first reachable state (breadth first) where some member has several
    reactions (``kind == "deterministic"``) or none (``"receptive"``).

    Returns the witness (or None), a CheckResult ``unknown`` if a limit stopped the
    search (else None), and a summary of what was explored.
    """
    space = StateSpace(subject)
    want_many = kind == "deterministic"

    def bad(s: Stuck) -> bool:
        return len(s.reactions) > 1 if want_many else not s.reactions

    search = explore(space, as_budget(limits),
                     on_expand=lambda code, stuck: any(bad(s) for s in stuck),
                     stop_on_violation=False)
    if search.found is None:
        if not search.complete:
            return None, unknown(search, stopped(search)), explored(search)
        return None, None, explored(search)
    stuck = next(s for s in search.found.stuck if bad(s))
    trace = replayed(subject, trace_to(search, search.found.index))
    state, vals = space.show(search.states[search.found.index])
    symbol = space.symbol(stuck.value & stuck.care & space.input_mask)
    lines = tuple(r.transition.line for r in stuck.reactions)
    w = Witness(state, symbol, lines, vals)
    code = search.states[search.found.index]
    if stuck.member >= 0:
        _confirm(space, code, stuck)
    n = len(trace.steps)
    return w, None, f"{_who(space, stuck, want_many)}; reached after {n} " \
                    f"reaction{'' if n == 1 else 's'}"


def _confirm(space: StateSpace, code: int, stuck: Stuck) -> None:
    """Re-derive the witness with the simulator: the member, on the input it sees there,
    has as many reactions as the engine's table says."""
    comp = space.components[stuck.member]
    mode, vals = comp.decode(space.unpack(code)[stuck.member])
    seen = space.symbol(stuck.value & stuck.care) & frozenset(comp.machine.inputs)
    found = reactions(comp.machine, mode, seen, vals)
    if len(found) != len(stuck.reactions):
        raise AssertionError(f"internal error: the witness in {mode} on {sorted(seen)} does "
                             f"not replay ({len(found)} reactions, not "
                             f"{len(stuck.reactions)})")


def _who(space: StateSpace, stuck: Stuck, want_many: bool) -> str:
    """``TrafficLight can take lines 9 and 11`` / ``A (line 6) and B (line 6) can both
    react`` / ``Picky has no enabled transition``."""
    def owner(r: LocalReaction) -> str:
        if stuck.member >= 0:
            return space.names[stuck.member]
        for name, comp in zip(space.names, space.components, strict=True):
            if r.transition in comp.machine.transitions:
                return name
        return "?"  # pragma: no cover - every reaction comes from some member

    def line(r: LocalReaction) -> str:
        return f"line {r.transition.line}" if r.transition.line else "stuttering"

    if not want_many:
        if stuck.member < 0:
            return "no member can react"
        return f"{space.names[stuck.member]} has no enabled transition"
    if stuck.member >= 0:
        return (f"{space.names[stuck.member]} can take "
                + " or ".join(line(r) for r in stuck.reactions))
    return " and ".join(f"{owner(r)} ({line(r)})" for r in stuck.reactions) + \
        " can each react (interleaving)"


def check_deterministic_reachable(subject: Subject, limits: Limits | Budget | None = None
                                  ) -> CheckResult:
    """``check deterministic`` for a system or a machine (see the module docstring)."""
    return _check(subject, "deterministic", limits)


def check_receptive_reachable(subject: Subject, limits: Limits | Budget | None = None
                              ) -> CheckResult:
    """``check receptive`` for a system or a machine (see the module docstring)."""
    return _check(subject, "receptive", limits)


def _check(subject: Subject, kind: str, limits: Limits | Budget | None) -> CheckResult:
    decide = check_deterministic if kind == "deterministic" else check_receptive
    budget = as_budget(limits)  # one for the whole check: z3's queries, then the search
    if isinstance(subject, Machine):
        r = decide(subject, budget)
        if not subject.variables or r.status != "fails":
            return r
        w, unknown, summary = find_on_reachable_part(subject, kind, budget)
        if unknown is not None:
            note = f"on the reachable part: unknown, {unknown.message}"
        elif w is None:
            note = f"on the reachable part ({summary}) it is {kind}"
        else:
            note = (f"also on the reachable part: in {_where(w)} on "
                    f"{format_symbol(w.input, subject.inputs)}, {summary}")
        return replace(r, message=f"{r.message} over every valuation of its variables "
                                  f"within their ranges; {note}")
    return _check_system(subject, kind, decide, budget)


def _check_system(system: System, kind: str,
                  decide: Callable[[Machine, Budget], CheckResult],
                  budget: Budget) -> CheckResult:
    verdicts = [decide(m.machine, budget) for m in system.members]
    stopped_early = next((r for r in verdicts if r.status == "unknown"), None)
    if stopped_early is not None:
        return stopped_early
    bad_members = [m.name for m, r in zip(system.members, verdicts, strict=True)
                   if r.status != "holds"]
    interleaved = system.asynchronous and kind == "deterministic" and len(system.members) > 1
    if not bad_members and not interleaved:
        return CheckResult("holds", f"{system.name} is {kind}: every member is {kind} "
                                    "over every valuation of its variables")
    w, unknown, summary = find_on_reachable_part(system, kind, budget)
    one = len(bad_members) == 1
    who = f"{', '.join(bad_members)} {'is' if one else 'are'} not {kind} on " \
          f"{'its' if one else 'their'} own"
    if not bad_members:  # interleaving chooses which member reacts
        who = "the interleaving chooses which member reacts"
    if unknown is not None:
        return replace(unknown, message=f"{who}; on the reachable part of {system.name}: "
                                        f"{unknown.message}")
    if w is None:
        return CheckResult("holds", f"{system.name} is {kind} on its reachable part "
                                    f"({summary}), although {who}")
    neg = "not deterministic" if kind == "deterministic" else "not receptive"
    return CheckResult("fails", f"{system.name} is {neg} on its reachable part: in "
                                f"{_where(w)} on {format_symbol(w.input, system.inputs)}, "
                                f"{summary}", (w,))


def _where(w: Witness) -> str:
    vals = ", ".join(f"{k}={str(v).lower()}" for k, v in w.vars)
    return f"{w.state}" + (f" with {vals}" if vals else "")
