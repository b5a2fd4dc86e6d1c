"""``--engine auto`` on a state space too large to enumerate: the portfolio of BDD
reachability and IC3 (first answer wins, the other process stopped), BDDs for CTL and
for LTL with fairness, each saying what it picked."""

from __future__ import annotations

import multiprocessing
import sys
from pathlib import Path

from fsmcheck.analyses.statespace import replayed
from fsmcheck.lang import formula as T
from fsmcheck.lang.loader import load_text
from fsmcheck.model import expr as E
from fsmcheck.symbolic.engines import check_never_symbolic
from fsmcheck.symbolic.ltl_bmc import check_ltl_symbolic
from fsmcheck.symbolic.portfolio import check_ctl_auto, declared_size
from fsmcheck.temporal.ctl import check_ctl
from fsmcheck.temporal.fairness import Fairness

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "benchmarks"))
from bench_temporal import token_lights_text

N = 3
TWO_GREEN = E.disj(*(E.And((E.InState("green", f"l{i}"), E.InState("green", f"l{j}")))
                     for i in range(N) for j in range(i + 1, N)))


def lights(mutant: bool = False):  # type: ignore[no-untyped-def]
    return load_text(token_lights_text(N, 20, mutant), "<token>").systems["Lights"]


def test_the_portfolio_answers_and_stops_the_loser() -> None:
    good, bad = lights(), lights(mutant=True)
    assert declared_size(good) > 10**6  # auto does not enumerate it
    r = check_never_symbolic(bad, TWO_GREEN, "auto")
    assert r.status == "fails" and "portfolio" in r.message
    assert r.counterexample is not None and len(r.counterexample.steps) == 1
    replayed(bad, r.counterexample)
    r = check_never_symbolic(good, TWO_GREEN, "auto")
    assert r.status == "holds" and "answered first" in r.message
    assert not multiprocessing.active_children()


def test_auto_takes_bdds_for_liveness() -> None:
    system = lights()
    green = T.Atom(E.InState("green", "l0"))
    f = T.Quantified("A", T.Always(T.Quantified("A", T.Eventually(green))))
    from fsmcheck.symbolic.bdd_ctl import check_ctl_bdd

    r = check_ctl_auto(system, lambda: check_ctl(system, f), lambda: check_ctl_bdd(system, f))
    assert r.status == "holds" and "[auto: bdd for" in r.message
    ltl = T.Always(T.Eventually(T.Atom(E.Signal("sigG0"))))
    r = check_ltl_symbolic(system, ltl, Fairness((E.Signal("sigY1"),)), "auto")
    assert r.status == "holds" and "[auto: bdd for fairness constraints" in r.message
