"""Reachability on BDDs against the explicit engine: random machines (pure, with
variables that may leave their ranges, enumerated inputs) and random systems
(synchronous cascades and interleavings, hidden outputs); same verdicts for ``never``,
``always`` and ``reachable``, traces as short as the explicit engine's (both are
shortest), the same reachable state count. The engine replays every trace before it
returns it; the test replays them again."""

from __future__ import annotations

from hypothesis import given, settings
from hypothesis import strategies as st

from fsmcheck.analyses.info import describe
from fsmcheck.analyses.invariants import check_always, check_never, check_reachable
from fsmcheck.analyses.statespace import replayed
from fsmcheck.engine.limits import Limits
from fsmcheck.engine.model import StateSpace
from fsmcheck.engine.search import explore
from fsmcheck.lang.loader import load_file, load_text
from fsmcheck.model import expr as E
from fsmcheck.model.machine import Machine
from fsmcheck.model.system import System
from fsmcheck.results import CheckResult
from fsmcheck.symbolic.bdd_reach import (
    check_always_bdd,
    check_never_bdd,
    check_reachable_bdd,
    describe_bdd,
    reachable_count,
)

from ..compose.test_composition_properties import systems as composed
from ..random_machines import guards, machines, machines_with_variables
from .test_engines import systems as cascades


def same(subject: Machine | System, bdd: CheckResult, explicit: CheckResult) -> None:
    assert bdd.status == explicit.status, (bdd.message, explicit.message)
    if explicit.counterexample is not None:
        assert bdd.counterexample is not None, bdd.message
        replayed(subject, bdd.counterexample)
        if (bdd.counterexample.blocked is None) == (explicit.counterexample.blocked is None):
            assert len(bdd.counterexample.steps) == len(explicit.counterexample.steps)
        # else a reaction meets the property and another one leaves a range in the same
        # layer: each engine may report either (the verdict is the same)


def agree(subject: Machine | System, g: E.Expr, target: E.Expr) -> None:
    same(subject, check_never_bdd(subject, g), check_never(subject, g))
    same(subject, check_always_bdd(subject, g), check_always(subject, g))
    same(subject, check_reachable_bdd(subject, target), check_reachable(subject, target))
    search = explore(StateSpace(subject), stop_on_violation=False)
    assert reachable_count(subject) == search.count


def _states(subject: Machine | System) -> list[E.Expr]:
    if isinstance(subject, Machine):
        return [E.InState(s) for s in subject.states]
    return [E.InState(s, m.name) for m in subject.members for s in m.machine.states]


def _signals(subject: Machine | System) -> tuple[str, ...]:
    return tuple(dict.fromkeys([*subject.inputs, *(
        subject.outputs if isinstance(subject, Machine)
        else [o for m in subject.members for o in m.machine.outputs])]))


def properties(subject: Machine | System) -> st.SearchStrategy[E.Expr]:
    leaf = st.one_of(guards(_signals(subject), max_leaves=3), st.sampled_from(_states(subject)))
    return st.one_of(leaf, st.tuples(leaf, leaf).map(lambda p: E.And(p)))


@settings(max_examples=30, deadline=None)
@given(st.data())
def test_random_machines(data: st.DataObject) -> None:
    m = data.draw(st.one_of(machines(max_inputs=2, max_states=4), machines_with_variables()))
    g = data.draw(properties(m))
    if m.variables:
        g = data.draw(st.sampled_from([g, E.Compare(">=", E.Var("n"), E.IntLit(2)),
                                       E.And((E.Var("f"), g))]))
    agree(m, g, data.draw(st.sampled_from(_states(m))))


@settings(max_examples=30, deadline=None)
@given(st.data())
def test_random_systems(data: st.DataObject) -> None:
    s = data.draw(st.one_of(composed(), cascades()))
    agree(s, data.draw(properties(s)), data.draw(st.sampled_from(_states(s))))


def test_intersection_and_a_range_violation() -> None:
    spec = load_file("specs/intersection.fsm")
    system = spec.systems["Intersection"]
    assert reachable_count(system) == 16
    r = check_never_bdd(system, E.And((E.Signal("sigG"), E.Signal("pedG"))))
    assert r.status == "holds" and r.statistics is not None
    assert r.statistics["states"] == 16 and r.statistics["engine"] == "bdd"
    m = load_text("""machine M {
        input go
        output up
        var n : 0..2 = 0
        initial a
        a -> b when go / up do n := n * 2 + 1
        b -> a when go do n := n + 1
        a -> a else
        b -> b else
    }""").machine("M")
    r = check_never_bdd(m, E.InState("zzz"))
    assert r.status == "fails" and r.counterexample is not None
    blocked = r.counterexample.blocked
    assert blocked is not None and "n := 5 leaves the range 0..2" in blocked.reason
    assert len(r.counterexample.steps) == 2  # go (n = 1), go (n = 2), then go: n := 5


def test_a_limit_gives_unknown() -> None:
    system = load_file("specs/intersection.fsm").systems["Intersection"]
    r = check_never_bdd(system, E.Signal("sigQ"), Limits(max_nodes=10))
    assert r.status == "unknown" and r.statistics is not None
    assert r.statistics["limit"] == "max-nodes"
    r = check_never_bdd(system, E.Signal("sigQ"), Limits(max_states=3))
    assert r.status == "unknown" and "state limit" in r.message


def test_the_limits_stop_the_construction_of_the_relation() -> None:
    """A node limit smaller than the relation of the intersection's first members stops
    the check while the relation is built (token lights 64 overran a 20 s limit there,
    before any image), with the figures; a time limit already passed, likewise."""
    system = load_file("specs/intersection.fsm").systems["Intersection"]
    guard = E.And((E.Signal("sigG"), E.Signal("pedG")))
    r = check_never_bdd(system, guard, Limits(max_nodes=50))
    assert r.status == "unknown" and "while the relation was built" in r.message, r.message
    assert r.statistics is not None and r.statistics["limit"] == "max-nodes"
    r = check_never_bdd(system, guard, Limits(timeout=1e-9))
    assert r.status == "unknown" and "while the relation was built" in r.message, r.message
    assert check_never_bdd(system, guard).status == "holds"


@settings(max_examples=30, deadline=None)
@given(st.data())
def test_info_counts_agree(data: st.DataObject) -> None:
    """``info --engine bdd`` against the explicit exploration: the same reachable states,
    diameter and declared parts, and a range violation where the explicit engine has
    one."""
    m = data.draw(st.one_of(machines(max_inputs=2, max_states=4), machines_with_variables(),
                            composed(), cascades()))
    bdd, explicit = describe_bdd(m), describe(m)
    assert bdd.complete and explicit.complete
    assert (bdd.reachable, bdd.diameter, bdd.states, bdd.initial) == \
        (explicit.reachable, explicit.diameter, explicit.states, explicit.initial)
    assert (bdd.violations > 0) == (explicit.violations > 0)
