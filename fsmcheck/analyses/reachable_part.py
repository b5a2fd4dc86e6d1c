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

from ..compose.system import System
from ..engine.model import StateSpace, Stuck
from ..engine.search import Limits, current_limits, explore
from ..model.machine import Machine
from ..results import CheckResult, Witness
from .determinacy import check_deterministic, check_receptive
from .statespace import Subject, explored, replayed, stopped, trace_to


def find_on_reachable_part(subject: Subject, kind: str, limits: Limits | None = None,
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

    search = explore(space, limits or current_limits(),
                     on_expand=lambda code, stuck: any(bad(s) for s in stuck),
                     stop_on_violation=False)
    if search.found is None:
        if not search.complete:
            return None, CheckResult("unknown", stopped(search)), explored(search)
        return None, None, explored(search)
    stuck = next(s for s in search.found.stuck if bad(s))
    trace = replayed(subject, trace_to(search, search.found.index))
    state, vals = space.show(search.states[search.found.index])
    symbol = space.symbol(stuck.value & stuck.care & space.input_mask)
    lines = tuple(r.transition.line for r in stuck.reactions)
    w = Witness(state, symbol, lines, vals)
    who = (f" ({space.names[stuck.member]})" if space.system is not None and stuck.member >= 0
           else "")
    n = len(trace.steps)
    return w, None, f"reached after {n} reaction{'' if n == 1 else 's'}{who}"


def check_deterministic_reachable(subject: Subject, limits: Limits | None = None
                                  ) -> CheckResult:
    """``check deterministic`` for a system or a machine (see the module docstring)."""
    return _check(subject, "deterministic", limits)


def check_receptive_reachable(subject: Subject, limits: Limits | None = None) -> CheckResult:
    """``check receptive`` for a system or a machine (see the module docstring)."""
    return _check(subject, "receptive", limits)


def _check(subject: Subject, kind: str, limits: Limits | None) -> CheckResult:
    decide = check_deterministic if kind == "deterministic" else check_receptive
    if isinstance(subject, Machine):
        r = decide(subject)
        if not subject.variables or r.status == "holds":
            return r
        w, unknown, summary = find_on_reachable_part(subject, kind, limits)
        if unknown is not None:
            note = f"on the reachable part: unknown, {unknown.message}"
        elif w is None:
            note = f"on the reachable part ({summary}) it is {kind}"
        else:
            note = f"also on the reachable part: {w.describe(subject.inputs)}, {summary}"
        return replace(r, message=f"{r.message} over every valuation of its variables "
                                  f"within their ranges; {note}")
    return _check_system(subject, kind, decide, limits)


def _check_system(system: System, kind: str, decide: Callable[[Machine], CheckResult],
                  limits: Limits | None) -> CheckResult:
    bad_members = [m.name for m in system.members
                   if decide(m.machine).status != "holds"]
    if not bad_members:
        return CheckResult("holds", f"{system.name} is {kind}: every member is {kind} "
                                    "over every valuation of its variables")
    w, unknown, summary = find_on_reachable_part(system, kind, limits)
    one = len(bad_members) == 1
    who = f"{', '.join(bad_members)} {'is' if one else 'are'} not {kind} on " \
          f"{'its' if one else 'their'} own"
    if unknown is not None:
        return CheckResult("unknown", f"{who}; on the reachable part of {system.name}: "
                                      f"{unknown.message}")
    if w is None:
        return CheckResult("holds", f"{system.name} is {kind} on its reachable part "
                                    f"({summary}), although {who}")
    neg = "not deterministic" if kind == "deterministic" else "not receptive"
    return CheckResult("fails", f"{system.name} is {neg} on its reachable part: "
                                f"{w.describe(system.inputs)}, {summary}", (w,))
