"""Safety LTL on worker processes (``--workers``): the product of a system and the
automaton of a co-safe negation searched by workers that share memory
(fsmcheck/engine/shared.py) must give the single search's verdict, message (product
state counts included) and bad prefix, state for state, on random systems and formulas;
with the bounded search that shows a prefix goes on made to give up (so that the end of
the search decides), and with few ends tried that way.
"""

from __future__ import annotations

from unittest import mock

import pytest
from hypothesis import HealthCheck, Phase, given, settings
from hypothesis import strategies as st

from fsmcheck.analyses.statespace import replayed
from fsmcheck.engine import shared
from fsmcheck.engine.dask_cluster import DaskCluster
from fsmcheck.engine.limits import Limits
from fsmcheck.engine.workers import Workers, use_workers
from fsmcheck.lang import formula as T
from fsmcheck.lang.loader import load_file, load_text
from fsmcheck.results import CheckResult
from fsmcheck.temporal import ltl, ltl_product
from fsmcheck.temporal.fairness import Fairness
from fsmcheck.temporal.ltl import check_ltl, is_cosafe, simplify

from .test_ltl_product import cases

PHASES = tuple(p for p in Phase if p != Phase.explain)
LIGHT = load_file("specs/traffic_light.fsm").machine("TrafficLight")


def on_workers(subject: object, f: T.Formula, parts: int, owners: bool = False,
               cluster: object = None, **kw: object
               ) -> tuple[CheckResult, CheckResult, Workers]:
    """The check on one worker and on ``parts`` worker processes (sharing memory, or
    owning states with ``owners``), or on a Dask ``cluster``: the same verdict, message
    and counterexample, and the same bad-prefix ends tried, in the same order."""
    tried: list[list[int]] = [[], []]  # the bad-prefix ends tried, by the system state

    def tries(k: int) -> object:
        def continues(product: object, code: int, budget: int) -> bool | None:
            tried[k].append(code)
            return ltl_product.continues(product, code, budget)  # type: ignore[arg-type]
        return continues

    with mock.patch.object(ltl, "continues", tries(0)):
        single = check_ltl(subject, f, vector=True, **kw)  # type: ignore[arg-type]
    workers = Workers(parts, cluster=cluster)
    with use_workers(workers), mock.patch.object(shared, "BYTEMAP_STATES",
                                                 0 if owners else shared.BYTEMAP_STATES), \
            mock.patch.object(ltl, "continues", tries(1)):
        parted = check_ltl(subject, f, vector=True, **kw)  # type: ignore[arg-type]
    assert tried[0] == tried[1]  # the same ends, in the same order
    assert (parted.status, parted.message) == (single.status, single.message), \
        T.to_string(f)
    assert parted.counterexample == single.counterexample
    if parted.counterexample is not None:
        replayed(subject, parted.counterexample)  # type: ignore[arg-type]
    return single, parted, workers


def safety(f: T.Formula) -> bool:
    return is_cosafe(simplify(T.Not(f)))


@settings(max_examples=40, deadline=None, phases=PHASES,
          suppress_health_check=[HealthCheck.too_slow])
@given(cases(), st.integers(2, 3), st.sampled_from([ltl.CONTINUE_BUDGET, 1]),
       st.sampled_from([ltl.EARLY_CHECKS, 1]), st.booleans())
def test_safety_on_workers_is_the_single_search(case: tuple[object, T.Formula, Fairness],
                                                parts: int, budget: int, early: int,
                                                owners: bool) -> None:
    system, f, _fairness = case
    with mock.patch.object(ltl, "CONTINUE_BUDGET", budget), \
            mock.patch.object(ltl, "EARLY_CHECKS", early):
        _single, _parted, workers = on_workers(system, f, parts, owners)
    if safety(f):  # the product search ran on the workers (or says why not)
        assert workers.used, T.to_string(f)
        assert any(u.startswith("partitioned") or "ltl safety" in u for u in workers.used)


def test_safety_on_dask_workers(dask_cluster: DaskCluster) -> None:
    _s, r, workers = on_workers(LIGHT, T.parse("G (sigG -> X sigG)"), 2,
                                cluster=dask_cluster)
    assert r.status == "fails" and any("Dask" in u for u in workers.used)
    with mock.patch.object(ltl, "CONTINUE_BUDGET", 1):  # decided at the end of the search
        _s, r, _w = on_workers(LIGHT, T.parse("G (sigY -> X (sigY || sigR))"), 2,
                               cluster=dask_cluster)
    assert r.status == "holds"


@pytest.mark.parametrize(("parts", "owners"), [(2, False), (4, False), (2, True), (3, True)])
def test_safety_verdicts_on_workers(parts: int, owners: bool) -> None:
    _s, r, workers = on_workers(LIGHT, T.parse("G (sigG -> X sigG)"), parts, owners)
    assert r.status == "fails" and "is violated after" in r.message
    assert any(("shared memory" in u) != owners for u in workers.used)
    _s, r, _w = on_workers(LIGHT, T.parse("G (sigY -> X (sigY || sigR))"), parts, owners)
    assert r.status == "holds"
    _s, r, _w = on_workers(LIGHT, T.parse("G (sigY -> X (sigY || sigR))"), parts, owners,
                           limits=Limits(max_states=5))
    assert r.status == "unknown"
    dead = load_text("machine M {\n    input a\n    output x\n    initial s0\n"
                     "    s0 -> dead when a / x\n    s0 -> loop when !a\n"
                     "    loop -> loop / x\n}\n").machine("M")
    for budget in (ltl.CONTINUE_BUDGET, 1):  # a prefix into a dead end is no bad prefix
        with mock.patch.object(ltl, "CONTINUE_BUDGET", budget):
            _s, r, _w = on_workers(dead, T.parse("G !x"), parts, owners)
        assert r.status == "fails" and "is violated after 2 reactions" in r.message
    ranged = load_text("machine C {\n    input go\n    output o\n    var n : 0..3 = 0\n"
                       "    initial s\n    s -> s when go / o do n := n + 1\n"
                       "    s -> s else\n}\n").machine("C")
    _s, r, _w = on_workers(ranged, T.parse("G (o -> X o)"), parts, owners)
    assert r.status == "fails"
    _s, r, _w = on_workers(ranged, T.parse("G (o || !o)"), parts, owners)
    assert r.status == "fails" and "range" in r.message  # the counter leaves 0..3
    # a state whose other reaction leaves the range: the search stops before it
    # expands such a product state, and the workers must too
    late = load_text("machine L {\n    input a\n    var n : 0..3 = 0\n    initial s\n"
                     "    s -> g when a && n == 3\n    s -> s when !a do n := n + 1\n"
                     "    s -> s else\n    g -> g\n}\n").machine("L")
    _s, r, _w = on_workers(late, T.parse("G (a -> n < 3)"), parts, owners)
    assert r.status == "fails"
