"""CTL and LTL on BDDs against the explicit checkers: random formulas on random
machines (pure, with variables, several initial states, stuttering) and random systems
(cascades and interleavings), with and without ``fair`` guards; the same verdict, and
every counterexample and witness replays through the simulator (again here), a lasso
closes, and an LTL lasso violates the formula by the reference semantics."""

from __future__ import annotations

from hypothesis import given, settings
from hypothesis import strategies as st

from fsmcheck.analyses.statespace import replayed
from fsmcheck.lang import formula as T
from fsmcheck.lang.loader import load_file
from fsmcheck.model import expr as E
from fsmcheck.model.machine import Machine
from fsmcheck.model.system import System
from fsmcheck.model.trace import Trace
from fsmcheck.results import CheckResult
from fsmcheck.symbolic.bdd_ctl import check_ctl_bdd
from fsmcheck.symbolic.bdd_ltl import check_ltl_bdd
from fsmcheck.temporal.ctl import check_ctl
from fsmcheck.temporal.fairness import Fairness
from fsmcheck.temporal.ltl import check_ltl, holds_on_lasso

from ..compose.test_composition_properties import systems as composed
from ..random_machines import machines, machines_with_variables
from ..temporal.formulas import ctl_formulas, ltl_formulas
from .test_bdd_reach import _signals, _states


def atoms(subject: Machine | System) -> st.SearchStrategy[T.Formula]:
    pool = [*(E.Signal(s) for s in _signals(subject)), *_states(subject)]
    if isinstance(subject, Machine) and subject.variables:
        pool += [E.Compare(">=", E.Var("n"), E.IntLit(2)), E.Var("f")]
    return st.sampled_from(pool).map(T.Atom)


def fairness(subject: Machine | System) -> st.SearchStrategy[Fairness]:
    return st.lists(atoms(subject).map(lambda a: a.expr), max_size=2).map(
        lambda gs: Fairness(tuple(gs)))


def _closes(t: Trace) -> None:
    assert t.loop_start is not None
    at = t.steps[t.loop_start]
    assert (t.final, dict(t.final_vars)) == (at.state, dict(at.vars))


def _letters(subject: Machine | System, t: Trace) -> list:  # type: ignore[type-arg]
    out = []
    for s in t.steps:
        states = {None: s.state, subject.name: s.state} if isinstance(subject, Machine) \
            else dict(s.state.parts)  # type: ignore[attr-defined]
        out.append((s.input | s.output, dict(s.vars), states))
    return out


def same(subject: Machine | System, bdd: CheckResult, explicit: CheckResult,
         formula: T.Formula | None = None) -> None:
    assert bdd.status == explicit.status, (bdd.message, explicit.message)
    t = bdd.counterexample
    if t is None:
        return
    replayed(subject, t)
    if t.loop_start is not None:
        _closes(t)
        if formula is not None and bdd.status == "fails":
            assert not holds_on_lasso(formula, _letters(subject, t), t.loop_start)


def subjects() -> st.SearchStrategy[Machine | System]:
    return st.one_of(machines(max_inputs=2, max_states=4), machines_with_variables(),
                     composed())


@settings(max_examples=50, deadline=None)
@given(st.data())
def test_ctl_agrees(data: st.DataObject) -> None:
    m = data.draw(subjects())
    base = atoms(m)
    f = data.draw(ctl_formulas(max_leaves=5).map(lambda g: _rebase(g, data, base)))
    fair = data.draw(fairness(m))
    same(m, check_ctl_bdd(m, f, fair), check_ctl(m, f, fair))


@settings(max_examples=50, deadline=None)
@given(st.data())
def test_ltl_agrees(data: st.DataObject) -> None:
    m = data.draw(subjects())
    f = data.draw(ltl_formulas(atoms(m), max_leaves=5))
    fair = data.draw(fairness(m))
    same(m, check_ltl_bdd(m, f, fair), check_ltl(m, f, fair), f)


def _rebase(f: T.Formula, data: st.DataObject, base: st.SearchStrategy[T.Formula]
            ) -> T.Formula:
    """``f`` with each atom replaced by one of the subject's."""
    if isinstance(f, T.Atom):
        return f if isinstance(f.expr, E.Const) else data.draw(base)
    if isinstance(f, T.Not):
        return T.Not(_rebase(f.arg, data, base))
    if isinstance(f, T.Quantified):
        inner = f.arg
        if isinstance(inner, (T.Next, T.Always, T.Eventually)):
            return T.Quantified(f.path, type(inner)(_rebase(inner.arg, data, base)))
        return T.Quantified(f.path, type(inner)(_rebase(inner.left, data, base),
                                                _rebase(inner.right, data, base)))
    assert isinstance(f, (T.And, T.Or, T.Implies, T.Iff))
    return type(f)(_rebase(f.left, data, base), _rebase(f.right, data, base))


def test_the_fair_light() -> None:
    """specs/liveness.fsm: every line holds by the explicit checkers (the README shows
    it); on BDDs too, ``not`` lines included."""
    spec = load_file("specs/liveness.fsm")
    for check in spec.checks:
        assert check.formula is not None
        subject, fair = spec.systems[check.subject], Fairness(check.fairness)
        r = (check_ltl_bdd if check.kind == "ltl" else check_ctl_bdd)(subject, check.formula,
                                                                      fair)
        assert r.status == ("fails" if check.negated else "holds"), (check.text, r.message)
