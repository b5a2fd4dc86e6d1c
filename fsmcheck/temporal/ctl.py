"""CTL model checking by fixpoint labelling of the reachable reaction graph.

The Kripke structure. A *position* is a reaction, as in LTL and invariants: a reachable
state (its mode and variables), an input symbol, and the transition taken (one per member
in a system). Its atoms are those of a guard in a ``check``: the state and the variables
before the reaction, and the signals present in it (the inputs of the symbol and the
outputs emitted). The successors of a position are the reactions of the state it leads
to. (Reactions that differ only in inputs no atom reads are one node: they have the same
atoms and the same successors, so no CTL formula tells them apart.)

Paths and fairness. A path is an infinite sequence of positions, each a successor of the
one before. With ``fair`` declarations only fair paths count: every fair guard holds at
infinitely many of its positions. Every path quantifier ranges over the fair paths from a
position (``EX f``: some successor satisfies ``f`` and starts a fair path). A position
that starts no fair path, a reaction into a dead end (a state without reactions) or into
a part of the graph that no fair path leaves, satisfies every ``A`` formula and no ``E``
formula; its atoms are read as anywhere else.

The verdict. The *initial positions* are the reactions of the initial states that start
a fair path; a formula holds when it holds at every initial position (vacuously when
there is none), with no special rule for the top of a formula. The universal operators
are the duals of the existential ones, so ``EF f`` and ``!AG !f``, ``EX f`` and
``!AX !f``, ``E[f U g]`` and ``!A[!g W (!f && !g)]`` hold at the same positions, the
initial ones included: each pair has one verdict. ``EX f`` at an
initial position is about the second reaction. To say that ``green`` is possible from
the start (on some run, not on every one), write ``check not ctl AG !green``: it holds
when some initial position satisfies ``EF green``, and its evidence is the path there.

A failing formula whose top is universal (``AG``, ``AF``, ``AX``, ``A[f U g]``,
``A[f W g]``, or the negation of an existential one) comes with a counterexample from the
initial position where it fails (a path, or a lasso for ``AF`` and ``A[f U g]``), and a
holding existential one (``EF``, ``EG``, ``EX``, ``E[f U g]``, ``E[f W g]``) with a
witness from the first initial position, both replayed through the simulator.

How it is computed. A complete exploration numbers the reachable states (a frontier at a
time with numpy on large systems); their reactions become arrays
(:mod:`fsmcheck.engine.graph`), and every operator is a fixpoint over those arrays in C
(:mod:`.ctl_graph`): ``EX`` and ``E[f U g]`` by steps and breadth-first search backwards,
fair ``EG`` by strongly connected components (Clarke, Emerson and Sistla), evidence by
breadth-first search forwards. ``--max-states``, ``--timeout`` and ``--max-memory`` hold
throughout: past one, during the exploration, the arrays or a fixpoint, the result is
``unknown`` with what was done. numpy and scipy are loaded by the first CTL check.

Examples
--------
>>> from fsmcheck.lang.loader import load_file
>>> from fsmcheck.lang.formula import parse, states_named
>>> light = load_file("specs/traffic_light.fsm").machine("TrafficLight")
>>> states = states_named(light.states)
>>> check_ctl(light, parse("AG EF green", "ctl", atom=states)).status
'holds'
>>> r = check_ctl(light, parse("AF green", "ctl", atom=states))
>>> r.status, r.counterexample.loop_start
('fails', 0)
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import TYPE_CHECKING

from ..analyses.statespace import (
    Subject,
    explored,
    replayed,
    step_of,
    stopped,
    trace_to,
    unknown,
)
from ..engine.limits import Budget, LimitReached, Limits, as_budget
from ..engine.model import StateSpace
from ..engine.search import Search, explore
from ..lang.formula import (
    Always,
    Eventually,
    Formula,
    Next,
    Not,
    Quantified,
    Until,
    WeakUntil,
    atoms,
    to_string,
)
from ..model import expr as E
from ..model.trace import Step, Trace, Valuation, format_symbol
from ..results import CheckResult
from .fairness import Fairness

if TYPE_CHECKING:
    from ..engine.graph import ReactionGraph
    from .ctl_graph import Labelling, Sat


@dataclass(frozen=True, slots=True)
class Position:
    """A reachable reaction, as :func:`satisfaction` labels it: ``step`` (the state, its
    variables, the inputs present and the outputs emitted), the state it leads to, and
    ``reads``, the inputs whose presence the position fixes (the others may be present
    or absent: no atom reads them and the reaction does not depend on them)."""

    step: Step
    target: str
    target_vars: Valuation
    reads: frozenset[str]
    fair: bool  # whether a fair path starts here


@dataclass(frozen=True, slots=True)
class _Labelled:
    """A complete exploration, its reaction graph, and the labels on it."""

    search: Search
    graph: ReactionGraph
    labels: Labelling


def satisfaction(subject: Subject, formula: Formula, fairness: Fairness | None = None,
                 limits: Limits | Budget | None = None
                 ) -> list[tuple[Position, bool]] | CheckResult:
    """Every position of ``subject`` and whether ``formula`` holds there; a
    :class:`CheckResult` instead when the positions cannot all be labelled (a range
    violation, a limit)."""
    built = _labelled(subject, formula, fairness or Fairness(), limits, to_string(formula))
    if isinstance(built, CheckResult):
        return built
    graph, labels = built.graph, built.labels
    sat = labels.sat(formula)
    space = graph.space
    out = []
    for n in range(graph.size):
        e = graph.edge(n)
        target, target_vars = space.show(int(graph.states[graph.target[n]]))
        out.append((Position(step_of(space, int(graph.states[graph.source[n]]), e), target,
                             target_vars, space.symbol(e.care & space.input_mask),
                             bool(labels.fair[n])), bool(sat[n])))
    return out


def _labelled(subject: Subject, formula: Formula, fairness: Fairness,
              limits: Limits | Budget | None, shown: str) -> _Labelled | CheckResult:
    """``formula`` labelled on the reaction graph of ``subject``, or the result that says
    why it is not (a range violation on the way, a limit)."""
    from ..engine.graph import reaction_graph  # numpy
    from .ctl_graph import Labelling  # scipy

    budget = as_budget(limits)  # one budget: the exploration, the arrays, the fixpoints
    observed = frozenset().union(*(E.signals_of(a) for a in [*atoms(formula),
                                                              *fairness.guards]))
    space = StateSpace(subject, observed)
    # The exploration needs no observed inputs (they split reactions, not states), and
    # without them it runs a frontier at a time; the graph splits the reactions.
    search = explore(StateSpace(subject) if space.observe_mask else space, budget)
    f = search.found
    if f is not None:  # a range violation: the model breaks before the property matters
        broken = replayed(subject, trace_to(search, f.index, f.edge))
        assert broken.blocked is not None
        return CheckResult("fails", f"step {len(broken.steps)}: {broken.blocked.reason}, "
                                    f"before {shown} could be decided", counterexample=broken)
    if not search.complete:
        return unknown(search, f"{shown} not decided; {stopped(search)}")
    doing = "listing the reactions"
    try:
        graph = reaction_graph(space, search, budget)
        doing = "labelling the formula"
        labels = Labelling(graph, fairness.guards, budget, search.depth)
        labels.sat(formula)
    except LimitReached as stop:
        at = dataclasses.replace(search, limit=stop.limit, seconds=budget.elapsed,
                                 resident=budget.statistics(search.count).resident)
        return unknown(at, f"{shown} not decided; {stopped(at)}, while {doing}")
    return _Labelled(search, graph, labels)


def check_ctl(subject: Subject, formula: Formula, fairness: Fairness | None = None,
              limits: Limits | Budget | None = None, text: str | None = None) -> CheckResult:
    """Whether ``formula`` holds at every initial position of ``subject``: at every
    reaction of an initial state that starts a fair run (see the module docstring)."""
    import numpy as np

    shown = text or to_string(formula)
    fairness = fairness or Fairness()
    built = _labelled(subject, formula, fairness, limits, shown)
    if isinstance(built, CheckResult):
        return built
    graph, labels, search = built.graph, built.labels, built.search
    sat = labels.sat(formula)
    runs = fairness.describe()
    size = f"{graph.size:,} positions, {explored(search)}"
    first = graph.first
    numbers = [search.index[c] for c in dict.fromkeys(graph.space.initial())]
    starts = [n for i in numbers for n in range(int(first[i]), int(first[i + 1]))
              if labels.fair[n]]
    if not starts:
        return CheckResult("holds", f"{shown} holds vacuously: no initial reaction starts "
                                    f"a run ({runs}; {size})")
    bad = np.asarray(starts)[~sat[starts]]
    if len(bad):
        at = int(bad[0])
        trace = _evidence(labels, subject, formula, at, holds=False)
        return CheckResult("fails", f"{shown} fails at the initial reaction "
                                    f"{_reaction_text(graph, at)} ({runs}; {size})",
                           counterexample=trace)
    trace = _evidence(labels, subject, formula, starts[0], holds=True)
    return CheckResult("holds", f"{shown} holds at every initial reaction ({runs}; {size})",
                       counterexample=trace)


def _reaction_text(graph: ReactionGraph, node: int) -> str:
    """The reaction of ``node`` in the seed's notation, ``(input, state, output)``."""
    step = step_of(graph.space, int(graph.states[graph.source[node]]), graph.edge(node))
    return (f"({format_symbol(step.input, graph.space.inputs)}, {step.state}, "
            f"{format_symbol(step.output)})")


def _evidence(labels: Labelling, subject: Subject, f: Formula, start: int,
              holds: bool) -> Trace | None:
    """A counterexample (``holds`` False) or witness for ``f`` at position ``start``;
    None for formulas whose evidence is not one run (boolean combinations, atoms)."""
    found = _evidence_nodes(labels, f, start, holds)
    if found is None:
        return None
    return _trace_of(labels.g, subject, *found)


def _evidence_nodes(labels: Labelling, f: Formula, start: int,
                    holds: bool) -> tuple[list[int], int | None] | None:
    """The positions of one run from ``start`` that shows ``f`` holding (``holds``) or
    failing there, and where its loop starts (None: a finite path)."""
    if isinstance(f, Not):
        return _evidence_nodes(labels, f.arg, start, not holds)
    # The run to show is always the witness of an existential formula: of ``f`` when an
    # ``E`` formula holds, of its dual when an ``A`` formula fails.
    if not isinstance(f, Quantified) or (f.path == "A") == holds:
        return None  # no single run shows it: a formula about every run holds, ...
    inner = f.arg
    fair = labels.fair

    def shown(x: Formula) -> Sat:  # the inner formula as the run shows it
        return labels.sat(x) if holds else ~labels.sat(x)

    nodes: list[int] | None
    loop: int | None = None
    if isinstance(inner, Next):  # EX g, or AX g failing (EX !g)
        nodes = labels.path(start, shown(inner.arg) & fair, min_one=True)
    elif isinstance(inner, (Eventually, Always)) and isinstance(inner, Eventually) == holds:
        nodes = labels.path(start, shown(inner.arg) & fair)  # EF g, or AG g failing
    elif isinstance(inner, (Eventually, Always)):
        nodes, loop = labels.lasso(start, shown(inner.arg))  # EG g, or AF g failing
    else:
        a, b = labels.sat(inner.left), labels.sat(inner.right)
        if holds:  # E[a U b], or E[a W b]: the same path, or else EG a
            if isinstance(inner, WeakUntil) and not labels.eu(a, b)[start]:
                nodes, loop = labels.lasso(start, a)
            else:
                nodes = labels.path(start, b & fair, a)
        else:  # A[a U b] or A[a W b] failing: b never comes, or a breaks before it
            goal = ~b & ~a
            if labels.eu(~b, goal)[start]:
                nodes = labels.path(start, goal & fair, ~b)
            else:
                assert isinstance(inner, Until), "A[a W b] fails only when a breaks"
                nodes, loop = labels.lasso(start, ~b)
        return None if nodes is None else (nodes, loop)
    if nodes is None:
        return None
    if loop is None:
        # The path ends where the inner formula fails (or holds): extend it with that
        # formula's own evidence there, e.g. the lasso of `AF g` after `AG AF g` fails.
        more = _evidence_nodes(labels, inner.arg, nodes[-1], holds)
        if more is not None:
            return nodes[:-1] + more[0], None if more[1] is None else len(nodes) - 1 + more[1]
    return nodes, loop


def _trace_of(graph: ReactionGraph, subject: Subject, nodes: list[int],
              loop: int | None) -> Trace:
    space = graph.space
    steps = tuple(step_of(space, int(graph.states[graph.source[n]]), graph.edge(n))
                  for n in nodes)
    if loop is not None and graph.target[nodes[-1]] != graph.source[nodes[loop]]:
        raise AssertionError("internal error: the lasso does not close")
    final, vals = space.show(int(graph.states[graph.target[nodes[-1]]]))
    return replayed(subject, Trace(steps, final, vals, loop))
