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
there is none), with no special rule for the top of a formula. The operators are computed
as fixpoints (``EX``, ``E[f U g]``, and Clarke, Emerson and Sistla's fair ``EG`` by
strongly connected components) and the universal ones as their duals, so ``EF f`` and
``!AG !f``, ``EX f`` and ``!AX !f``, ``E[f U g]`` and ``!A[!g W (!f && !g)]`` hold at
the same positions, the initial ones included: each pair has one verdict. ``EX f`` at an
initial position is about the second reaction. To say that ``green`` is possible from
the start (on some run, not on every one), write ``check not ctl AG !green``: it holds
when some initial position satisfies ``EF green``, and its evidence is the path there.

A failing formula whose top is universal (``AG``, ``AF``, ``AX``, ``A[f U g]``,
``A[f W g]``, or the negation of an existential one) comes with a counterexample from the
initial position where it fails (a path, or a lasso for ``AF`` and ``A[f U g]``), and a
holding existential one (``EF``, ``EG``, ``EX``, ``E[f U g]``, ``E[f W g]``) with a
witness from the first initial position, both replayed through the simulator.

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

from collections import deque
from collections.abc import Callable, Sequence
from dataclasses import dataclass

from ..analyses.statespace import Subject, explored, replayed, step_of, stopped, trace_to
from ..engine.model import Edge, StateSpace
from ..engine.predicate import compile_guard
from ..engine.search import Limits, Search, current_limits, explore
from ..lang.formula import (
    Always,
    And,
    Atom,
    Eventually,
    Formula,
    Iff,
    Implies,
    Next,
    Not,
    Or,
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

Sat = bytearray  # one flag per node


class ReactionGraph:
    """The reachable reactions of a state space and the fixpoint operators over them.

    Parameters
    ----------
    space
        The state space.
    states
        Its reachable states (packed), in the order of a complete exploration.
    fairness
        The guards fair runs satisfy infinitely often.
    """

    def __init__(self, space: StateSpace, states: Sequence[int], fairness: Fairness):
        self.space = space
        self.codes = list(states)
        index = {c: i for i, c in enumerate(self.codes)}
        self.first: list[int] = []
        self.state: list[int] = []
        self.edge: list[Edge] = []
        self.target: list[int] = []
        self.incoming: list[list[int]] = [[] for _ in self.codes]
        for i, code in enumerate(self.codes):
            self.first.append(len(self.edge))
            for e in space.edges(code):
                assert e.target is not None, "range violations are reported before"
                n = len(self.edge)
                self.state.append(i)
                self.edge.append(e)
                t = index[e.target]
                self.target.append(t)
                self.incoming[t].append(n)
        self.first.append(len(self.edge))
        self.size = len(self.edge)
        self.fair_sets = [self.atom(g) for g in fairness.guards]
        self.sccs: list[list[int]] = []  # the fair SCCs of the last `eg`
        self.fair = self.eg(bytearray(b"\x01") * self.size)

    def nodes_of(self, state: int) -> range:
        return range(self.first[state], self.first[state + 1])

    def successors(self, n: int) -> range:
        return self.nodes_of(self.target[n])

    def initial(self) -> list[int]:
        """The initial positions: the reactions of the initial states that start a fair
        run, in the order of the initial states and of their reactions."""
        index = {c: i for i, c in enumerate(self.codes)}
        codes = dict.fromkeys(self.space.initial())
        return [n for c in codes for n in self.nodes_of(index[c]) if self.fair[n]]

    def atom(self, e: E.Expr) -> Sat:
        test = compile_guard(e, self.space)
        space = self.space
        shown, visible = space.input_mask, space.visible_mask
        out = bytearray(self.size)
        for i, code in enumerate(self.codes):
            codes = space.unpack(code)
            for n in self.nodes_of(i):
                e2 = self.edge[n]
                out[n] = test(codes, (e2.value & e2.care & shown) | (e2.outputs & visible))
        return out

    # -- fixpoints ---------------------------------------------------------------------

    def ex(self, x: Sat) -> Sat:
        """Nodes with a fair successor in ``x``."""
        good = bytearray(len(self.codes))
        fair = self.fair
        for m in range(self.size):
            if x[m] and fair[m]:
                good[self.state[m]] = 1
        return bytearray(good[t] for t in self.target)

    def eu(self, a: Sat, b: Sat, fair_goal: bool = True) -> Sat:
        """``E[a U b]``: nodes from which a path through ``a`` reaches ``b`` (a fair
        node of ``b``, unless ``fair_goal`` is False)."""
        out = bytearray(self.size)
        done = bytearray(len(self.codes))  # states whose incoming nodes are queued
        queue: deque[int] = deque()
        for m in range(self.size):
            if b[m] and (self.fair[m] if fair_goal else True):
                out[m] = 1
                queue.append(m)
        while queue:
            m = queue.popleft()
            s = self.state[m]
            if done[s]:
                continue
            done[s] = 1
            for n in self.incoming[s]:
                if a[n] and not out[n]:
                    out[n] = 1
                    queue.append(n)
        return out

    def eg(self, g: Sat) -> Sat:
        """Fair ``EG g``: nodes with a path in ``g`` to a strongly connected set of
        ``g`` nodes that meets every fairness guard (a cycle)."""
        self.sccs = [c for c in self._sccs(g) if self._is_fair(c)]
        core = bytearray(self.size)
        for c in self.sccs:
            for n in c:
                core[n] = 1
        return self.eu(g, core, fair_goal=False)

    def _is_fair(self, scc: list[int]) -> bool:
        if len(scc) == 1:
            n = scc[0]
            if n not in self.successors(n):
                return False
        return all(any(f[n] for n in scc) for f in self.fair_sets)

    def _sccs(self, g: Sat) -> list[list[int]]:
        """Tarjan's algorithm, iteratively, on the subgraph of ``g`` nodes."""
        index = [-1] * self.size
        low = [0] * self.size
        on = bytearray(self.size)
        stack: list[int] = []
        out: list[list[int]] = []
        count = 0
        for root in range(self.size):
            if not g[root] or index[root] >= 0:
                continue
            work = [(root, iter(self.successors(root)))]
            index[root] = low[root] = count
            count += 1
            stack.append(root)
            on[root] = 1
            while work:
                v, it = work[-1]
                for w in it:
                    if not g[w]:
                        continue
                    if index[w] < 0:
                        index[w] = low[w] = count
                        count += 1
                        stack.append(w)
                        on[w] = 1
                        work.append((w, iter(self.successors(w))))
                        break
                    if on[w]:
                        low[v] = min(low[v], index[w])
                else:
                    work.pop()
                    if work:
                        u = work[-1][0]
                        low[u] = min(low[u], low[v])
                    if low[v] == index[v]:
                        comp = []
                        while True:
                            w = stack.pop()
                            on[w] = 0
                            comp.append(w)
                            if w == v:
                                break
                        out.append(comp)
        return out

    # -- paths -------------------------------------------------------------------------

    def path(self, sources: list[int], goal: Callable[[int], bool],
             within: Sat | None = None, min_one: bool = False) -> list[int] | None:
        """A shortest node path from ``sources`` to a ``goal`` node inside ``within``."""
        parent: dict[int, int] = {}
        queue: deque[int] = deque()
        for s in sources:
            if s in parent:
                continue
            parent[s] = -1
            if not min_one and goal(s):
                return [s]
            queue.append(s)
        while queue:
            v = queue.popleft()
            for w in self.successors(v):
                if goal(w):
                    out = [w, v]
                    while parent[out[-1]] >= 0:
                        out.append(parent[out[-1]])
                    return out[::-1]
                if within is not None and not within[w]:
                    continue  # the goal may lie outside `within`; the way there may not
                if w not in parent:
                    parent[w] = v
                    queue.append(w)
        return None

    def lasso(self, start: int, g: Sat) -> tuple[list[int], int]:
        """A fair path from ``start`` that stays in ``g`` forever (``start`` must satisfy
        fair ``EG g``; :meth:`eg` has just been called on ``g``): nodes and loop start."""
        cores = {n: k for k, c in enumerate(self.sccs) for n in c}
        stem = self.path([start], cores.__contains__, g)
        assert stem is not None, "the start does not satisfy EG"
        entry = stem[-1]
        comp = bytearray(self.size)
        for n in self.sccs[cores[entry]]:
            comp[n] = 1
        cycle: list[int] = []
        here = entry
        for f in self.fair_sets:
            if any(f[n] for n in [entry, *cycle]):
                continue
            seg = self.path([here], lambda n, f=f: bool(f[n] and comp[n]),  # type: ignore[misc]
                            comp)
            assert seg is not None
            cycle += seg[1:]
            here = seg[-1]
        back = self.path([here], entry.__eq__, comp, min_one=True)
        assert back is not None
        cycle += back[1:-1]
        nodes = stem + cycle
        return nodes, len(stem) - 1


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


def satisfaction(subject: Subject, formula: Formula, fairness: Fairness | None = None,
                 limits: Limits | None = None) -> list[tuple[Position, bool]] | CheckResult:
    """Every position of ``subject`` and whether ``formula`` holds there; a
    :class:`CheckResult` instead when the positions cannot all be built (a range
    violation, a limit)."""
    built = _reaction_graph(subject, formula, fairness or Fairness(), limits, None)
    if isinstance(built, CheckResult):
        return built
    graph, _search = built
    sat = _Labeller(graph).sat(formula)
    space = graph.space
    out = []
    for n in range(graph.size):
        e = graph.edge[n]
        target, target_vars = space.show(graph.codes[graph.target[n]])
        out.append((Position(step_of(space, graph.codes[graph.state[n]], e), target,
                             target_vars, space.symbol(e.care & space.input_mask),
                             bool(graph.fair[n])), bool(sat[n])))
    return out


def _reaction_graph(subject: Subject, formula: Formula, fairness: Fairness,
                    limits: Limits | None, text: str | None
                    ) -> tuple[ReactionGraph, Search] | CheckResult:
    """The reaction graph of ``subject`` for ``formula``, or the result that says why
    there is none (a range violation on the way, a limit)."""
    shown = text or to_string(formula)
    limits = limits or current_limits()
    observed = frozenset().union(*(E.signals_of(a) for a in [*atoms(formula),
                                                              *fairness.guards]))
    space = StateSpace(subject, observed)
    search = explore(space, limits)
    f = search.found
    if f is not None:  # a range violation: the model breaks before the property matters
        broken = replayed(subject, trace_to(search, f.index, f.edge))
        assert broken.blocked is not None
        return CheckResult("fails", f"step {len(broken.steps)}: {broken.blocked.reason}, "
                                    f"before {shown} could be decided", counterexample=broken)
    if not search.complete:
        return CheckResult("unknown", f"{shown} not decided; {stopped(search)}")
    return ReactionGraph(space, search.states, fairness), search


def check_ctl(subject: Subject, formula: Formula, fairness: Fairness | None = None,
              limits: Limits | None = None, text: str | None = None) -> CheckResult:
    """Whether ``formula`` holds at every initial position of ``subject``: at every
    reaction of an initial state that starts a fair run (see the module docstring)."""
    shown = text or to_string(formula)
    fairness = fairness or Fairness()
    built = _reaction_graph(subject, formula, fairness, limits, text)
    if isinstance(built, CheckResult):
        return built
    graph, search = built
    sat = _Labeller(graph).sat(formula)
    runs = fairness.describe()
    size = f"{graph.size:,} reachable reactions, {explored(search)}"
    starts = graph.initial()
    if not starts:
        return CheckResult("holds", f"{shown} holds vacuously: no initial reaction starts "
                                    f"a run ({runs}; {size})")
    bad = next((n for n in starts if not sat[n]), None)
    if bad is not None:
        trace = _evidence(graph, subject, formula, bad, holds=False)
        return CheckResult("fails", f"{shown} fails at the initial reaction "
                                    f"{_reaction_text(graph, bad)} ({runs}; {size})",
                           counterexample=trace)
    trace = _evidence(graph, subject, formula, starts[0], holds=True)
    return CheckResult("holds", f"{shown} holds at every initial reaction ({runs}; {size})",
                       counterexample=trace)


def _reaction_text(graph: ReactionGraph, node: int) -> str:
    """The reaction of ``node`` in the seed's notation, ``(input, state, output)``."""
    step = step_of(graph.space, graph.codes[graph.state[node]], graph.edge[node])
    return (f"({format_symbol(step.input, graph.space.inputs)}, {step.state}, "
            f"{format_symbol(step.output)})")


class _Labeller:
    """The satisfaction set of every subformula, memoised."""

    def __init__(self, graph: ReactionGraph):
        self.g = graph
        self.memo: dict[Formula, Sat] = {}

    def sat(self, f: Formula) -> Sat:
        out = self.memo.get(f)
        if out is None:
            out = self._sat(f)
            self.memo[f] = out
        return out

    def _sat(self, f: Formula) -> Sat:
        g = self.g
        if isinstance(f, Atom):
            return g.atom(f.expr)
        if isinstance(f, Not):
            return _not(self.sat(f.arg))
        if isinstance(f, (And, Or, Implies, Iff)):
            a, b = self.sat(f.left), self.sat(f.right)
            if isinstance(f, And):
                return bytearray(x & y for x, y in zip(a, b, strict=True))
            if isinstance(f, Or):
                return bytearray(x | y for x, y in zip(a, b, strict=True))
            if isinstance(f, Implies):
                return bytearray((not x) | y for x, y in zip(a, b, strict=True))
            return bytearray(x == y for x, y in zip(a, b, strict=True))
        if isinstance(f, Quantified):
            inner = f.arg
            everywhere = bytearray(b"\x01") * g.size
            if f.path == "E":
                if isinstance(inner, Next):
                    return g.ex(self.sat(inner.arg))
                if isinstance(inner, Eventually):
                    return g.eu(everywhere, self.sat(inner.arg))
                if isinstance(inner, Until):
                    return g.eu(self.sat(inner.left), self.sat(inner.right))
                if isinstance(inner, WeakUntil):  # E[a W b] = E[a U b] || EG a
                    a = self.sat(inner.left)
                    return _or(g.eu(a, self.sat(inner.right)), g.eg(a))
                return g.eg(self.sat(inner.arg))
            if isinstance(inner, Next):
                return _not(g.ex(_not(self.sat(inner.arg))))
            if isinstance(inner, Eventually):
                return _not(g.eg(_not(self.sat(inner.arg))))
            if isinstance(inner, Always):
                return _not(g.eu(everywhere, _not(self.sat(inner.arg))))
            a, b = self.sat(inner.left), self.sat(inner.right)
            nb = _not(b)
            stuck = g.eu(nb, _and(_not(a), nb))  # a fair path that breaks a before b
            if isinstance(inner, WeakUntil):  # A[a W b] = !E[!b U (!a && !b)]
                return _not(stuck)
            return _not(_or(stuck, g.eg(nb)))  # A[a U b]: neither that nor EG !b
        raise ValueError(f"'{to_string(f)}' is not CTL: temporal operators need A or E")


def _not(x: Sat) -> Sat:
    return bytearray(1 - v for v in x)


def _and(x: Sat, y: Sat) -> Sat:
    return bytearray(a & b for a, b in zip(x, y, strict=True))


def _or(x: Sat, y: Sat) -> Sat:
    return bytearray(a | b for a, b in zip(x, y, strict=True))


def _evidence(graph: ReactionGraph, subject: Subject, f: Formula, start: int,
              holds: bool) -> Trace | None:
    """A counterexample (``holds`` False) or witness for ``f`` at node ``start``; None
    for formulas whose evidence is not one run (boolean combinations, atoms)."""
    found = _evidence_nodes(graph, _Labeller(graph), f, start, holds)
    if found is None:
        return None
    return _trace_of(graph, subject, *found)


def _evidence_nodes(graph: ReactionGraph, lab: _Labeller, f: Formula, start: int,
                    holds: bool) -> tuple[list[int], int | None] | None:
    """The nodes of one run from ``start`` that shows ``f`` holding (``holds``) or
    failing there, and where its loop starts (None: a finite path)."""
    if isinstance(f, Not):
        return _evidence_nodes(graph, lab, f.arg, start, not holds)
    # The run to show is always the witness of an existential formula: of ``f`` when an
    # ``E`` formula holds, of its dual when an ``A`` formula fails.
    if not isinstance(f, Quantified) or (f.path == "A") == holds:
        return None  # no single run shows it: a formula about every run holds, ...
    inner = f.arg
    fair = graph.fair

    def shown(x: Formula) -> Sat:  # the inner formula as the run shows it
        return lab.sat(x) if holds else _not(lab.sat(x))

    nodes: list[int] | None
    loop: int | None = None
    if isinstance(inner, Next):  # EX g, or AX g failing (EX !g)
        target = shown(inner.arg)
        nodes = graph.path([start], lambda n: bool(target[n] and fair[n]), min_one=True)
    elif isinstance(inner, (Eventually, Always)) and isinstance(inner, Eventually) == holds:
        target = shown(inner.arg)  # EF g, or AG g failing (EF !g)
        nodes = graph.path([start], lambda n: bool(target[n] and fair[n]))
    elif isinstance(inner, (Eventually, Always)):
        g = shown(inner.arg)  # EG g, or AF g failing (EG !g)
        graph.eg(g)
        nodes, loop = graph.lasso(start, g)
    else:
        a, b = lab.sat(inner.left), lab.sat(inner.right)
        if holds:  # E[a U b], or E[a W b]: the same path, or else EG a
            if isinstance(inner, WeakUntil) and not graph.eu(a, b)[start]:
                graph.eg(a)
                nodes, loop = graph.lasso(start, a)
            else:
                nodes = graph.path([start], lambda n: bool(b[n] and fair[n]), a)
        else:  # A[a U b] or A[a W b] failing: b never comes, or a breaks before it
            nb = _not(b)
            goal = _and(nb, _not(a))
            if graph.eu(nb, goal)[start]:
                nodes = graph.path([start], lambda n: bool(goal[n] and fair[n]), nb)
            else:
                assert isinstance(inner, Until), "A[a W b] fails only when a breaks"
                graph.eg(nb)
                nodes, loop = graph.lasso(start, nb)
        return None if nodes is None else (nodes, loop)
    if nodes is None:
        return None
    if loop is None:
        # The path ends where the inner formula fails (or holds): extend it with that
        # formula's own evidence there, e.g. the lasso of `AF g` after `AG AF g` fails.
        more = _evidence_nodes(graph, lab, inner.arg, nodes[-1], holds)
        if more is not None:
            return nodes[:-1] + more[0], None if more[1] is None else len(nodes) - 1 + more[1]
    return nodes, loop


def _trace_of(graph: ReactionGraph, subject: Subject, nodes: list[int],
              loop: int | None) -> Trace:
    space = graph.space
    steps = tuple(step_of(space, graph.codes[graph.state[n]], graph.edge[n]) for n in nodes)
    last = graph.codes[graph.target[nodes[-1]]]
    if loop is not None and graph.target[nodes[-1]] != graph.state[nodes[loop]]:
        raise AssertionError("internal error: the lasso does not close")
    final, vals = space.show(last)
    return replayed(subject, Trace(steps, final, vals, loop))
