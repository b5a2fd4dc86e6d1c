"""The LTL product built a frontier at a time with numpy against the product built state
by state in Python, on random systems and formulas.

Both number the product states in the same breadth-first order, so they must give the
same result: the same verdict and message (product state counts included), the same
shortest bad prefix, the same lasso, whatever the chunk size and the index of keys; the
strong components of large products (scipy) must find what Tarjan's algorithm in Python
finds on small ones. Every lasso closes, violates the formula by the reference semantics
(:func:`holds_on_lasso`, on the trace's own letters) and is fair; every trace replays
through the simulator.
"""

from __future__ import annotations

from unittest import mock

import pytest
from hypothesis import HealthCheck, Phase, given, settings
from hypothesis import strategies as st

from fsmcheck.analyses.statespace import replayed
from fsmcheck.lang import formula as T
from fsmcheck.lang.loader import load_text
from fsmcheck.model import expr as E
from fsmcheck.model.trace import Trace
from fsmcheck.results import CheckResult
from fsmcheck.temporal import ltl, ltl_emptiness, ltl_product
from fsmcheck.temporal.fairness import Fairness
from fsmcheck.temporal.ltl import check_ltl, holds_on_lasso

from ..compose.test_composition_properties import systems
from .formulas import ltl_formulas
from .test_ltl import assert_closes

PHASES = tuple(p for p in Phase if p != Phase.explain)
Letter = tuple[frozenset[str], dict[str, int | bool], dict[str | None, str]]


def letters_of(subject: object, trace: Trace) -> list[Letter]:
    """The word a trace shows: signals present, variables, and the state of each member
    (read from the trace itself, not from the product)."""
    out: list[Letter] = []
    for step in trace.steps:
        parts = getattr(step.state, "parts", None)
        states: dict[str | None, str] = dict(parts) if parts else \
            {None: step.state, getattr(subject, "name", None): step.state}
        out.append((step.input | step.output, dict(step.vars), states))
    return out


def assert_valid(subject: object, f: T.Formula, fairness: Fairness, r: CheckResult) -> None:
    t = r.counterexample
    if r.status != "fails" or t is None:
        return
    replayed(subject, t)  # type: ignore[arg-type]
    if t.loop_start is None:
        return
    assert_closes(t)
    word = letters_of(subject, t)
    assert not holds_on_lasso(f, word, t.loop_start)
    for g in fairness.guards:
        assert any(E.holds(g, *letter) for letter in word[t.loop_start:])


@st.composite
def cases(draw: st.DrawFn) -> tuple[object, T.Formula, Fairness]:
    system = draw(systems())
    pool: list[E.Expr] = [E.Signal(s) for s in (*system.inputs, *system.outputs)]
    pool += [E.InState(s, m.name) for m in system.members for s in m.machine.states]
    base = st.sampled_from(pool).map(T.Atom)
    a, b = draw(base), draw(base)
    shapes = [T.Always(T.Eventually(a)), T.Eventually(T.Always(a)),
              T.Always(T.Implies(a, T.Eventually(b))), T.Until(a, b),
              T.Always(T.Implies(a, T.Next(b))), T.Always(T.Implies(a, T.Until(a, b)))]
    f = draw(st.one_of(st.sampled_from(shapes), ltl_formulas(base, max_leaves=5)))
    fair = draw(st.lists(st.sampled_from(pool), max_size=2, unique=True)) \
        if draw(st.integers(0, 3)) == 0 else []
    return system, f, Fairness(tuple(fair))


def both(subject: object, f: T.Formula, fairness: Fairness, chunk: int,
         dense: bool) -> tuple[CheckResult, CheckResult]:
    """Per state with Tarjan's components; vector with scipy's (even on small products),
    and without the bounded search that shows early that a bad prefix's state goes on
    (so the end of the search decides, from its deadlocks or its graph)."""
    plain = check_ltl(subject, f, fairness, vector=False)  # type: ignore[arg-type]
    with mock.patch.object(ltl_product, "CHUNK", chunk), \
            mock.patch.object(ltl_product, "DENSE_INDEX", 1 << 40 if dense else 0), \
            mock.patch.object(ltl_emptiness, "SWITCH_AT", 0), \
            mock.patch.object(ltl, "CONTINUE_BUDGET", 1):
        fast = check_ltl(subject, f, fairness, vector=True)  # type: ignore[arg-type]
    return plain, fast


@settings(max_examples=80, deadline=None, phases=PHASES,
          suppress_health_check=[HealthCheck.too_slow])
@given(cases(), st.sampled_from([1, 2, 7, ltl_product.CHUNK]), st.booleans())
def test_the_array_product_gives_the_per_state_answer(
        case: tuple[object, T.Formula, Fairness], chunk: int, dense: bool) -> None:
    system, f, fairness = case
    plain, fast = both(system, f, fairness, chunk, dense)
    assert (plain.status, plain.message) == (fast.status, fast.message), T.to_string(f)
    assert plain.counterexample == fast.counterexample
    assert_valid(system, f, fairness, plain)


@pytest.mark.parametrize("budget", [ltl.CONTINUE_BUDGET, 1])
@pytest.mark.parametrize("vector", [False, True])
def test_a_prefix_into_a_dead_end_is_no_bad_prefix(budget: int, vector: bool) -> None:
    """``G !x``: with ``a`` the machine emits x into a state without any reaction (runs
    stop there, so they are not runs); without ``a`` it goes where x is emitted forever."""
    m = load_text("machine M {\n    input a\n    output x\n    initial s0\n"
                  "    s0 -> dead when a / x\n    s0 -> loop when !a\n    loop -> loop / x\n"
                  "}\n").machine("M")
    with mock.patch.object(ltl, "CONTINUE_BUDGET", budget):
        r = check_ltl(m, T.parse("G !x"), vector=vector)
    assert r.status == "fails" and "is violated after 2 reactions" in r.message
    t = r.counterexample
    assert t is not None and t.loop_start is None and [s.state for s in t.steps] == \
        ["s0", "loop"]
    replayed(m, t)


@pytest.mark.parametrize("vector", [False, True])
def test_two_reactions_to_one_target_make_one_edge_with_both_masks(vector: bool) -> None:
    """``s0`` goes to ``s1`` by two reactions (``x`` with ``a``, ``y`` without): the
    product graph that liveness reads holds one edge per (source, target), the
    acceptance masks or-ed, per state as with numpy (where finding such repeats is
    asked for only when edges are stored)."""
    from fsmcheck.engine.limits import Budget
    from fsmcheck.engine.model import StateSpace
    from fsmcheck.temporal.ltl_tableau import to_buchi

    m = load_text("machine M {\n    input a\n    output x, y\n    initial s0\n"
                  "    s0 -> s1 when a / x\n    s0 -> s1 when !a / y\n    s1 -> s0\n"
                  "}\n").machine("M")
    f = T.parse("G F x && G F y")
    budget = Budget()
    buchi = to_buchi(T.Not(f), (), budget)
    observed = frozenset().union(*(E.signals_of(a) for a in buchi.atoms))
    with mock.patch.object(ltl_emptiness, "SWITCH_AT", 0):
        p = ltl_product.Product(m, StateSpace(m, observed), buchi, Fairness(), edges=True,
                                vector=vector)
        p.explore(budget)
    g = p.graph
    pairs = [(i, g.targets[e]) for i in range(g.expanded) for e in g.edges_of(i)]
    assert pairs and len(pairs) == len(set(pairs))
    reference = ltl_product.Product(m, StateSpace(m, observed), buchi, Fairness(),
                                    edges=True, vector=False)
    reference.explore(Budget())
    assert list(g.targets) == list(reference.graph.targets)
    assert list(g.acc) == list(reference.graph.acc)
