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
- :mod:`.ltl_product`: its product with the state space, built breadth first, a
  frontier at a time with numpy where the space allows it, as CSR arrays;
- :mod:`.ltl_emptiness`: an accepting strongly connected component of the product
  (scipy's strong components, in C, on large products);
- :mod:`.ltl_lasso`: the evidence, a lasso (stem, then a cycle that meets every
  acceptance set and fairness guard) or, when the negation is a co-safety formula (a
  safety property was violated), the shortest bad prefix: every continuation of it
  violates the property; both replayed through the simulator, a lasso also re-evaluated
  by the reference semantics :func:`holds_on_lasso`.

A safety property (a co-safe negation, no fairness) needs no components: it fails
exactly when the search reaches a state whose automaton node is a sink (nothing more is
required) and from which the system can go on forever, and the search stops at the first
such state, in breadth-first order. Any other formula needs accepting cycles: the search
looks for them each time the product explored has grown fourfold (at the end of a
level) and when it is complete, so a violation is often found before the whole product
is built.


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

import dataclasses
from collections.abc import Callable

from ..analyses.statespace import Subject, replayed, stopped, trace_to, unknown
from ..engine.component import VIOLATION
from ..engine.limits import Budget, LimitReached, Limits, as_budget, format_size, limit_text
from ..engine.model import StateSpace
from ..engine.search import Search, explore
from ..lang.formula import Formula, Not, to_string
from ..model import expr as E
from ..results import CheckResult
from .fairness import Fairness
from .ltl_emptiness import AcceptingCycles, viable_nodes
from .ltl_lasso import (
    confirm_lasso,
    find_lasso,
    go_on_forever,
    holds_on_lasso,
    path_to,
    to_trace,
    violation_trace,
)
from .ltl_normal import is_cosafe, nnf, simplify
from .ltl_product import Product, ProductGraph, ProductLimit, continues
from .ltl_tableau import Buchi, TableauLimit, to_buchi

__all__ = ["Buchi", "check_ltl", "holds_on_lasso", "is_cosafe", "nnf", "simplify", "to_buchi"]

FIRST_CHECK = 4096  # states expanded before the first look for an accepting cycle
GROWTH = 4  # then each time the product explored has grown this much
CONTINUE_BUDGET = 5_000  # system states a search may visit to show that a prefix goes on
EARLY_CHECKS = 16  # bad-prefix ends tried that way before the product is complete

LIMITS = ("max-states", "timeout", "max-memory")


def check_ltl(subject: Subject, formula: Formula, fairness: Fairness | None = None,
              limits: Limits | Budget | None = None, text: str | None = None, *,
              vector: bool | None = None) -> CheckResult:
    """Whether every infinite (fair) run of ``subject`` satisfies ``formula``.

    Returns a result whose counterexample is a lasso (``loop_start`` set) or, for a
    violated safety property without fairness, the shortest bad prefix. ``vector``
    forces the numpy expansion of the product on or off (by default it is used once the
    product is large; the verdict and the evidence are the same either way). The limits
    (the command line's by default) bound the automaton's construction, the product and
    its emptiness check together.
    """
    shown = text or to_string(formula)
    budget = as_budget(limits)
    fairness = fairness or Fairness()
    negation = Not(formula)
    try:
        buchi = to_buchi(negation, fairness.guards, budget)
    except TableauLimit as stop:
        return CheckResult("unknown", f"{shown} was not checked: the automaton of its "
                                      f"negation was stopped at {budget.describe()} after "
                                      f"{stop.size}",
                           statistics=budget.statistics(stop.nodes).to_json())
    observed = frozenset().union(*(E.signals_of(a) for a in buchi.atoms))
    space = StateSpace(subject, observed)
    check = _Check(subject, space, buchi, fairness, budget, shown, vector)
    try:
        if not fairness and is_cosafe(simplify(negation)):
            return check.safety()
        return check.liveness(formula)
    except ProductLimit as stop:
        return CheckResult("unknown", f"no violation of {shown} found so far: {stop} "
                                      f"(after {check.sized()})")


RANGE_CHECK_CODES = 1 << 12  # local states of a member looked at for a range violation


def _can_leave_range(space: StateSpace) -> bool:
    """Whether some member has a reaction, from any local state, whose assignments leave
    a variable's range (members with more than :data:`RANGE_CHECK_CODES` local states
    are assumed to)."""
    for comp in space.components:
        if not comp.variables:
            continue
        if comp.size > RANGE_CHECK_CODES:
            return True
        if any(r.target == VIOLATION for code in range(comp.size)
               for _c, _v, reactions in comp.cubes(code) for r in reactions):
            return True
    return False


class _Check:
    """One ``check_ltl``: the product search and the result it leads to."""

    def __init__(self, subject: Subject, space: StateSpace, buchi: Buchi, fairness: Fairness,
                 budget: Budget, shown: str, vector: bool | None):
        self.subject, self.space, self.buchi, self.fairness = subject, space, buchi, fairness
        self.budget, self.shown, self.vector = budget, shown, vector
        self.product: Product | None = None
        self.counted: tuple[int, int] | None = None  # states and depth, when on workers

    def explore(self, edges: bool, goals: frozenset[int] = frozenset(),
                on_goal: Callable[[int], bool] | None = None,
                on_level: Callable[[], bool] | None = None,
                stop_on_violation: bool = True) -> tuple[Product, str]:
        p = self.product = Product(self.subject, self.space, self.buchi, self.fairness,
                                   edges=edges, vector=self.vector)
        return p, p.explore(self.budget, goals=goals, on_goal=on_goal, on_level=on_level,
                            stop_on_violation=stop_on_violation)

    def sized(self) -> str:
        p, n = self.product, self.buchi.size
        counted = self.counted or ((p.graph.count, p.graph.depth) if p is not None else None)
        states = "no product" if counted is None else \
            f"{counted[0]:,} product states, depth {counted[1]}"
        return f"{states}, automaton of {n} node{'' if n == 1 else 's'}"

    def ended(self, how: str) -> CheckResult | None:
        """The result of a search that ended at a violation or a limit."""
        p = self.product
        assert p is not None
        if how == "violation":
            assert p.violation is not None
            i, e = p.violation
            trace = violation_trace(p, self.subject, i, e)
            return CheckResult("fails", f"step {len(trace.steps)}: "
                                        f"{trace.blocked.reason if trace.blocked else ''}, "
                                        f"before {self.shown} could be decided",
                               counterexample=trace)
        if how in LIMITS:
            return self.unknown(how)
        return None

    def unknown(self, limit: str) -> CheckResult:
        """The inconclusive verdict at ``limit``, with what had been explored."""
        p, budget = self.product, self.budget
        states, depth = self.counted or ((p.graph.count, p.graph.depth) if p is not None
                                         else (0, 0))
        stats = budget.statistics(states, depth, limit)
        spent = {"timeout": f", in {stats.seconds:.2f} s",
                 "max-memory": f", {format_size(stats.resident)} resident"}.get(limit, "")
        return CheckResult("unknown", f"no violation of {self.shown} found so far; stopped "
                                      f"at {limit_text(limit, budget.limits)} after "
                                      f"{self.sized()}{spent}", statistics=stats.to_json())

    def holds(self) -> CheckResult:
        """Holds, unless a reachable reaction leaves a variable's range."""
        broken = self.range_violation()
        if broken is not None:
            return broken
        p = self.product
        assert p is not None
        note = ""
        if p.deadlocks:
            n = len(p.deadlocks)
            note = (f"; {n} reachable state{'s have' if n > 1 else ' has'} no reaction: "
                    "runs that stop there are finite and not checked")
        return CheckResult("holds", f"{self.shown} holds on {self.fairness.describe()} "
                                    f"({self.sized()}){note}")

    def range_violation(self) -> CheckResult | None:
        """A failure when some reachable reaction leaves a variable's range, as for CTL
        and invariants (the model breaks before the property matters), "unknown" when a
        limit stops the search for one, None when there is none. The product meets only
        the reactions on runs the automaton follows, so the engine's reachability looks
        for them, unless no member has a reaction that can leave a range at all."""
        if not _can_leave_range(self.space):
            return None
        search = explore(StateSpace(self.subject), self.budget)
        f = search.found
        if f is not None:
            broken = replayed(self.subject, trace_to(search, f.index, f.edge))
            assert broken.blocked is not None
            return CheckResult("fails", f"step {len(broken.steps)}: {broken.blocked.reason}, "
                                        f"before {self.shown} could be decided",
                               counterexample=broken)
        if not search.complete:
            return unknown(search, f"{self.shown} holds on the runs explored, but the search "
                                   f"for range violations stopped; {stopped(search)}")
        return None

    def safety(self) -> CheckResult:
        """A co-safe negation without fairness: the first state found whose node is a
        sink and from which the system goes on forever ends a shortest bad prefix."""
        on_workers = self.safety_on_workers()
        if on_workers is not None:
            return on_workers
        sinks = self.buchi.sinks
        found: list[int] = []  # the bad prefix's end
        open_from: list[int] = []  # the first end a bounded search could not decide
        tried = [0]

        def on_goal(n: int) -> bool:
            if open_from:
                return False
            p = self.product
            assert p is not None
            tried[0] += 1
            goes_on = continues(p, p.code(n), CONTINUE_BUDGET) \
                if tried[0] <= EARLY_CHECKS else None
            if goes_on is None:
                open_from.append(n)
            elif goes_on:
                found.append(n)
            return bool(goes_on)

        p, how = self.explore(False, sinks, on_goal)
        if how in LIMITS:
            return self.unknown(how)
        if not found and open_from:
            if how == "complete" and not p.dead_goal:
                found.append(open_from[0])  # every state in the sinks' part has a way on
            else:
                how = self.decide(open_from[0], found)
        if not found:
            return self.ended(how) or self.holds()
        return self.bad_prefix(found[0])

    def bad_prefix(self, end: int) -> CheckResult:
        """The failure whose counterexample is the path to product state ``end``."""
        p = self.product
        assert p is not None
        path = path_to(p, end)
        trace = to_trace(p, self.subject, path, end, None)
        n = len(path)
        return CheckResult("fails", f"{self.shown} is violated after {n} reaction"
                                    f"{'' if n == 1 else 's'}: every continuation of this "
                                    "prefix violates it", counterexample=trace)

    def safety_on_workers(self) -> CheckResult | None:
        """:meth:`safety` with the product searched on the workers that ``--workers`` or
        ``--scheduler`` give (:func:`fsmcheck.engine.parallel.explore_partitioned`: in
        shared memory on worker processes when the product has at most 2^26 possible
        states, else by owners), when the product has its numpy expansion; None
        otherwise. The same verdict and counterexample: the bad-prefix ends are tried in
        the single search's order, and a path is rebuilt in a product of its states
        alone."""
        from ..engine.parallel import explore_partitioned
        from ..engine.workers import current_workers

        workers = current_workers()
        if not workers.distributed or self.vector is False:
            return None
        p = Product(self.subject, self.space, self.buchi, self.fairness, edges=False,
                    vector=self.vector)
        size = self.space.size * p.nq
        if not workers.wanted(size):
            return None
        if p.vector_reason is not None:
            workers.used.append(f"one worker (ltl safety: {p.vector_reason})")
            return None
        where: object = "processes" if workers.cluster is None else workers.cluster
        parts = workers.count if workers.cluster is None else workers.cluster.parts
        import numpy as np

        from .ltl_product import ProductExpansion

        self.product = p
        nq, sinks = p.nq, self.buchi.sinks
        sink_nodes = np.array(sorted(sinks), dtype=np.int64)
        open_from: list[int] = []  # the first end a bounded search could not decide
        paths: dict[int, list[int]] = {}  # the path to it, filled in at the end
        tried = 0

        def accept(key: int) -> bool | None:
            nonlocal tried
            tried += 1
            goes_on = continues(p, key // nq, CONTINUE_BUDGET) \
                if tried <= EARLY_CHECKS else None
            if goes_on is None:
                open_from.append(key)
                paths[key] = []
            return goes_on

        initial = list(dict.fromkeys(c * nq + q for c in self.space.initial()
                                     for q in self.buchi.initial))
        facts: list[dict[str, object]] = []
        s = explore_partitioned(
            self.space, self.budget, parts=parts, where=where,
            state_goal=lambda key: key % nq in sinks,
            state_goal_array=lambda keys: np.isin(keys % nq, sink_nodes),
            edge_goal=None, edge_goal_array=None, stop_on_violation=True,
            report=workers.report, initial=initial, size=size,
            expansion=lambda budget: ProductExpansion(p, sinks, budget), accept=accept,
            facts=facts, paths=paths)
        workers.used.append(s.engine)
        for f in facts:
            p.deadlocks.update(f.get("deadlocks", ()))  # type: ignore[arg-type]
            p.dead_goal |= bool(f.get("dead_goal"))
        self.counted = (s.count, s.depth)
        result = self.decided_on_workers(s, open_from, paths)
        stats = dict(result.statistics or {})
        stats["parallel"] = s.parallel  # what the workers held, as for the invariants
        return dataclasses.replace(result, statistics=stats)

    def decided_on_workers(self, s: Search, open_from: list[int],
                           paths: dict[int, list[int]]) -> CheckResult:
        """The verdict of :meth:`safety_on_workers`'s search ``s``: as :meth:`safety`
        decides it, from the goal accepted, the first bad-prefix end left undecided
        (``open_from``) and the path to it (``paths``)."""
        p = self.product
        assert p is not None
        if s.limit is not None:
            return self.unknown(s.limit)
        if s.found is not None and not (open_from and s.found.reason == "violation"):
            self._path_graph(list(s.states))
            end = len(s.states) - 1
            if s.found.reason == "violation":
                p.violation = (end, p.violating(end))
                result = self.ended("violation")
                assert result is not None
                return result
            return self.bad_prefix(end)
        if open_from:
            keys = paths[open_from[0]]
            if s.found is None and not p.dead_goal:  # complete: every sink state goes on
                self._path_graph(keys)
                return self.bad_prefix(len(keys) - 1)
            self.counted = None
            found: list[int] = []
            how = self.decide(0, found, open_from[0])  # (one worker: it needs the graph)
            if found:
                return self.bad_prefix(found[0])
            return self.ended(how) or self.holds()
        return self.holds()

    def _path_graph(self, keys: list[int]) -> None:
        """The product's graph replaced by the path ``keys`` alone (state ``i`` the
        parent of ``i + 1``): what a counterexample reads."""
        p = self.product
        assert p is not None
        g = ProductGraph(p.nq, p.acc_bits, False)
        for i, key in enumerate(keys):
            g.keys.append(key)
            g.parent.append(i - 1)
        p.graph = g

    def decide(self, first: int, found: list[int], key: int | None = None) -> str:
        """The same search again, with its graph and past range violations: the first
        bad-prefix end from ``first`` on that goes on forever (appended to ``found``)
        unless a range violation comes before it. Returns how the search ended."""
        import numpy as np

        p, how = self.explore(True, stop_on_violation=False)
        if how in LIMITS:
            return how
        g = p.graph
        if key is not None:  # the first end given by its key: its number here
            first = int(np.flatnonzero(g.view("keys") == key)[0])
        ends = np.flatnonzero(go_on_forever(p) & np.isin(
            g.view("keys") % p.nq, np.array(sorted(self.buchi.sinks), dtype=np.int64)))
        ends = ends[ends >= first]
        v = p.violation
        if len(ends) and (v is None or g.parent[int(ends[0])] < v[0]):
            found.append(int(ends[0]))
            return "goal"
        return "complete" if v is None else "violation"

    def liveness(self, formula: Formula) -> CheckResult:
        """Any other formula: an accepting cycle of the product, as a lasso."""
        viable = viable_nodes(self.buchi)
        cycles: AcceptingCycles | None = None
        component = None
        next_check = FIRST_CHECK

        def on_level() -> bool:
            nonlocal component, cycles, next_check
            p = self.product
            assert p is not None
            if p.graph.expanded < next_check:
                return False
            next_check = GROWTH * p.graph.expanded
            cycles = cycles or AcceptingCycles(p, viable)
            component = cycles.find(self.budget)
            return component is not None

        p, how = self.explore(bool(viable), on_level=on_level if viable else None)
        stopped = self.ended(how)
        if stopped is not None:
            return stopped
        if how == "complete" and viable:
            try:
                component = (cycles or AcceptingCycles(p, viable)).find(self.budget)
            except LimitReached as stop:
                return self.unknown(stop.limit)
        if component is None:
            return self.holds()
        path, loop = find_lasso(p, component)
        trace = to_trace(p, self.subject, path, path[loop][0], loop)
        confirm_lasso(formula, p, path, loop, self.fairness)
        cycle = len(path) - loop
        return CheckResult("fails", f"{self.shown} fails on a run that repeats from step "
                                    f"{loop} (a cycle of {cycle} reaction"
                                    f"{'' if cycle == 1 else 's'}; "
                                    f"{self.fairness.describe()})", counterexample=trace)
