"""LTL with fairness on BDDs (``--engine bdd``): the tableau construction of Clarke,
Grumberg and Hamaguchi ("Another look at LTL model checking", 1994).

The negation of the formula, in negation normal form and simplified
(:mod:`fsmcheck.temporal.ltl_normal`), has *elementary* subformulas: ``X g`` for every
``X g`` in it, ``X (g U h)`` for every ``g U h`` and ``X (g R h)`` for every ``g R h``.
Each gets one BDD variable, the obligation that a position passes on to the next; a
subformula's satisfaction set is then a BDD over a position and those variables:

- ``sat(X g) = el(X g)``, ``sat(g U h) = sat(h) ∨ (sat(g) ∧ el(X (g U h)))``,
  ``sat(g R h) = sat(h) ∧ (sat(g) ∨ el(X (g R h)))``, atoms as guards;
- the product's relation adds ``el(X g)`` at a position ⇔ ``sat(g)`` at its successor;
- every ``g U h`` adds the fairness set ``¬sat(g U h) ∨ sat(h)`` (an eventuality is not
  put off forever), next to the ``fair GUARD`` lines of the block.

The formula fails exactly when an initial position of the product satisfies the
negation and starts a fair path, fair ``EG true`` (Emerson–Lei, in
:class:`fsmcheck.symbolic.bdd_fair.Structure`); the counterexample is a lasso of that
fair ``EG true``, its positions without the automaton's variables, replayed through the
simulator and re-evaluated by the reference semantics
(:func:`fsmcheck.temporal.ltl.holds_on_lasso`) and the fairness guards before it is
reported. Runs that stop (a state without a reaction) are not runs; a reachable
reaction that leaves a variable's range is a failure of the model first.

Examples
--------
>>> from fsmcheck.lang.loader import load_file
>>> from fsmcheck.lang.formula import parse
>>> light = load_file("specs/traffic_light.fsm").machine("TrafficLight")
>>> check_ltl_bdd(light, parse("G (sigY -> X (sigY || sigR))")).status
'holds'
>>> r = check_ltl_bdd(light, parse("G F sigG"))
>>> r.status, r.counterexample.loop_start is not None
('fails', True)
"""

from __future__ import annotations

from ..analyses.statespace import Subject
from ..compile.bdd import Bdd, Encoding, Unsupported
from ..engine.limits import Budget, Limits
from ..lang.formula import And, Atom, Formula, Next, Not, Or, Release, Until, to_string
from ..model import expr as E
from ..model.machine import Machine
from ..model.trace import Trace
from ..results import CheckResult
from ..temporal.fairness import Fairness
from ..temporal.ltl import holds_on_lasso
from ..temporal.ltl_normal import simplify
from .bdd_fair import Structure, Tableau
from .bdd_reach import Session, Stopped, broken_model, positions, reach, session


class _Elementary:
    """The tableau of one NNF formula on an encoding: a variable per elementary
    subformula, satisfaction sets, the constraint, the fairness sets of ``U``."""

    def __init__(self, enc: Encoding, f: Formula):
        self.enc = enc
        self.bodies: dict[Formula, str] = {}  # the formula after X -> its variable
        self.untils: list[Until] = []
        self._collect(f)
        names = list(self.bodies.values())
        enc.bdd.declare(*[v for n in names for v in (n, f"{n}_n")])
        self.memo: dict[Formula, Bdd] = {}
        self.top = self.sat(f)
        constraint = enc.bdd.true
        for body, name in self.bodies.items():
            constraint &= enc.bdd.var(f"{name}_n").equiv(self.sat(body))
        self.tableau = Tableau(tuple(names), tuple(f"{n}_n" for n in names), constraint)
        self.fairness = [~self.sat(u) | self.sat(u.right) for u in self.untils]

    def _collect(self, f: Formula) -> None:
        if isinstance(f, (Atom, Not)):
            return
        if isinstance(f, Next):
            self.bodies.setdefault(f.arg, f"el{len(self.bodies)}")
            self._collect(f.arg)
            return
        assert isinstance(f, (And, Or, Until, Release)), "a formula in negation normal form"
        if isinstance(f, (Until, Release)):
            self.bodies.setdefault(f, f"el{len(self.bodies)}")
            if isinstance(f, Until) and f not in self.untils:
                self.untils.append(f)
        self._collect(f.left)
        self._collect(f.right)

    def sat(self, f: Formula) -> Bdd:
        out = self.memo.get(f)
        if out is None:
            out = self._sat(f)
            self.memo[f] = out
        return out

    def _sat(self, f: Formula) -> Bdd:
        enc = self.enc
        if isinstance(f, Atom):
            return enc.boolean(f.expr, None)
        if isinstance(f, Not):
            return ~self.sat(f.arg)
        if isinstance(f, Next):
            return enc.bdd.var(self.bodies[f.arg])
        assert isinstance(f, (And, Or, Until, Release))
        a, b = self.sat(f.left), self.sat(f.right)
        if isinstance(f, And):
            return a & b
        if isinstance(f, Or):
            return a | b
        later = enc.bdd.var(self.bodies[f])
        return b | (a & later) if isinstance(f, Until) else b & (a | later)


def check_ltl_bdd(subject: Subject, formula: Formula, fairness: Fairness | None = None,
                  limits: Limits | Budget | None = None, text: str | None = None
                  ) -> CheckResult:
    """Whether every infinite fair run of ``subject`` satisfies ``formula``, on BDDs."""
    shown = text or to_string(formula)
    fairness = fairness or Fairness()
    s = session(subject, limits, shown)
    if isinstance(s, CheckResult):
        return s
    try:
        return _check(s, formula, fairness, shown)
    except Stopped as stop:
        return s.stopped(stop.limit, f"no violation of {shown} found so far")
    except Unsupported as err:
        return CheckResult("unknown", f"--engine bdd cannot check {shown}: {err}")


def _check(s: Session, formula: Formula, fairness: Fairness, shown: str) -> CheckResult:
    enc = s.enc
    r = reach(s)
    if r.found is not None:
        return broken_model(s, r, shown)
    domain = positions(s, r)
    s.phase = "tableau"
    negation = simplify(Not(formula))
    t = _Elementary(enc, negation)
    guards = [enc.boolean(g, None) for g in fairness.guards]
    s.phase = "fair EG true"
    k = Structure(s, domain, [*guards, *t.fairness], t.tableau)
    k.restrict(enc.init & t.top)  # the product reachable from where the negation holds
    starts = enc.init & t.top & k.fair
    runs = fairness.describe()
    if starts == enc.bdd.false:
        return CheckResult("holds", f"{shown} holds on {runs} (an automaton of "
                                    f"{len(t.bodies)} variables; {s.figures()})",
                           statistics=s.statistics())
    s.phase = "lasso"
    run, loop = k.lasso(k.pick(starts), enc.bdd.true)
    run, final = k.run(run, loop)
    trace = s.trace(run, final, loop)
    _confirm(s.subject, formula, fairness, trace, loop)
    cycle = len(trace.steps) - loop
    return CheckResult("fails", f"{shown} fails on a run that repeats from step {loop} (a "
                                f"cycle of {cycle} reaction{'' if cycle == 1 else 's'}; "
                                f"{runs}; {s.figures()})", counterexample=trace,
                       statistics=s.statistics())


def _confirm(subject: Subject, formula: Formula, fairness: Fairness, trace: Trace,
             loop: int) -> None:
    """The lasso violates ``formula`` by the reference semantics and is fair."""
    letters = []
    for st in trace.steps:
        states: dict[str | None, str] = {None: st.state, subject.name: st.state} \
            if isinstance(subject, Machine) else dict(getattr(st.state, "parts", ()))
        letters.append((st.input | st.output, dict(st.vars), states))
    if holds_on_lasso(formula, letters, loop):
        raise AssertionError(f"internal error: the BDD lasso satisfies {to_string(formula)}")
    for g in fairness.guards:
        if not any(E.holds(g, *letter) for letter in letters[loop:]):
            raise AssertionError(f"internal error: the BDD lasso is not fair ({E.to_text(g)})")
