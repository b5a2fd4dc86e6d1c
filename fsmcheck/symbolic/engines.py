"""``never`` and ``always`` by BMC, k-induction and PDR, and the choice among engines.

The property is checked at the same positions as by the explicit engine: a guard that
reads signals on every reachable reaction, one that does not on every reachable state.
A reaction whose assignments leave a variable's range counts as a violation too; the
symbolic engine reports it as ``unknown`` and leaves its trace to the explicit engine
(whose trace names the assignment). Every counterexample is replayed through the
simulator before it is returned.

Examples
--------
>>> from fsmcheck.lang.loader import load_file
>>> from fsmcheck.model.expr import And, Signal
>>> system = load_file("specs/intersection.fsm").systems["Intersection"]
>>> check_never_symbolic(system, And((Signal("sigG"), Signal("pedG"))), "pdr").status
'holds'
"""

from __future__ import annotations

import time
from typing import Any

from ..analyses.statespace import Subject, replayed
from ..compile import z3system as Z
from ..compile.z3ic3 import prove
from ..engine.limits import LIMIT_NAMES, Budget, Limits, as_budget
from ..model import expr as E
from ..model.trace import Trace
from ..results import CheckResult
from .choice import Engine

EXPLICIT_LIMIT = 10**6  # `auto`: state spaces up to this size are enumerated
BMC_DEPTH = 50  # `bmc`: the default bound
AUTO_DEPTH = 20  # `auto` on a large system: the bound of its first, quick search


def bdd_available() -> bool:
    """Whether the BDD engine can run here (the package dd is installed)."""
    import importlib.util

    return importlib.util.find_spec("dd") is not None


def with_auto_note(r: CheckResult, note: str) -> CheckResult:
    """``r`` with what ``--engine auto`` picked said at the end of its message."""
    return CheckResult(r.status, f"{r.message} [auto: {note}]", r.witnesses, r.counterexample)



class _Problem:
    """The property as z3 formulas: bad reactions (or states) and violations."""

    def __init__(self, subject: Subject, guard: E.Expr):
        self.subject = subject
        self.enc = Z.Encoding(subject)
        self.guard = guard
        self.reads_signals = bool(E.signals_of(guard))

    def bad(self, s: Z.Frame, x: Z.Reaction, t: Z.Frame) -> Any:
        enc = self.enc
        if self.reads_signals:
            hit = Z.conj(enc.step(s, x, t), enc.prop(self.guard, s, x))
        else:
            hit = enc.prop(self.guard, s, None)
        return Z.disj(hit, enc.violation(s, x))

    def focus(self, s: Z.Frame, x: Z.Reaction, t: Z.Frame) -> Any:
        """The property's guard alone: what PDR's first abstraction keeps."""
        return self.enc.prop(self.guard, s, x if self.reads_signals else None)

    def good_on_path(self, s: Z.Frame, x: Z.Reaction) -> Any:
        """On a path whose reactions are taken (in range), the property holds here."""
        return Z.negation(self.enc.prop(self.guard, s, x if self.reads_signals else None))


def _ms(deadline: float | None) -> int | None:
    if deadline is None:
        return None
    return max(1, int((deadline - time.monotonic()) * 1000))


def _bmc(p: _Problem, depth: int, budget: Budget) -> tuple[str, Trace | None, int]:
    """("found", trace, d), ("violation", None, d), ("none", None, depth), or
    ("timeout" or "max-memory", None, d) when a limit stops the unrolling (checked
    before each depth's query, which gets the time left)."""
    deadline = budget.deadline
    enc = p.enc
    sol = Z.solver()
    frames = [enc.frame("s0")]
    reactions: list[Z.Reaction] = []
    sol.add(enc.init(frames[0]), enc.valid(frames[0]))
    for d in range(depth + 1):
        limit = budget.tick(None, d)
        if limit is not None:
            return limit, None, d
        x, t = enc.reaction(f"x{d}"), enc.frame(f"s{d + 1}")
        sol.push()
        sol.add(p.bad(frames[d], x, t))
        ms = _ms(deadline)
        if ms is not None:
            sol.set(timeout=ms)
        r = sol.check()
        if Z.is_sat(r):
            model = sol.model()
            if Z.is_true_in(model, enc.violation(frames[d], x)) and not (
                    p.reads_signals and Z.is_true_in(model, enc.step(frames[d], x, t))
                    and Z.is_true_in(model, enc.prop(p.guard, frames[d], x))) and not (
                    not p.reads_signals and Z.is_true_in(model, enc.prop(p.guard, frames[d],
                                                                         None))):
                return "violation", None, d
            steps = [enc.step_of(model, frames[i], reactions[i]) for i in range(d)]
            end = frames[d]
            if p.reads_signals:
                steps.append(enc.step_of(model, frames[d], x))
                end = t
            final, vals = enc.state_of(model, end)
            return "found", replayed(p.subject, Trace(tuple(steps), final, vals)), d
        sol.pop()
        if not Z.is_unsat(r):
            return "timeout", None, d
        sol.add(enc.step(frames[d], x, t))
        frames.append(t)
        reactions.append(x)
    return "none", None, depth


def _induction(p: _Problem, k: int, deadline: float | None) -> str:
    """Whether the property is k-inductive over simple paths: ``proved``, ``not`` or
    ``timeout``."""
    enc = p.enc
    sol = Z.solver(_ms(deadline))
    frames = [enc.frame(f"t{i}") for i in range(k + 2)]
    xs = [enc.reaction(f"y{i}") for i in range(k + 1)]
    sol.add(enc.valid(frames[0]))
    for i in range(k):
        sol.add(enc.step(frames[i], xs[i], frames[i + 1]), p.good_on_path(frames[i], xs[i]))
    sol.add(p.bad(frames[k], xs[k], frames[k + 1]))
    for i in range(k + 1):
        for j in range(i + 1, k + 1):
            sol.add(Z.distinct_states(frames[i], frames[j]))
    r = sol.check()
    if Z.is_unsat(r):
        return "proved"
    return "not" if Z.is_sat(r) else "timeout"


SAMPLE_STATES = 5000  # pdr: reachable states explored to rule out candidate invariants
SAMPLE_SECONDS = 5.0


def _samples(p: _Problem, budget: Budget) -> list[list[int]]:
    """Some reachable states (a bounded breadth-first search by the explicit engine):
    candidate invariants they violate need no proof attempt. Only a filter: every
    invariant is still proved."""
    from ..engine.model import NotConstructive, StateSpace
    from ..engine.search import explore
    from ..errors import FsmError

    seconds = SAMPLE_SECONDS
    left = budget.remaining()
    if left is not None:
        seconds = min(seconds, left / 10)
    try:
        space = StateSpace(p.subject)
        search = explore(space, Limits(max_states=SAMPLE_STATES, timeout=seconds,
                                       max_memory=budget.limits.max_memory))
    except (FsmError, NotConstructive):
        return []
    return [p.enc.flat_values(*space.show(code)) for code in search.states]


def check_never_symbolic(subject: Subject, guard: E.Expr, engine: Engine,
                         limits: Limits | Budget | None = None, text: str | None = None,
                         portfolio: bool = True) -> CheckResult:
    """Whether no reachable reaction (or state) satisfies ``guard``, by ``engine``
    (``bmc``, ``induction``, ``pdr`` or ``auto``; ``explicit`` is
    :func:`fsmcheck.analyses.invariants.check_never`).

    ``limits`` (by default the current ones): the timeout bounds every solver call; the
    limits are checked between two depths of an unrolling (progress reports the depth);
    IC3 gets the deadline. Under ``auto`` on a state space too large to enumerate,
    BDD reachability and (bmc, then pdr) run as a portfolio
    (:mod:`fsmcheck.symbolic.portfolio`), unless ``portfolio`` is False."""
    shown = text or E.to_text(guard)
    budget = as_budget(limits)
    start = budget.start
    deadline = budget.deadline
    try:
        p = _Problem(subject, guard)
    except Z.Unsupported as err:
        return CheckResult("unknown", f"the symbolic engine cannot check {shown}: {err}; "
                                      "use --engine explicit")
    if engine == "explicit" or (engine == "auto" and p.enc.state_size <= EXPLICIT_LIMIT):
        from ..analyses.invariants import check_never

        r = check_never(subject, guard, budget, text)
        if engine == "auto":
            return with_auto_note(r, f"explicit, at most {p.enc.state_size:,} states")
        return r
    if engine == "auto" and portfolio and bdd_available():
        from .portfolio import check_never_portfolio  # bdd and (bmc, then pdr) at once

        return check_never_portfolio(subject, guard, budget, text, lambda: (
            check_never_symbolic(subject, guard, "auto", budget, text, portfolio=False)))
    picked = "" if engine != "auto" else (f" [auto: bmc to depth {AUTO_DEPTH}, then pdr, "
                                          f"for {p.enc.state_size:.2e} states]")

    def elapsed() -> str:
        return f"{time.monotonic() - start:.2f} s"

    def found(trace: Trace, how: str) -> CheckResult:
        n = len(trace.steps)
        where = f"reaction {n - 1}" if p.reads_signals else f"the state after {n} reactions"
        return CheckResult("fails", f"{shown} holds at {where} ({how}, {elapsed()}){picked}",
                           counterexample=trace)

    def violation(d: int) -> CheckResult:
        return CheckResult("unknown", f"a variable leaves its range at depth {d} before "
                                      f"{shown} could be decided; --engine explicit shows "
                                      f"the trace{picked}")

    def stopped(status: str, d: int, what: str) -> CheckResult:
        stats = budget.statistics(0, d, status)
        return CheckResult("unknown", f"{what}; stopped at {budget.describe(status)} "
                                      f"({elapsed()}){picked}", statistics=stats.to_json())

    if engine == "bmc":
        status, trace, d = _bmc(p, BMC_DEPTH, budget)
        if status == "found" and trace is not None:
            return found(trace, f"bmc, depth {d}")
        if status == "violation":
            return violation(d)
        if status in LIMIT_NAMES:
            return stopped(status, d, f"no reaction satisfies {shown} up to depth {d - 1}")
        return CheckResult("unknown", f"no reaction satisfies {shown} up to depth {d} "
                                      f"(bmc, {elapsed()}); a bound proves nothing beyond "
                                      "it: use --engine induction or pdr")
    if engine == "induction":
        k = 0
        status = "timeout"
        while budget.tick(None, k) is None:
            status, trace, d = _bmc(p, k, budget)
            if status == "found" and trace is not None:
                return found(trace, f"k-induction base case, depth {d}")
            if status == "violation":
                return violation(d)
            if status in LIMIT_NAMES:
                break
            if _induction(p, k + 1, deadline) == "proved":
                return CheckResult("holds", f"no reachable reaction satisfies {shown} "
                                            f"({k + 1}-induction, {elapsed()})")
            k += 1
        return stopped(budget.reached or status, k,
                       f"{shown} not proved by k-induction up to k = {k}")
    # pdr (and auto: a quick bounded search first, so that a violation fails fast)
    if engine == "auto":
        status, trace, d = _bmc(p, AUTO_DEPTH, budget)
        if status == "found" and trace is not None:
            return found(trace, f"bmc, depth {d}")
        if status == "violation":
            return violation(d)
        if status in LIMIT_NAMES:
            return stopped(status, d, f"no reaction satisfies {shown} up to depth {d - 1}")
    verdict, how = prove(p.enc, p.bad, deadline, p.focus, _samples(p, budget), budget.tick)
    if verdict in LIMIT_NAMES:
        return stopped(verdict, 0, f"pdr could not decide {shown} ({how})")
    if verdict == "unreachable":
        return CheckResult("holds", f"no reachable reaction satisfies {shown} (pdr: {how}, "
                                    f"{elapsed()}){picked}")
    if verdict == "reachable":
        status, trace, d = _bmc(p, int(how), budget)
        if status == "found" and trace is not None:
            return found(trace, f"pdr, then bmc for the trace, depth {d}")
        if status == "violation":
            return violation(d)
        return CheckResult("unknown", f"pdr finds {shown} reachable, but no trace was built "
                                      "within the time limit (--timeout)")
    return CheckResult("unknown", f"pdr could not decide {shown}: {how}")


def check_always_symbolic(subject: Subject, guard: E.Expr, engine: Engine,
                          limits: Limits | Budget | None = None) -> CheckResult:
    """Whether every reachable reaction (or state) satisfies ``guard``, by ``engine``."""
    shown = E.to_text(guard)
    r = check_never_symbolic(subject, E.negate(guard), engine, limits, f"!({shown})")
    message = r.message.replace(f"!({shown}) holds at", f"{shown} does not hold at", 1)
    message = message.replace(f"no reachable reaction satisfies !({shown})",
                              f"every reachable reaction satisfies {shown}", 1)
    return CheckResult(r.status, message, r.witnesses, r.counterexample, r.statistics)
