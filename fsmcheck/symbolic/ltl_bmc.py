"""``check ltl`` by bounded model checking, for safety formulas without fairness.

The negation of a safety formula is co-safe: its tableau automaton
(:func:`fsmcheck.temporal.ltl.to_buchi`) reaches a *sink* node exactly on the bad
prefixes (every continuation of them violates the formula). The automaton's node is one
more integer stepped along the unrolled transition relation of
:class:`fsmcheck.compile.z3system.Encoding`: at each position the reaction satisfies
the node's literals (atoms read by the encoding's ``prop`` on that reaction), and the next
node is one of its successors. Depths 0, 1, ... are searched for the shortest path that
reaches a sink; such a prefix counts only when the system can go on forever after it (a
run is infinite), which a second bounded search shows with a lasso. The prefix is
replayed through the simulator, the automaton is run on it again, and the formula is
evaluated on prefix plus lasso by the reference semantics
(:func:`fsmcheck.temporal.ltl.holds_on_lasso`) before it is reported.

A bound proves nothing beyond it: without a violation the verdict is ``unknown``.

Examples
--------
>>> from fsmcheck.lang.loader import load_file
>>> from fsmcheck.lang.formula import parse
>>> light = load_file("specs/traffic_light.fsm").machine("TrafficLight")
>>> r = check_ltl_symbolic(light, parse("G (sigG -> X sigG)"), None, "bmc")
>>> r.status, len(r.counterexample.steps)
('fails', 2)
>>> check_ltl_symbolic(light, parse("G (sigY -> X (sigY || sigR))"), None, "bmc").status
'unknown'
"""

from __future__ import annotations

import time
from typing import Any

from ..analyses.statespace import Subject, replayed
from ..compile import z3system as Z
from ..compile.z3unroll import Automaton, Unrolling
from ..engine.search import Limits, current_limits
from ..lang.formula import Formula, Not, to_string
from ..model import expr as E
from ..model.trace import Step, Trace
from ..results import CheckResult
from ..temporal.fairness import Fairness
from ..temporal.ltl import check_ltl, holds_on_lasso, is_cosafe, simplify, to_buchi
from .choice import Engine
from .engines import AUTO_DEPTH, BMC_DEPTH, EXPLICIT_LIMIT, bdd_available, with_auto_note

Letter = tuple[frozenset[str], dict[str, int | bool], dict[str | None, str]]


def is_safety(formula: Formula) -> bool:
    """Whether the symbolic engines decide ``formula``: its negation is co-safe (every
    violation has a bad prefix, where the automaton of the negation is in a sink)."""
    return is_cosafe(simplify(Not(formula)))


def _letters(steps: tuple[Step, ...], names: tuple[str, ...] | None) -> list[Letter]:
    out: list[Letter] = []
    for st in steps:
        if names is None:
            states: dict[str | None, str] = {None: st.state}
        else:
            states = dict(getattr(st.state, "parts", ()))
        out.append((st.input | st.output, dict(st.vars), states))
    return out


def _automaton_reaches_sink(buchi: Automaton, letters: list[Letter]) -> bool:
    """The automaton run on the prefix ``letters`` can be in a sink after it."""
    now = set(buchi.initial)
    for sym, env, states in letters:
        mask = sum(1 << k for k, a in enumerate(buchi.atoms) if E.holds(a, sym, env, states))
        now = {q2 for q in now if mask & buchi.positive[q] == buchi.positive[q]
               and not mask & buchi.negative[q] for q2 in buchi.successors[q]}
    return bool(now & buchi.sinks)


def check_ltl_symbolic(subject: Subject, formula: Formula, fairness: Fairness | None,
                       engine: Engine, limits: Limits | None = None,
                       text: str | None = None, depth: int | None = None) -> CheckResult:
    """Whether every infinite run of ``subject`` satisfies ``formula``, by ``engine``
    (``bmc``, ``induction``, ``pdr`` or ``auto``): a safety formula without fairness
    by bounded model checking to ``depth`` (default :data:`BMC_DEPTH`, and
    :data:`AUTO_DEPTH` under ``auto``); anything else is left to the explicit checker."""
    shown = text or to_string(formula)
    limits = limits or current_limits()
    fairness = fairness or Fairness()
    if engine == "explicit":
        return check_ltl(subject, formula, fairness, limits, text)
    try:
        enc = Z.Encoding(subject)
    except Z.Unsupported as err:
        if engine == "auto":
            return _explicit(subject, formula, fairness, limits, text,
                             f"explicit: the symbolic encoding does not cover it ({err})")
        return CheckResult("unknown", f"the symbolic engine cannot check {shown}: {err}; "
                                      "use --engine explicit")
    if engine == "auto" and enc.state_size <= EXPLICIT_LIMIT:
        return _explicit(subject, formula, fairness, limits, text,
                         f"explicit, at most {enc.state_size:,} states")
    safety = not fairness and is_safety(formula)
    if not safety:
        why = "fairness constraints" if fairness else "a formula that is not a safety formula"
        if engine == "auto" and bdd_available():
            from .bdd_ltl import check_ltl_bdd  # loads dd

            return with_auto_note(check_ltl_bdd(subject, formula, fairness, limits, text),
                                  f"bdd for {why}, {enc.state_size:.2e} states")
        if engine == "auto":
            return _explicit(subject, formula, fairness, limits, text,
                             f"explicit for {why}, {enc.state_size:.2e} states")
        return CheckResult("unknown", f"{shown} is not decided by --engine {engine}: the "
                                      "symbolic engines decide only safety LTL formulas "
                                      f"without fairness (this line has {why}); use "
                                      "--engine explicit")
    if depth is None:
        depth = AUTO_DEPTH if engine == "auto" else BMC_DEPTH
    picked = "" if engine != "auto" else (f" [auto: bmc to depth {depth}, for "
                                          f"{enc.state_size:.2e} states]")
    return _bmc_ltl(subject, enc, formula, shown, depth, limits, engine, picked)


def _explicit(subject: Subject, formula: Formula, fairness: Fairness, limits: Limits,
              text: str | None, note: str) -> CheckResult:
    return with_auto_note(check_ltl(subject, formula, fairness, limits, text), note)


def _bmc_ltl(subject: Subject, enc: Z.Encoding, formula: Formula, shown: str, depth: int,
             limits: Limits, engine: Engine, picked: str) -> CheckResult:
    start = time.monotonic()
    deadline = None if limits.timeout is None else start + limits.timeout
    buchi = to_buchi(Not(formula))
    u = Unrolling(enc, buchi, deadline)
    lasso = max(depth, BMC_DEPTH)
    unconfirmed: list[int] = []

    def elapsed() -> str:
        return f"{time.monotonic() - start:.2f} s"

    for d in range(depth + 1):
        if d:
            u.extend()
        r, model, loop = u.sink_now(lasso)
        if r == "sat":
            return _found(subject, u, model, loop, formula, shown, d, elapsed(), picked)
        if r == "timeout":
            upto = f"up to depth {d - 1}" if d else "found"
            return CheckResult("unknown", f"no violation of {shown} {upto}; stopped at the "
                                          "time limit (--timeout)" + picked)
        if r == "open":
            unconfirmed.append(d)
        r = u.violation_now()
        if r == "sat":
            return CheckResult("unknown", f"a variable leaves its range at depth {d} before "
                                          f"{shown} could be decided; --engine explicit "
                                          f"shows the trace{picked}")
        if r == "timeout":
            return CheckResult("unknown", f"no violation of {shown} up to depth {d}; "
                                          "stopped at the time limit (--timeout)" + picked)
    how = "bmc" if engine in ("bmc", "auto") else f"bmc: --engine {engine} proves no LTL formula"
    note = ""
    if unconfirmed:
        note = (f"; a bad prefix of {unconfirmed[0]} reactions exists, but no infinite run "
                f"after it was found within {lasso} reactions")
    return CheckResult("unknown", f"no violation of {shown} up to depth {depth} (bounded "
                                  f"model checking proves nothing beyond it; {how}, "
                                  f"{elapsed()}){note}{picked}")


def _found(subject: Subject, u: Unrolling, model: Any, loop: int, formula: Formula,
           shown: str, n: int, elapsed: str, picked: str) -> CheckResult:
    enc = u.enc
    steps = tuple(enc.step_of(model, u.frames[i], u.xs[i]) for i in range(n))
    final, vals = enc.state_of(model, u.frames[n])
    trace = replayed(subject, Trace(steps, final, vals))
    # the continuation: a lasso after the prefix, so that the run is infinite
    tail, xs = u.tail
    more = tuple(enc.step_of(model, tail[m], xs[m]) for m in range(len(xs)))
    end, end_vals = enc.state_of(model, tail[-1])
    run = replayed(subject, Trace((*steps, *more), end, end_vals, loop))
    letters = _letters(run.steps, enc.names)
    if not _automaton_reaches_sink(u.buchi, letters[:n]):
        raise AssertionError(f"internal error: the prefix found for {shown} is not a bad "
                             "prefix of its automaton")
    if (end, dict(end_vals)) != (run.steps[loop].state, dict(run.steps[loop].vars)):
        raise AssertionError("internal error: the run after the prefix does not close")
    if holds_on_lasso(formula, letters, loop):
        raise AssertionError(f"internal error: a run through the prefix found satisfies "
                             f"{shown}")
    return CheckResult("fails", f"{shown} is violated after {n} reaction"
                                f"{'' if n == 1 else 's'}: every continuation of this prefix "
                                f"violates it (bmc, depth {n}, {elapsed}){picked}",
                       counterexample=trace)

