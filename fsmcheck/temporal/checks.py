"""``check ltl`` and ``check ctl`` lines: the formula and fairness of a check, decided."""

from __future__ import annotations

from ..analyses.statespace import Subject
from ..lang.lower import CheckSpec
from ..results import CheckResult
from ..symbolic.choice import current_engine
from .ctl import check_ctl
from .fairness import Fairness
from .ltl import check_ltl


def check_ltl_line(subject: Subject, check: CheckSpec) -> CheckResult:
    """The verdict on a ``check ltl FORMULA`` line (its block's ``fair`` guards apply),
    by the engine ``--engine`` chose: the symbolic engines decide safety formulas by
    bounded model checking (:mod:`fsmcheck.symbolic.ltl_bmc`)."""
    assert check.formula is not None, "lowering rejects a formula it cannot parse"
    engine = current_engine()
    if engine != "explicit":
        from ..symbolic.ltl_bmc import check_ltl_symbolic  # loads z3

        return check_ltl_symbolic(subject, check.formula, Fairness(check.fairness), engine,
                                  text=str(check.arg))
    return check_ltl(subject, check.formula, Fairness(check.fairness), text=str(check.arg))


def check_ctl_line(subject: Subject, check: CheckSpec) -> CheckResult:
    """The verdict on a ``check ctl FORMULA`` line (its block's ``fair`` guards apply)."""
    assert check.formula is not None, "lowering rejects a formula it cannot parse"
    return check_ctl(subject, check.formula, Fairness(check.fairness), text=str(check.arg))
