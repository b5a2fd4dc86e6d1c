"""CTL with fairness on BDDs (``--engine bdd``), with the explicit checker's semantics
and verdict (:mod:`fsmcheck.temporal.ctl`).

The positions are the reachable reactions that have a next state, a path quantifier
ranges over the fair paths from a position, ``EX f`` needs a successor in ``f`` that
starts a fair path, ``E[f U g]`` a ``g`` position that does, ``EG`` is fair ``EG``
(Emerson–Lei, :class:`fsmcheck.symbolic.bdd_fair.Structure`), and the universal
operators are their duals. A formula holds when it holds at every initial position
that starts a fair path (vacuously when there is none). A reachable reaction that
leaves a variable's range is a failure of the model first.

Evidence, as the explicit checker gives it: a failing universal formula comes with a
path or lasso from the first initial position where it fails, a holding existential
one with its witness from the first initial position; a path that ends where the inner
formula fails is followed by that formula's own evidence (``AG AF g``: a path to where
``AF g`` fails, then a lasso that avoids ``g``). Every trace is replayed through the
simulator.

Examples
--------
>>> from fsmcheck.lang.loader import load_file
>>> from fsmcheck.lang.formula import parse, states_named
>>> light = load_file("specs/traffic_light.fsm").machine("TrafficLight")
>>> states = states_named(light.states)
>>> check_ctl_bdd(light, parse("AG EF green", "ctl", atom=states)).status
'holds'
>>> r = check_ctl_bdd(light, parse("AF green", "ctl", atom=states))
>>> r.status, r.counterexample.loop_start
('fails', 0)
"""

from __future__ import annotations

from ..analyses.statespace import Subject
from ..compile.bdd import Bdd, Unsupported
from ..engine.limits import Budget, Limits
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
    to_string,
)
from ..model.trace import Trace, format_symbol
from ..results import CheckResult
from ..temporal.fairness import Fairness
from .bdd_fair import Structure
from .bdd_reach import (
    Assignment,
    Session,
    Stopped,
    broken_model,
    positions,
    reach,
    session,
)


class Labels:
    """Satisfaction sets of CTL formulas on a structure, memoised per subformula."""

    def __init__(self, k: Structure):
        self.k = k
        self.memo: dict[Formula, Bdd] = {}

    def sat(self, f: Formula) -> Bdd:
        out = self.memo.get(f)
        if out is None:
            out = self._sat(f) & self.k.domain
            self.memo[f] = out
        return out

    def neg(self, x: Bdd) -> Bdd:
        return ~x & self.k.domain

    def ex(self, x: Bdd) -> Bdd:
        return self.k.pre(x & self.k.fair)

    def eu(self, a: Bdd, b: Bdd) -> Bdd:
        return self.k.eu(a, b & self.k.fair)

    def _sat(self, f: Formula) -> Bdd:
        k = self.k
        if isinstance(f, Atom):
            return k.enc.boolean(f.expr, None)
        if isinstance(f, Not):
            return self.neg(self.sat(f.arg))
        if isinstance(f, (And, Or, Implies, Iff)):
            a, b = self.sat(f.left), self.sat(f.right)
            if isinstance(f, And):
                return a & b
            if isinstance(f, Or):
                return a | b
            return (self.neg(a) | b) if isinstance(f, Implies) else a.equiv(b)
        if not isinstance(f, Quantified):
            raise ValueError(f"'{to_string(f)}' is not CTL: temporal operators need A or E")
        inner = f.arg
        every = k.domain
        if f.path == "E":
            if isinstance(inner, Next):
                return self.ex(self.sat(inner.arg))
            if isinstance(inner, Eventually):
                return self.eu(every, self.sat(inner.arg))
            if isinstance(inner, Always):
                return k.eg(self.sat(inner.arg))
            a, b = self.sat(inner.left), self.sat(inner.right)
            if isinstance(inner, WeakUntil):
                return self.eu(a, b) | k.eg(a)
            return self.eu(a, b)
        if isinstance(inner, Next):
            return self.neg(self.ex(self.neg(self.sat(inner.arg))))
        if isinstance(inner, Eventually):
            return self.neg(k.eg(self.neg(self.sat(inner.arg))))
        if isinstance(inner, Always):
            return self.neg(self.eu(every, self.neg(self.sat(inner.arg))))
        a, b = self.sat(inner.left), self.sat(inner.right)
        broken = self.eu(self.neg(b), self.neg(a) & self.neg(b))
        if isinstance(inner, WeakUntil):
            return self.neg(broken)
        return self.neg(broken | k.eg(self.neg(b)))


def structure(s: Session, fairness: Fairness, shown: str) -> Structure | CheckResult:
    """The reachable positions with their fairness sets, or the result that ends the
    check first (a range violation, a limit, a guard the encoding cannot read)."""
    try:
        r = reach(s)
    except Stopped as stop:
        return s.stopped(stop.limit, f"{shown} not decided")
    if r.found is not None:
        return broken_model(s, r, shown)
    s.phase = "fixpoints"
    try:
        fair = [s.enc.boolean(g, None) for g in fairness.guards]
        return Structure(s, positions(s, r), fair)
    except Stopped as stop:
        return s.stopped(stop.limit, f"{shown} not decided")


def check_ctl_bdd(subject: Subject, formula: Formula, fairness: Fairness | None = None,
                  limits: Limits | Budget | None = None, text: str | None = None
                  ) -> CheckResult:
    """Whether ``formula`` holds at every initial position of ``subject`` that starts
    a fair path, on BDDs."""
    shown = text or to_string(formula)
    fairness = fairness or Fairness()
    s = session(subject, limits, shown)
    if isinstance(s, CheckResult):
        return s
    try:
        k = structure(s, fairness, shown)
        if isinstance(k, CheckResult):
            return k
        labels = Labels(k)
        sat = labels.sat(formula)
        starts = s.enc.init & k.fair
        runs = fairness.describe()
        if starts == s.enc.bdd.false:
            return CheckResult("holds", f"{shown} holds vacuously: no initial reaction "
                                        f"starts a run ({runs}; {s.figures()})",
                               statistics=s.statistics())
        bad = starts & labels.neg(sat)
        if bad != s.enc.bdd.false:
            at = k.pick(bad)
            trace = _evidence(labels, formula, at, holds=False)
            return CheckResult("fails", f"{shown} fails at the initial reaction "
                                        f"{_reaction_text(s, at)} ({runs}; {s.figures()})",
                               counterexample=trace, statistics=s.statistics())
        trace = _evidence(labels, formula, k.pick(starts), holds=True)
        return CheckResult("holds", f"{shown} holds at every initial reaction ({runs}; "
                                    f"{s.figures()})", counterexample=trace,
                           statistics=s.statistics())
    except Stopped as stop:
        return s.stopped(stop.limit, f"{shown} not decided")
    except Unsupported as err:
        return CheckResult("unknown", f"--engine bdd cannot check {shown}: {err}")


def _reaction_text(s: Session, a: Assignment) -> str:
    step = s.enc.step_of(a)
    return (f"({format_symbol(step.input, s.enc.inputs)}, {step.state}, "
            f"{format_symbol(step.output)})")


Run = tuple[list[Assignment], int | None]


def _evidence(labels: Labels, f: Formula, start: Assignment, holds: bool) -> Trace | None:
    """A counterexample (``holds`` False) or witness for ``f`` at ``start``, replayed;
    None for formulas whose evidence is not one run."""
    found = _evidence_run(labels, f, start, holds)
    if found is None:
        return None
    positions, loop = found
    k = labels.k
    positions, final = k.run(positions, loop)
    return k.s.trace(positions, final, loop)


def _evidence_run(labels: Labels, f: Formula, start: Assignment, holds: bool) -> Run | None:
    """The positions of one run from ``start`` that shows ``f`` holding (``holds``) or
    failing, and where its loop starts (None: a finite path); the cases of
    :func:`fsmcheck.temporal.ctl._evidence_nodes`."""
    if isinstance(f, Not):
        return _evidence_run(labels, f.arg, start, not holds)
    if not isinstance(f, Quantified) or (f.path == "A") == holds:
        return None
    k = labels.k
    inner = f.arg
    fair = k.fair

    def shown(x: Formula) -> Bdd:
        return labels.sat(x) if holds else labels.neg(labels.sat(x))

    nodes: list[Assignment] | None
    loop: int | None = None
    if isinstance(inner, Next):
        nodes = k.path(start, shown(inner.arg) & fair, min_one=True)
    elif isinstance(inner, (Eventually, Always)) and isinstance(inner, Eventually) == holds:
        nodes = k.path(start, shown(inner.arg) & fair)
    elif isinstance(inner, (Eventually, Always)):
        nodes, loop = k.lasso(start, shown(inner.arg))
    else:
        a, b = labels.sat(inner.left), labels.sat(inner.right)
        here = k.cube(start)
        false = k.enc.bdd.false
        if holds:
            if isinstance(inner, WeakUntil) and here & labels.eu(a, b) == false:
                nodes, loop = k.lasso(start, a)
            else:
                nodes = k.path(start, b & fair, a)
        else:
            nb = labels.neg(b)
            goal = nb & labels.neg(a)
            if here & labels.eu(nb, goal) != false:
                nodes = k.path(start, goal & fair, nb)
            else:
                assert isinstance(inner, Until), "A[a W b] fails only when a breaks"
                nodes, loop = k.lasso(start, nb)
        return None if nodes is None else (nodes, loop)
    if nodes is None:
        return None
    if loop is None:
        more = _evidence_run(labels, inner.arg, nodes[-1], holds)
        if more is not None:
            return nodes[:-1] + more[0], None if more[1] is None else len(nodes) - 1 + more[1]
    return nodes, loop
