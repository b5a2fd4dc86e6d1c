"""Running the ``check`` lines of a spec: one :class:`CheckOutcome` per line.

The command line, the pytest plugin and the API all go through :func:`run_checks`.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator
from dataclasses import dataclass
from typing import Any

from .analyses.invariants import check_always, check_never, check_reachable
from .analyses.reachable_part import check_deterministic_reachable, check_receptive_reachable
from .analyses.statespace import Subject, subject_of
from .errors import Diagnostic, FsmError
from .lang.loader import Spec
from .lang.lower import CheckSpec
from .model.expr import Expr
from .model.machine import Machine
from .results import CheckResult, Status
from .symbolic.choice import Engine, current_engine
from .temporal.ctl import check_ctl
from .temporal.fairness import Fairness
from .temporal.ltl import check_ltl
from .temporal.ltl_normal import FormulaTooLarge

Analysis = Callable[[Spec, CheckSpec], CheckResult]


def _on_machine(f: Callable[[Machine], CheckResult]) -> Analysis:
    return lambda spec, check: f(spec.machine(check.subject))


def _between(kind: str) -> Analysis:
    """``check refines OTHER`` and the like: the subject and the machine named. The
    analyses of two machines are loaded by the first such check (a spec without one
    does not pay for them at start-up)."""
    def analysis(spec: Spec, check: CheckSpec) -> CheckResult:
        from .analyses.refinement import UnsupportedMachine

        try:
            return _two_machines(kind)(spec.machine(check.subject),
                                       spec.machine(str(check.arg)))
        except UnsupportedMachine as err:  # an error at the check line, never a verdict
            raise NotImplementedCheck(Diagnostic(err.diagnostics[0].message, check.span,
                                                 err.diagnostics[0].hint)) from None
    return analysis


def _two_machines(kind: str) -> Callable[[Machine, Machine], CheckResult]:
    if kind == "refines":
        from .analyses.refinement import check_refines

        return check_refines
    if kind == "simulates":
        from .analyses.simulation import check_simulates

        return check_simulates
    from .analyses.bisimulation import check_equivalent

    return check_equivalent


def _on_subject(f: Callable[[Subject], CheckResult]) -> Analysis:
    """For analyses that take a system as such (not its flattened machine)."""
    return lambda spec, check: f(subject_of(spec, check.subject))


def check_ltl_line(subject: Subject, check: CheckSpec) -> CheckResult:
    """The verdict on a ``check ltl FORMULA`` line (its block's ``fair`` guards apply),
    by the engine ``--engine`` chose: the symbolic engines decide safety formulas by
    bounded model checking (:mod:`fsmcheck.symbolic.ltl_bmc`)."""
    assert check.formula is not None, "lowering rejects a formula it cannot parse"
    engine = current_engine()
    if engine == "bdd":
        from .symbolic.bdd_ltl import check_ltl_bdd  # loads dd

        return check_ltl_bdd(subject, check.formula, Fairness(check.fairness),
                             text=str(check.arg))
    if engine != "explicit":
        from .symbolic.ltl_bmc import check_ltl_symbolic  # loads z3

        return check_ltl_symbolic(subject, check.formula, Fairness(check.fairness), engine,
                                  text=str(check.arg))
    return check_ltl(subject, check.formula, Fairness(check.fairness), text=str(check.arg))


def check_ctl_line(subject: Subject, check: CheckSpec) -> CheckResult:
    """The verdict on a ``check ctl FORMULA`` line (its block's ``fair`` guards apply)."""
    assert check.formula is not None, "lowering rejects a formula it cannot parse"
    formula, fairness, text = check.formula, Fairness(check.fairness), str(check.arg)
    engine = current_engine()
    if engine in ("bdd", "auto"):
        from .symbolic.portfolio import check_ctl_auto

        def bdd() -> CheckResult:
            from .symbolic.bdd_ctl import check_ctl_bdd  # loads dd

            return check_ctl_bdd(subject, formula, fairness, text=text)

        if engine == "bdd":
            return bdd()
        return check_ctl_auto(subject, lambda: check_ctl(subject, formula, fairness,
                                                         text=text), bdd)
    return check_ctl(subject, check.formula, Fairness(check.fairness), text=str(check.arg))


def _invariant(spec: Spec, check: CheckSpec, explicit: Callable[[Subject, Expr], CheckResult],
               kind: str) -> CheckResult:
    """``never``/``always`` by the engine ``--engine`` chose (explicit by default)."""
    engine: Engine = current_engine()
    subject = subject_of(spec, check.subject)
    if engine == "explicit":
        return explicit(subject, _expr(check))
    if engine == "bdd":
        from .symbolic.bdd_reach import check_always_bdd, check_never_bdd  # loads dd

        return (check_never_bdd if kind == "never" else check_always_bdd)(subject,
                                                                          _expr(check))
    from .symbolic.engines import check_always_symbolic, check_never_symbolic  # loads z3

    symbolic = check_never_symbolic if kind == "never" else check_always_symbolic
    return symbolic(subject, _expr(check), engine)


def _reachable(subject: Subject, target: Expr) -> CheckResult:
    """``reachable`` by the explicit engine, or on BDDs under ``--engine bdd``."""
    if current_engine() == "bdd":
        from .symbolic.bdd_reach import check_reachable_bdd  # loads dd

        return check_reachable_bdd(subject, target)
    return check_reachable(subject, target)


def _expr(check: CheckSpec) -> Expr:
    assert not isinstance(check.arg, str) and check.arg is not None
    return check.arg


# One entry per kind of check line (`check KIND ...`). An analysis receives the whole
# spec (for checks that name another machine) and the check line, and returns the
# verdict on the property itself; `not` is applied by `run_check`.
_ANALYSES: dict[str, Analysis] = {
    "deterministic": _on_subject(check_deterministic_reachable),
    "receptive": _on_subject(check_receptive_reachable),
    "never": lambda spec, c: _invariant(spec, c, check_never, "never"),
    "always": lambda spec, c: _invariant(spec, c, check_always, "always"),
    "reachable": lambda spec, c: _reachable(subject_of(spec, c.subject), _expr(c)),
    "refines": _between("refines"),
    "simulates": _between("simulates"),
    "equivalent": _between("equivalent"),
    "ltl": lambda spec, c: check_ltl_line(subject_of(spec, c.subject), c),
    "ctl": lambda spec, c: check_ctl_line(subject_of(spec, c.subject), c),
    # hybrid automata (docs/hybrid.md)
    "zeno": lambda spec, c: _zeno(spec, c),
    "jumps_always": lambda spec, c: _hybrid_invariant(spec, c),
    "jumps_never": lambda spec, c: _hybrid_invariant(spec, c),
}


def _zeno(spec: Spec, check: CheckSpec) -> CheckResult:
    """``check zeno`` on a hybrid automaton (the hybrid analyses load with it)."""
    from .hybrid.zeno import check_zeno

    return check_zeno(spec.hybrids[check.subject])


def _hybrid_invariant(spec: Spec, check: CheckSpec) -> CheckResult:
    """``check always|never COND up to K jumps`` on a hybrid automaton: bounded model
    checking over linear real arithmetic (loads z3)."""
    from .lang.lower_hybrid import HybridCheckSpec
    from .symbolic.hybrid_bmc import check_bounded_invariant

    assert isinstance(check, HybridCheckSpec) and check.condition is not None
    automaton = spec.hybrids[check.subject]
    if not automaton.constant_rate:
        raise NotImplementedCheck(Diagnostic(
            f"bounded verification of {automaton.name} needs constant rates (x' = a number "
            "in every mode); its flows are linear", check.span,
            "simulate it with 'fsmcheck simulate', or check 'zeno'"))
    return check_bounded_invariant(spec.hybrids[check.subject], check.condition, check.jumps,
                                   never=check.kind == "jumps_never")


def register(kind: str, analysis: Analysis) -> None:
    """Make ``check KIND`` lines decidable by ``analysis``."""
    _ANALYSES[kind] = analysis


class NotImplementedCheck(FsmError):
    """A ``check`` kind this version cannot decide: reported as an error, never "holds"."""


@dataclass(frozen=True, slots=True)
class CheckOutcome:
    """A check line and its verdict, after ``not`` is applied."""

    check: CheckSpec
    status: Status
    message: str
    result: CheckResult

    def to_json(self) -> dict[str, Any]:
        out: dict[str, Any] = {
            "file": self.check.path,
            "line": self.check.line,
            "subject": self.check.subject,
            "check": self.check.text,
            "status": self.status,
            "message": self.message,
        }
        r = self.result
        if r.witnesses:
            out["witness"] = r.witnesses[0].to_json()
            out["witnesses"] = [w.to_json() for w in r.witnesses]
        if r.counterexample is not None:
            out["counterexample"] = r.counterexample.to_json()
        if r.statistics is not None:
            out["statistics"] = dict(r.statistics)
        if r.details:
            out["details"] = list(r.details)
        return out


def run_check(spec: Spec, check: CheckSpec) -> CheckOutcome:
    """Decide one check line.

    Raises
    ------
    NotImplementedCheck
        For a kind of check this version of fsmcheck cannot decide yet.
    """
    analysis = _ANALYSES.get(check.kind)
    if analysis is None:
        raise NotImplementedCheck(Diagnostic(
            f"'check {check.kind}' is not implemented in this version of fsmcheck; "
            "it is not reported as holding", check.span))
    try:
        result = analysis(spec, check)
    except FormulaTooLarge as err:  # a resource limit, as for every engine: unknown
        result = CheckResult("unknown", f"{check.text} not decided: {err}")
    if not check.negated or result.status == "unknown":
        return CheckOutcome(check, result.status, result.message, result)
    if result.status == "fails":
        return CheckOutcome(check, "holds", f"{result.message} (as expected)", result)
    return CheckOutcome(check, "fails",
                        f"{result.message}, but the check expects it not to be", result)


def run_checks(spec: Spec) -> Iterator[CheckOutcome | NotImplementedCheck]:
    """Every check line of ``spec`` in file order (an error value for those not decidable)."""
    for check in spec.checks:
        try:
            yield run_check(spec, check)
        except NotImplementedCheck as err:
            yield err
