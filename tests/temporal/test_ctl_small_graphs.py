"""The CTL labelling searches a small graph in Python (so that a small spec's check does
not load scipy), and so does the LTL lasso search of a small product (numpy is not needed
for it): scipy's and numpy's own searches are the oracles. The same strong components, the
same breadth-first order and predecessors, and so the same verdicts and the same evidence
traces as the scipy path gives on the same graph."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import breadth_first_order, connected_components

from fsmcheck.temporal import ctl_graph, ltl_lasso
from fsmcheck.temporal.ctl import check_ctl
from fsmcheck.temporal.fairness import Fairness
from fsmcheck.temporal.ltl import check_ltl
from fsmcheck.temporal.ltl_product import ProductGraph

from ..random_machines import machines, machines_with_variables
from .formulas import ctl_formulas, ltl_formulas


@dataclass
class Edges:
    """What ``_successors`` reads of a reaction graph: sources, targets, the state count."""

    source: np.ndarray
    target: np.ndarray
    count: int


@st.composite
def graphs(draw: st.DrawFn) -> Edges:
    n = draw(st.integers(1, 12))
    pairs = draw(st.lists(st.tuples(st.integers(0, n - 1), st.integers(-1, n - 1)),
                          max_size=40))
    src = np.array([a for a, _ in pairs], dtype=np.int64)
    tgt = np.array([b for _, b in pairs], dtype=np.int64)
    return Edges(src, tgt, n)


def _scipy_matrix(g: Edges, keep: np.ndarray) -> csr_matrix:
    ok = keep & (g.target >= 0)
    return csr_matrix((np.ones(int(ok.sum())), (g.source[ok], g.target[ok])),
                      shape=(g.count, g.count))


@settings(max_examples=150, deadline=None)
@given(graphs(), st.data())
def test_components_and_breadth_first_order_are_scipys(g: Edges, data: st.DataObject) -> None:
    keep = np.array(data.draw(st.lists(st.booleans(), min_size=len(g.source),
                                       max_size=len(g.source))), dtype=bool)
    succ = ctl_graph._successors(g, keep)  # type: ignore[arg-type]
    ours = ctl_graph._strong_components(succ)
    _n, theirs = connected_components(_scipy_matrix(g, keep), directed=True,
                                      connection="strong")
    for u in range(g.count):
        for v in range(g.count):
            assert (ours[u] == ours[v]) == (theirs[u] == theirs[v])
    start = data.draw(st.integers(0, g.count - 1))
    order, parent = ctl_graph._breadth_first(succ, [start])
    s_order, s_parent = breadth_first_order(_scipy_matrix(g, keep), start, directed=True,
                                            return_predecessors=True)
    assert order == s_order.tolist()
    assert [parent[v] for v in order[1:]] == [int(s_parent[v]) for v in s_order[1:]]


def same_with_and_without_the_python_path(check, module, m, f, fair) -> None:  # type: ignore[no-untyped-def]
    """``check`` on ``m`` gives the same verdict, message and evidence with the Python
    search of small graphs and with ``module.SMALL`` forcing the numpy/scipy one."""
    fairness = Fairness((m.transitions[0].guard,)) if fair and m.transitions else Fairness()
    small = check(m, f, fairness)
    mp = pytest.MonkeyPatch()
    try:
        mp.setattr(module, "SMALL", -1)
        large = check(m, f, fairness)
    finally:
        mp.undo()
    assert (small.status, small.message) == (large.status, large.message)
    assert small.counterexample == large.counterexample


@settings(max_examples=120, deadline=None)
@given(st.one_of(machines(max_inputs=2, max_states=4), machines_with_variables()),
       ctl_formulas(max_leaves=5), st.booleans())
def test_the_python_path_gives_scipys_verdicts_and_evidence(m, f, fair) -> None:  # type: ignore[no-untyped-def]
    same_with_and_without_the_python_path(check_ctl, ctl_graph, m, f, fair)


@settings(max_examples=120, deadline=None)
@given(st.one_of(machines(max_inputs=2, max_states=4), machines_with_variables()),
       ltl_formulas(), st.booleans())
def test_small_lassos_are_numpys(m, f, fair) -> None:  # type: ignore[no-untyped-def]
    """An LTL lasso of a small product is searched in Python (``ltl_lasso.SMALL``): the
    same stem and cycle as the numpy search over the same product."""
    same_with_and_without_the_python_path(check_ltl, ltl_lasso, m, f, fair)


@st.composite
def products(draw: st.DrawFn) -> ProductGraph:
    """A product graph's arrays as the lasso search reads them: states (some not yet
    expanded), their edges in order, an acceptance mask of two bits per edge."""
    g = ProductGraph(nq=1, acc_bits=2, edges=True)
    n = draw(st.integers(1, 10))
    g.keys.extend(range(n))
    g.expanded = draw(st.integers(0, n))
    for _ in range(g.expanded):
        out = draw(st.lists(st.tuples(st.integers(0, n - 1), st.integers(0, 3)), max_size=4))
        g.targets.extend(t for t, _ in out)
        g.acc.extend(a for _, a in out)
        g.ends.append(len(g.targets))
    return g


@settings(max_examples=300, deadline=None)
@given(products(), st.data())
def test_small_lasso_segments_are_numpys(g: ProductGraph, data: st.DataObject) -> None:
    """Segment by segment: the shortest path to an edge with the wanted bit (or to the
    target), one back into the entry first among those as short, the first met otherwise."""
    inside = data.draw(st.lists(st.booleans(), min_size=g.count, max_size=g.count))
    source, entry = (data.draw(st.integers(0, g.count - 1)) for _ in range(2))
    want = data.draw(st.sampled_from([1, 2]))
    target = data.draw(st.one_of(st.none(), st.integers(0, g.count - 1)))
    if target is not None:
        want = 0
    arrays = (g.indptr(), g.view("targets"), g.view("acc"), np.array(inside, dtype=bool))
    assert ltl_lasso._segment_small(g, bytearray(inside), source, want, target, entry) \
        == ltl_lasso._segment(arrays, source, want, target, entry)
