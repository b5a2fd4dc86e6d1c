"""``--engine bdd``: reachability on binary decision diagrams (``never``, ``always``,
``reachable``, the reachable state count of ``info``), and what the BDD checks share.

The reachable states are computed breadth first, one BDD per layer of new states (the
*frontier*), with the relation of :class:`fsmcheck.compile.bdd.Encoding` conjoined
member by member. A property is checked where the explicit engine checks it: a guard
that reads signals on every reaction of a reachable state, one that does not on every
reachable state; a reaction whose assignments leave a variable's range is a failure of
the model first. The search stops at the first layer that holds a violation, so its
counterexample is a shortest trace: one state of that layer is picked, then, layer by
layer backwards, a reaction of the layer before that leads to it. Every trace is
replayed through the simulator before it is returned.

Limits: ``--timeout``, ``--max-memory``, ``--max-states`` (the exact count of reachable
states found) and ``--max-nodes`` (live nodes of the manager) are checked after every
image; progress goes to stderr with the manager's figures.

Examples
--------
>>> from fsmcheck.lang.loader import load_file
>>> from fsmcheck.model.expr import And, Signal
>>> system = load_file("specs/intersection.fsm").systems["Intersection"]
>>> check_never_bdd(system, And((Signal("sigG"), Signal("pedG")))).status
'holds'
>>> reachable_count(system)
16
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

from ..analyses.info import Info, declared
from ..analyses.simulate import reactions
from ..analyses.statespace import Subject, replayed
from ..compile.bdd import (
    BACKEND,
    Bdd,
    Encoding,
    Unsupported,
    backend_name,
    manager_statistics,
)
from ..engine.limits import Budget, Limits, as_budget, limit_text
from ..model import expr as E
from ..model.machine import Machine
from ..model.trace import Blocked, Step, Trace
from ..results import CheckResult
from .choice import current_progress

Assignment = dict[str, bool]
NODE_COUNT_EVERY = 0.5  # seconds between two readings of the live node count (--max-nodes)


class Stopped(Exception):
    """A limit ended a BDD check: ``limit`` names it."""

    def __init__(self, limit: str):
        self.limit = limit
        super().__init__(limit)


@dataclass
class Session:
    """One check on BDDs: the encoding, the budget (time, memory, states, nodes), and
    the figures for statistics and progress."""

    subject: Subject
    budget: Budget
    enc: Encoding = field(init=False)
    peak: int = 0
    states: int = 0
    depth: int = 0
    phase: str = "reachability"
    next_report: float = 0.0
    next_count: float = 0.0
    reached: Bdd | None = None  # the states reached so far, while reachability runs

    def __post_init__(self) -> None:
        self.next_report = time.monotonic() + self.budget.limits.progress_every
        self.enc = Encoding(self.subject, tick=self._building)

    def _building(self, bdd: Any) -> None:
        """Raise :class:`Stopped` at a limit while the relation is built (time, memory,
        live nodes; token lights 64 take seconds there)."""
        limits = self.budget.limits
        now = time.monotonic()
        if limits.max_nodes is not None and now >= self.next_count:
            self.next_count = now + NODE_COUNT_EVERY
            nodes = manager_statistics(bdd)["nodes"]
            assert isinstance(nodes, int)
            self.peak = max(self.peak, nodes)
            if nodes > limits.max_nodes:
                self.budget.reached = "max-nodes"
                raise Stopped("max-nodes")
        limit = self.budget.tick()
        if limit is not None:
            raise Stopped(limit)

    def tick(self) -> None:
        """Raise :class:`Stopped` at a limit; report progress when it is due."""
        limits = self.budget.limits
        now = time.monotonic()
        if now >= self.next_count:  # reading the node count costs a garbage collection
            self.next_count = now + NODE_COUNT_EVERY
            nodes = self.enc.nodes()
            self.peak = max(self.peak, nodes)
            if limits.max_nodes is not None and nodes > limits.max_nodes:
                self.budget.reached = "max-nodes"
                raise Stopped("max-nodes")
        report = current_progress()
        if report is not None and limits.progress is not None:
            now = time.monotonic()
            if now >= self.next_report:
                self.next_report = now + limits.progress_every
                report(self.progress_text(self.enc.statistics()))
        if limits.max_states is not None and self.states >= limits.max_states:
            self.budget.reached = "max-states"
            raise Stopped("max-states")
        limit = self.budget.tick(None, self.depth)
        if limit is not None:
            raise Stopped(limit)

    def progress_text(self, stats: dict[str, object]) -> str:
        if self.reached is not None and self.phase == "reachability":
            self.states = self.enc.count_states(self.reached)
        return (f"bdd: {self.phase}, depth {self.depth}, {self.states:,} states, "
                f"{stats['nodes']:,} nodes (peak {self.peak:,}), {stats['reorderings']} "
                f"reorderings, {self.budget.elapsed:.1f} s")

    def statistics(self, limit: str | None = None) -> dict[str, object]:
        """What ``--format json`` shows under ``statistics``: the exact state count,
        the manager's peak nodes and reorderings, time and memory."""
        stats = self.enc.statistics()
        self.peak = max(self.peak, int(stats["peak_nodes"]))  # type: ignore[call-overload]
        base = self.budget.statistics(0, self.depth, limit).to_json()
        base.update({"engine": "bdd", "backend": stats["backend"], "states": self.states,
                     "nodes": stats["nodes"], "peak_nodes": self.peak,
                     "reorderings": stats["reorderings"], "bdd_variables": stats["variables"]})
        return base

    def figures(self) -> str:
        """``bdd on CUDD (dd.cudd): 16 states, depth 15, 0.01 s``: the end of a message
        (the node counts, which vary a little with Python's garbage collection, are in
        :meth:`statistics`)."""
        return (f"bdd on {backend_name()}: {self.states:,} states, depth {self.depth}, "
                f"{self.budget.elapsed:.2f} s")

    def stopped(self, limit: str, what: str) -> CheckResult:
        return CheckResult("unknown", f"{what}; stopped at "
                                      f"{limit_text(limit, self.budget.limits)} ({self.figures()})",
                           statistics=self.statistics(limit))

    # -- traces ------------------------------------------------------------------------

    def position_in(self, u: Bdd) -> Assignment:
        return self.enc.pick(u, self.enc.position_vars)

    def state_in(self, u: Bdd) -> Assignment:
        return self.enc.pick(u, self.enc.state_vars)

    def path_to(self, layers: list[Bdd], depth: int, state: Assignment) -> list[Assignment]:
        """Reactions from an initial state to ``state`` (in ``layers[depth]``), one per
        layer: a shortest path."""
        enc = self.enc
        out: list[Assignment] = []
        here = state
        for i in range(depth - 1, -1, -1):
            into = enc.pre(enc.cube(here)) & layers[i]
            a = self.position_in(into)
            out.append(a)
            here = {n: a[n] for n in enc.state_vars}
        return out[::-1]

    def steps(self, positions: list[Assignment]) -> tuple[Step, ...]:
        return tuple(self.enc.step_of(a) for a in positions)

    def trace(self, positions: list[Assignment], final: Assignment,
              loop: int | None = None) -> Trace:
        """The trace of ``positions`` ending in state ``final``, replayed."""
        state, vals = self.enc.state_of(final)
        return replayed(self.subject, Trace(self.steps(positions), state, vals, loop))

    def violation_trace(self, layers: list[Bdd], depth: int, broken: Bdd) -> Trace:
        """A shortest trace that ends blocked by a reaction of ``broken`` (reactions
        whose assignments leave a range) from a state of ``layers[depth]``."""
        a = self.position_in(broken)
        path = self.path_to(layers, depth, {n: a[n] for n in self.enc.state_vars})
        step = self.enc.step_of(a)
        trace = Trace(self.steps(path), step.state, step.vars, None,
                      Blocked(len(path), step.state, step.input, self.violation_text(a)))
        return replayed(self.subject, trace)

    def violation_text(self, a: Assignment) -> str:
        """The simulator's words for the range violation of reaction ``a``."""
        enc = self.enc
        _state, _vals = enc.state_of(a)
        present = frozenset(s for s in enc.inputs if a[enc.input_var[s]])
        emitted: set[str] = set()
        choices = enc.choices_of(a)
        for m, k in zip(enc.machines, choices, strict=True):
            if k < len(m.transitions):
                emitted |= m.transitions[k].outputs
        for j, (m, k) in enumerate(zip(enc.machines, choices, strict=True)):
            if k >= len(m.transitions) or not m.transitions[k].assignments:
                continue
            mode = m.states[enc._number(enc.modes[j].now, a)]
            local = _local_values(enc, j, a)
            mine = (present | emitted) & frozenset(m.inputs)
            for r in reactions(m, mode, mine, local):
                if r.violation is not None and r.transition == m.transitions[k]:
                    return r.violation
        raise AssertionError("internal error: the simulator finds no range violation in "
                             "the reaction the BDD engine reports")


def _local_values(enc: Encoding, j: int, a: Assignment) -> tuple[tuple[str, int | bool], ...]:
    m: Machine = enc.machines[j]
    out: list[tuple[str, int | bool]] = []
    for v in m.variables:
        f = enc.variables[j][v.name]
        n = enc._number(f.now, a)
        out.append((v.name, bool(n) if v.is_bool else n + f.offset))
    return tuple(out)


@dataclass
class Reach:
    """A breadth-first search on BDDs: ``layers[d]`` the states first reached after
    ``d`` reactions, ``reached`` all of them; ``found`` is what stopped it early."""

    layers: list[Bdd]
    reached: Bdd
    complete: bool
    found: tuple[str, int, Bdd] | None = None  # (kind, depth, the states or reactions)


Goal = Callable[[Bdd, int], tuple[str, Bdd] | None]


def reach(s: Session, goal: Goal | None = None, stop_on_violation: bool = True) -> Reach:
    """The reachable states, layer by layer; ``goal(frontier, depth)`` may name what it
    found there (``(kind, set)``), which stops the search. With ``stop_on_violation`` a
    frontier with a reaction that leaves a range stops it too (kind ``violation``).

    Raises
    ------
    Stopped
        At a limit.
    """
    enc = s.enc
    false = enc.bdd.false
    frontier = enc.init & enc.valid
    reached = frontier
    layers = [frontier]
    counting = s.budget.limits.max_states is not None  # else counted once, at the end
    s.depth, s.states = 0, enc.count_states(frontier)
    while frontier != false:
        if goal is not None:
            hit = goal(frontier, s.depth)
            if hit is not None:
                return Reach(layers, reached, False, (hit[0], s.depth, hit[1]))
        if stop_on_violation:
            broken = frontier & enc.violation
            if broken != false:
                return Reach(layers, reached, False, ("violation", s.depth, broken))
        s.tick()
        frontier = enc.post(frontier) & ~reached
        if frontier == false:
            break
        reached |= frontier
        s.reached = reached
        layers.append(frontier)
        s.depth += 1
        if counting:
            s.states += enc.count_states(frontier)
    s.states = enc.count_states(reached)
    s.reached = None
    s.tick()
    return Reach(layers, reached, True)


def positions(s: Session, r: Reach) -> Bdd:
    """The reachable reactions that have a next state (what CTL and LTL range over),
    once the search is complete; the variable order is frozen from here on
    (:meth:`fsmcheck.compile.bdd.Encoding.freeze_order`). They are gathered layer by
    layer: one conjunction of the whole reachable set with the reactions costs more than
    all of these together (token lights 32: 0.28 s against 0.04 s)."""
    enc = s.enc
    enc.freeze_order()
    moves = enc.moves()
    out = enc.bdd.false
    for layer in r.layers:
        out |= layer & moves
    return out


def session(subject: Subject, limits: Limits | Budget | None, shown: str
            ) -> Session | CheckResult:
    """A session for ``subject``, or the ``unknown`` result that says why there is none."""
    budget = as_budget(limits)
    try:
        return Session(subject, budget)
    except Unsupported as err:
        return CheckResult("unknown", f"--engine bdd cannot check {shown}: {err}; "
                                      "use --engine explicit")
    except Stopped as stop:
        stats = budget.statistics(0, 0, stop.limit).to_json()
        stats.update({"engine": "bdd", "backend": BACKEND})
        return CheckResult("unknown", f"{shown} not decided; stopped at "
                                      f"{limit_text(stop.limit, budget.limits)} while the "
                                      f"relation was built (bdd on {backend_name()}, "
                                      f"{budget.elapsed:.2f} s)", statistics=stats)


def _reactions(n: int) -> str:
    return f"{n} reaction{'' if n == 1 else 's'}"


def broken_model(s: Session, r: Reach, shown: str) -> CheckResult:
    """The failure for a range violation (``r.found`` of kind ``violation``)."""
    assert r.found is not None
    _kind, depth, broken = r.found
    trace = s.violation_trace(r.layers, depth, broken)
    assert trace.blocked is not None
    return CheckResult("fails", f"step {len(trace.steps)}: {trace.blocked.reason}, before "
                                f"{shown} could be decided ({s.figures()})",
                       counterexample=trace, statistics=s.statistics())


def check_never_bdd(subject: Subject, guard: E.Expr, limits: Limits | Budget | None = None,
                    text: str | None = None) -> CheckResult:
    """Whether no reachable reaction (or state) satisfies ``guard``, on BDDs."""
    shown = text or E.to_text(guard)
    s = session(subject, limits, shown)
    if isinstance(s, CheckResult):
        return s
    enc = s.enc
    reads_signals = bool(E.signals_of(guard))
    try:
        g = enc.boolean(guard, None)
    except Unsupported as err:
        return CheckResult("unknown", f"--engine bdd cannot check {shown}: {err}")
    false = enc.bdd.false
    moves = enc.moves()

    def goal(frontier: Bdd, depth: int) -> tuple[str, Bdd] | None:
        if reads_signals:
            hit = frontier & moves & g
            return ("reaction", hit) if hit != false else None
        hit = frontier & g
        return ("state", hit) if hit != false else None

    try:
        r = reach(s, goal)
    except Stopped as stop:
        return s.stopped(stop.limit, f"no reaction satisfies {shown} so far")
    if r.found is None:
        return CheckResult("holds", f"no reachable reaction satisfies {shown} "
                                    f"({s.figures()})", statistics=s.statistics())
    kind, depth, hit = r.found
    if kind == "violation":
        return broken_model(s, r, shown)
    if kind == "state":
        end = s.state_in(hit)
        trace = s.trace(s.path_to(r.layers, depth, end), end)
        where = f"the state after {_reactions(depth)}"
    else:
        a = s.position_in(hit)
        path = s.path_to(r.layers, depth, {n: a[n] for n in enc.state_vars})
        trace = s.trace([*path, a], enc.target_of(a))
        where = f"reaction {depth}"
    _confirm(subject, guard, trace, kind == "reaction")
    return CheckResult("fails", f"{shown} holds at {where} (shortest trace: "
                                f"{_reactions(len(trace.steps))}; {s.figures()})",
                       counterexample=trace, statistics=s.statistics())


def check_always_bdd(subject: Subject, guard: E.Expr,
                     limits: Limits | Budget | None = None) -> CheckResult:
    """Whether every reachable reaction (or state) satisfies ``guard``, on BDDs."""
    shown = E.to_text(guard)
    r = check_never_bdd(subject, E.negate(guard), limits, f"!({shown})")
    message = r.message.replace(f"!({shown}) holds at", f"{shown} does not hold at", 1)
    message = message.replace(f"no reachable reaction satisfies !({shown})",
                              f"every reachable reaction satisfies {shown}", 1)
    message = message.replace(f"no reaction satisfies !({shown}) so far",
                              f"every reaction so far satisfies {shown}", 1)
    return CheckResult(r.status, message, r.witnesses, r.counterexample, r.statistics)


def check_reachable_bdd(subject: Subject, target: E.Expr,
                        limits: Limits | Budget | None = None) -> CheckResult:
    """Whether some run reaches a state satisfying ``target`` (its signals read as
    absent, as the explicit engine reads a state), with the shortest trace there."""
    shown = E.to_text(target)
    s = session(subject, limits, shown)
    if isinstance(s, CheckResult):
        return s
    enc = s.enc
    try:
        g = enc.boolean(_absent(target), None)
    except Unsupported as err:
        return CheckResult("unknown", f"--engine bdd cannot check {shown}: {err}")
    false = enc.bdd.false

    def goal(frontier: Bdd, depth: int) -> tuple[str, Bdd] | None:
        hit = frontier & g
        return ("state", hit) if hit != false else None

    try:
        r = reach(s, goal, stop_on_violation=False)
    except Stopped as stop:
        return s.stopped(stop.limit, f"{shown} not reached so far")
    if r.found is None:
        return CheckResult("fails", f"no run reaches {shown} ({s.figures()})",
                           statistics=s.statistics())
    _kind, depth, hit = r.found
    end = s.state_in(hit)
    trace = s.trace(s.path_to(r.layers, depth, end), end)
    _confirm(subject, target, trace, False)
    return CheckResult("holds", f"{shown} is reached after {_reactions(depth)} "
                                f"({s.figures()})", counterexample=trace,
                       statistics=s.statistics())


def _absent(e: E.Expr) -> E.Expr:
    """``e`` with every signal read as absent."""
    from ..model.rewrite import specialise

    return specialise(e, dict.fromkeys(E.signals_of(e), False), {})


def reachable_count(subject: Subject, limits: Limits | Budget | None = None) -> int | None:
    """The exact number of reachable states (modes with valuations), or None when a
    limit stops the search or the encoding does not cover ``subject``."""
    s = session(subject, limits, subject.name)
    if isinstance(s, CheckResult):
        return None
    try:
        reach(s, stop_on_violation=False)
    except Stopped:
        return None
    return s.states


def describe_bdd(subject: Subject, limits: Limits | Budget | None = None) -> Info:
    """What ``fsmcheck info --engine bdd`` reports: the declared parts, the exact number
    of reachable states (a Python integer), the reachable reactions (a state, a value
    of every input, the transition each member takes) and how many leave a range, the
    depth of the search (the diameter from the initial states), and the manager's
    figures. A limit leaves the counts of what was reached so far.

    Raises
    ------
    Unsupported
        For a model the encoding does not cover.

    Examples
    --------
    >>> from fsmcheck.lang.loader import load_file
    >>> i = describe_bdd(load_file("specs/intersection.fsm").systems["Intersection"])
    >>> i.states, i.reachable, i.diameter, i.complete
    (24, 16, 15, True)
    """
    static = declared(subject)
    budget = as_budget(limits)
    try:
        s = Session(subject, budget)
    except Stopped as stop:
        return Info(**static, reachable=0, transitions=0, diameter=0, violations=0,
                    complete=False, limit=stop.limit, seconds=budget.elapsed,
                    engine=f"bdd on {backend_name()}", memory=budget.peak,
                    bdd={"backend": BACKEND, "phase": "building the relation"})
    enc = s.enc
    limit: str | None = None
    try:
        r = reach(s, stop_on_violation=False)
        reached = r.reached
    except Stopped as stop:
        limit = stop.limit
        reached = s.reached if s.reached is not None else enc.init & enc.valid
    s.states = enc.count_states(reached)
    moves = enc.moves()
    reactions = enc.count_over(reached & moves, enc.position_vars)
    violations = enc.count_over(reached & enc.violation, enc.position_vars)
    stats = s.statistics(limit)
    figures = {k: stats[k] for k in ("backend", "peak_nodes", "nodes", "reorderings",
                                     "bdd_variables")}
    return Info(**static, reachable=s.states, transitions=reactions, diameter=s.depth,
                violations=violations, complete=limit is None, limit=limit,
                seconds=budget.elapsed, engine=f"bdd on {backend_name()}",
                memory=int(stats["resident_memory"]),  # type: ignore[call-overload]
                bdd=figures)


def _confirm(subject: Subject, guard: E.Expr, trace: Trace, on_reaction: bool) -> None:
    """The reference semantics agrees that the end of ``trace`` satisfies ``guard``."""
    if on_reaction:
        step = trace.steps[-1]
        state, vals, present = step.state, step.vars, step.input | step.output
    else:
        state, vals, present = trace.final, trace.final_vars, frozenset()
    states: dict[str | None, str] = {None: state, subject.name: state} \
        if isinstance(subject, Machine) else dict(getattr(state, "parts", ()))
    if not E.holds(guard, present, dict(vals), states):
        raise AssertionError(f"internal error: the BDD engine and the reference semantics "
                             f"disagree on {E.to_text(guard)}")

