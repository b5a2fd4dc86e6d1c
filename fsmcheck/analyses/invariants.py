"""Invariants and reachability: ``never``, ``always`` and ``reachable`` checks.

All three explore the state space breadth first (:mod:`fsmcheck.engine`), so a
counterexample (or a witness of reachability) is a shortest trace, and every trace is
replayed through the simulator before it is returned.

At step ``i`` the atoms of a guard are the signals present in reaction ``i`` (inputs and
outputs), the current state (``Member.state`` in a system) and the variables before the
reaction. A guard that reads no signal is a property of states and is checked on every
reachable state; one that reads signals is checked on every reachable reaction.

Examples
--------
>>> from fsmcheck.lang.loader import load_file
>>> from fsmcheck.model.expr import And, Signal
>>> spec = load_file("specs/intersection.fsm")
>>> check_never(spec.systems["Intersection"], And((Signal("sigG"), Signal("pedG")))).status
'holds'
"""

from __future__ import annotations

from ..engine.limits import Budget, Limits, as_budget
from ..engine.model import Edge, StateSpace
from ..engine.predicate import compile_guard, compile_guard_array, compile_state_guard_array
from ..engine.search import Search, explore
from ..model import expr as E
from ..model.trace import Trace
from ..results import CheckResult
from .statespace import (
    Subject,
    env_of,
    explored,
    replayed,
    state_map,
    stopped,
    trace_to,
    unknown,
    workers_of,
)


def check_never(subject: Subject, guard: E.Expr, limits: Limits | Budget | None = None,
                text: str | None = None) -> CheckResult:
    """Whether no reachable reaction (or state) satisfies ``guard``.

    A reaction whose assignments leave a variable's range is a failure too (the model is
    broken before the property can be decided); its trace ends ``blocked``.
    """
    shown = text or E.to_text(guard)
    space = StateSpace(subject, E.signals_of(guard))
    search = _search(space, guard, as_budget(limits))
    f = search.found
    if f is None:
        if not search.complete:
            return unknown(search, f"no reaction satisfies {shown} so far; "
                                   f"{stopped(search)}")
        return CheckResult("holds", f"no reachable reaction satisfies {shown} "
                                    f"({explored(search)})", statistics=workers_of(search))
    trace = replayed(subject, trace_to(search, f.index, f.edge))
    n = len(trace.steps)
    if f.reason != "violation":
        _confirm(space, guard, search, trace)
    if f.reason == "violation":
        assert trace.blocked is not None
        return CheckResult("fails", f"step {n}: {trace.blocked.reason}, before {shown} "
                                    "could be decided", counterexample=trace,
                           statistics=workers_of(search))
    where = (f"reaction {n - 1}" if f.edge is not None
             else f"the state after {_reactions(n)}")
    return CheckResult("fails", f"{shown} holds at {where} (shortest trace: "
                                f"{_reactions(n)})", counterexample=trace,
                       statistics=workers_of(search))


def check_always(subject: Subject, guard: E.Expr, limits: Limits | Budget | None = None
                 ) -> CheckResult:
    """Whether every reachable reaction (or state) satisfies ``guard``."""
    r = check_never(subject, E.negate(guard), limits, f"!({E.to_text(guard)})")
    shown = E.to_text(guard)
    if r.status == "holds":
        return CheckResult("holds", f"every reachable reaction satisfies {shown} "
                                    f"{r.message[r.message.rindex('('):]}",
                           statistics=r.statistics)
    if r.status == "fails" and r.counterexample is not None and not r.counterexample.blocked:
        n = len(r.counterexample.steps)
        return CheckResult("fails", f"{shown} does not hold at "
                                    f"{'reaction ' + str(n - 1) if n else 'the initial state'}"
                                    f" (shortest trace: {_reactions(n)})",
                           counterexample=r.counterexample, statistics=r.statistics)
    if r.status == "unknown":
        return CheckResult("unknown", f"every reaction so far satisfies {shown}; "
                                      f"{r.message.split('; ', 1)[1]}",
                           statistics=r.statistics)
    return r


def check_reachable(subject: Subject, target: E.Expr,
                    limits: Limits | Budget | None = None) -> CheckResult:
    """Whether some run reaches a state satisfying ``target`` (e.g. ``Member.state``).

    When it holds, ``counterexample`` carries the shortest trace there (the evidence a
    ``check not reachable`` line reports).
    """
    shown = E.to_text(target)
    space = StateSpace(subject)
    test = compile_guard(target, space)
    search = explore(space, as_budget(limits),
                     state_goal=lambda code: test(space.unpack(code), 0),
                     state_goal_array=compile_state_guard_array(target, space),
                     stop_on_violation=False, partitioned=True)
    if search.found is not None:
        trace = replayed(subject, trace_to(search, search.found.index))
        _confirm(space, target, search, trace)
        return CheckResult("holds", f"{shown} is reached after {_reactions(len(trace.steps))}",
                           counterexample=trace, statistics=workers_of(search))
    if not search.complete:
        return unknown(search, f"{shown} not reached so far; {stopped(search)}")
    return CheckResult("fails", f"no run reaches {shown} ({explored(search)})",
                       statistics=workers_of(search))


def _reactions(n: int) -> str:
    return f"{n} reaction{'' if n == 1 else 's'}"


def _search(space: StateSpace, guard: E.Expr, limits: Budget) -> Search:
    test = compile_guard(guard, space)
    unpack = space.unpack
    if not E.signals_of(guard):
        return explore(space, limits, state_goal=lambda code: test(unpack(code), 0),
                       state_goal_array=compile_state_guard_array(guard, space),
                       partitioned=True)
    shown_bits = space.input_mask
    visible = space.visible_mask
    last: list[tuple[int, tuple[int, ...]]] = [(-1, ())]

    def edge_goal(code: int, e: Edge) -> bool:
        if e.target is None:
            return False  # a range violation: reported as such by the search
        if last[0][0] != code:
            last[0] = (code, unpack(code))
        return test(last[0][1], (e.value & e.care & shown_bits) | (e.outputs & visible))

    return explore(space, limits, edge_goal=edge_goal,
                   edge_goal_array=compile_guard_array(guard, space), partitioned=True)


def _confirm(space: StateSpace, guard: E.Expr, search: Search, trace: Trace) -> None:
    """The reference semantics (:func:`fsmcheck.model.expr.holds`) agrees that the
    reported state or reaction satisfies ``guard``."""
    f = search.found
    assert f is not None
    code = search.states[f.index]
    if f.edge is not None:
        step = trace.steps[-1]
        ok = E.holds(guard, step.input | step.output, env_of(space, code),
                     state_map(space, code))
    else:
        ok = E.holds(guard, frozenset(), env_of(space, code), state_map(space, code))
    if not ok:
        raise AssertionError(f"internal error: the state search and the reference "
                             f"semantics disagree on {E.to_text(guard)}")
