"""LTL model checking: whether every infinite run of a machine or system satisfies a
formula.

A run of a machine or system is the sequence of its reactions; position ``i`` is
reaction ``i`` (the state and variables before it, the signals present in it), as for
invariants. A formula holds when every infinite run (every fair one, with fairness)
satisfies it. Runs that stop (a state without a reaction) are finite and are not runs
in this sense; the result says when the model has such states.

The check is made of one module per concern:

- :mod:`.ltl_normal`: the negation of the formula in negation normal form, simplified;
- :mod:`.ltl_tableau`: the tableau of Gerth, Peled, Vardi and Wolper (1995), a
  generalised Büchi automaton whose nodes carry the literals that must hold;
- :mod:`.ltl_product`: its product with the state space, built on the fly;
- :mod:`.ltl_emptiness`: an accepting strongly connected component of the product;
- :mod:`.ltl_lasso`: the evidence, a lasso (stem, then a cycle that meets every
  acceptance set and fairness guard) or, when the negation is a co-safety formula (a
  safety property was violated), the shortest bad prefix: every continuation of it
  violates the property; both replayed through the simulator.

Examples
--------
>>> from fsmcheck.lang.loader import load_file
>>> from fsmcheck.lang.formula import parse
>>> light = load_file("specs/traffic_light.fsm").machine("TrafficLight")
>>> check_ltl(light, parse("G (sigY -> X (sigY || sigR))")).status
'holds'
>>> r = check_ltl(light, parse("G F sigG"))
>>> r.status, r.counterexample.loop_start
('fails', 1)
"""

from __future__ import annotations

from ..analyses.statespace import Subject, replayed, step_of, stopped, trace_to
from ..engine.model import StateSpace
from ..engine.search import Limits, current_limits, explore
from ..lang.formula import Formula, Not, to_string
from ..model import expr as E
from ..model.trace import Blocked, Trace
from ..results import CheckResult
from .fairness import Fairness
from .ltl_emptiness import find_accepting_scc
from .ltl_lasso import confirm_lasso, continues, find_lasso, holds_on_lasso, shortest_path, to_trace
from .ltl_normal import is_cosafe, nnf, simplify
from .ltl_product import Product
from .ltl_tableau import Buchi, to_buchi

__all__ = ["Buchi", "check_ltl", "holds_on_lasso", "is_cosafe", "nnf", "simplify", "to_buchi"]


def check_ltl(subject: Subject, formula: Formula, fairness: Fairness | None = None,
              limits: Limits | None = None, text: str | None = None) -> CheckResult:
    """Whether every infinite (fair) run of ``subject`` satisfies ``formula``.

    Returns a result whose counterexample is a lasso (``loop_start`` set) or, for a
    violated safety property without fairness, the shortest bad prefix.
    """
    shown = text or to_string(formula)
    limits = limits or current_limits()
    fairness = fairness or Fairness()
    buchi = to_buchi(Not(formula), fairness.guards)
    observed = frozenset().union(*(E.signals_of(a) for a in buchi.atoms))
    space = StateSpace(subject, observed)
    p = Product(space, buchi, fairness)
    res = find_accepting_scc(p, limits)
    runs = fairness.describe()
    sized = (f"{res.states:,} product states, automaton of {buchi.size} "
             f"node{'' if buchi.size == 1 else 's'}")
    if p.violation is not None:
        key, e = p.violation
        found = shortest_path(p, p.initial(), key.__eq__, None)
        assert found is not None
        steps = tuple(step_of(space, k // p.nq, e2) for k, e2 in found[0])
        last = step_of(space, key // p.nq, e)
        reason = e.violation or "a variable leaves its range"
        trace = replayed(subject, Trace(steps, last.state, last.vars, None,
                                        Blocked(len(steps), last.state, last.input, reason)))
        return CheckResult("fails", f"step {len(steps)}: {reason}, before {shown} could be "
                                    "decided", counterexample=trace)
    if res.accepting is None:
        if not res.complete:
            why = {"max-states": "the state limit (--max-states)",
                   "timeout": "the time limit (--timeout)"}.get(res.limit or "", "a limit")
            return CheckResult("unknown", f"no violation of {shown} found so far; stopped at "
                                          f"{why} after {sized}")
        broken = _range_violation(subject, shown, limits)
        if broken is not None:
            return broken
        note = ""
        if p.deadlocks:
            note = (f"; {p.deadlocks} reachable state{'s have' if p.deadlocks > 1 else ' has'}"
                    " no reaction: runs that stop there are finite and not checked")
        return CheckResult("holds", f"{shown} holds on {runs} ({sized}){note}")
    if not fairness and is_cosafe(simplify(Not(formula))) and buchi.sinks:
        sinks, nq = buchi.sinks, p.nq
        found = shortest_path(p, p.initial(), lambda k: k % nq in sinks, None)
        if found is not None and continues(p, found[1] // nq):
            path, end = found
            trace = to_trace(p, subject, path, end, None)
            n = len(path)
            return CheckResult("fails", f"{shown} is violated after {n} reaction"
                                        f"{'' if n == 1 else 's'}: every continuation of "
                                        "this prefix violates it", counterexample=trace)
    path, loop = find_lasso(p, res.accepting)
    end = path[loop][0]
    trace = to_trace(p, subject, path, end, loop)
    confirm_lasso(formula, p, path, loop, fairness)
    cycle = len(path) - loop
    return CheckResult("fails", f"{shown} fails on a run that repeats from step {loop} "
                                f"(a cycle of {cycle} reaction{'' if cycle == 1 else 's'}; "
                                f"{runs})", counterexample=trace)


def _range_violation(subject: Subject, shown: str, limits: Limits) -> CheckResult | None:
    """A failure when some reachable reaction leaves a variable's range (as for CTL and
    invariants: the model breaks before the property matters), "unknown" when a limit
    stops the search for one, None when there is none. The product explores only the
    runs the automaton follows, so a violation on a run that satisfies the formula is
    found here, by the engine's reachability."""
    search = explore(StateSpace(subject), limits)
    f = search.found
    if f is not None:
        broken = replayed(subject, trace_to(search, f.index, f.edge))
        assert broken.blocked is not None
        return CheckResult("fails", f"step {len(broken.steps)}: {broken.blocked.reason}, "
                                    f"before {shown} could be decided", counterexample=broken)
    if not search.complete:
        return CheckResult("unknown", f"{shown} holds on the runs explored, but the search "
                                      f"for range violations stopped; {stopped(search)}")
    return None
