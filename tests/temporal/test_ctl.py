"""CTL: agreement with LTL on the formulas both logics can write (two independent
algorithms: fixpoint labelling and the Büchi product), with and without fairness;
evidence that replays; invariants and ``AG``."""

from __future__ import annotations

from collections.abc import Callable

from hypothesis import given, settings
from hypothesis import strategies as st

from fsmcheck.analyses.invariants import check_always
from fsmcheck.engine.model import StateSpace
from fsmcheck.engine.search import explore
from fsmcheck.lang import formula as T
from fsmcheck.lang.loader import load_file
from fsmcheck.model import expr as E
from fsmcheck.model.machine import Machine
from fsmcheck.model.system import System
from fsmcheck.temporal.ctl import check_ctl
from fsmcheck.temporal.fairness import Fairness
from fsmcheck.temporal.ltl import check_ltl

from ..compose.test_composition_properties import systems
from ..random_machines import machines
from .formulas import atoms
from .test_ltl import assert_closes

LIGHT = load_file("specs/traffic_light.fsm").machine("TrafficLight")
STATES = T.states_named(LIGHT.states)


def _a(op: type[T.Next | T.Always | T.Eventually]) -> Callable[[T.Formula], T.Formula]:
    return lambda f: T.Quantified("A", op(f))


# (LTL, CTL) pairs that mean the same on every model: A over one path operator.
PAIRS: list[Callable[[T.Formula, T.Formula], tuple[T.Formula, T.Formula]]] = [
    lambda p, q: (T.Always(p), _a(T.Always)(p)),
    lambda p, q: (T.Eventually(p), _a(T.Eventually)(p)),
    lambda p, q: (T.Next(p), _a(T.Next)(p)),
    lambda p, q: (T.Until(p, q), T.Quantified("A", T.Until(p, q))),
    lambda p, q: (T.Always(T.Eventually(p)), _a(T.Always)(_a(T.Eventually)(p))),
    lambda p, q: (T.Always(T.Implies(p, T.Eventually(q))),
                  _a(T.Always)(T.Implies(p, _a(T.Eventually)(q)))),
    lambda p, q: (T.Always(T.Implies(p, T.Next(q))), _a(T.Always)(T.Implies(p, _a(T.Next)(q)))),
]
ATOMS = atoms(signals=("a", "b", "x", "y"), states=("s0", "s1"))


@settings(max_examples=120, deadline=None)
@given(machines(max_inputs=2, max_states=4), st.sampled_from(range(len(PAIRS))), ATOMS,
       st.one_of(ATOMS, ATOMS.map(T.Not)),
       st.lists(ATOMS.map(lambda f: f.expr), max_size=2))
def test_ltl_and_ctl_agree(m: Machine, k: int, p: T.Formula, q: T.Formula,
                           fair: list) -> None:  # type: ignore[type-arg]
    ltl, ctl = PAIRS[k](p, q)
    fairness = Fairness(tuple(fair))
    r1 = check_ltl(m, ltl, fairness)
    r2 = check_ctl(m, ctl, fairness)
    assert r1.status == r2.status, (T.to_string(ltl), r1.message, r2.message)
    for r in (r1, r2):
        t = r.counterexample
        if r.status == "fails" and t is not None and t.loop_start is not None:
            assert_closes(t)


@settings(max_examples=60, deadline=None)
@given(machines(max_inputs=2, max_states=4), ATOMS)
def test_ag_is_always_where_no_run_stops(m: Machine, p: T.Formula) -> None:
    assert isinstance(p, T.Atom)
    space = StateSpace(m)
    search = explore(space)
    stops = any(not list(space.edges(c)) for c in search.states)
    r = check_ctl(m, T.Quantified("A", T.Always(p)))
    if not stops:
        assert r.status == check_always(m, p.expr).status


def test_the_traffic_light() -> None:
    def ctl(text: str, fairness: Fairness | None = None) -> str:
        return check_ctl(LIGHT, T.parse(text, "ctl", atom=STATES), fairness).status

    assert ctl("AG EF green") == "holds"
    assert ctl("EG red") == "fails"  # not from the initial reaction that turns green
    assert ctl("AF !red") == "fails"  # but from the others red may last forever
    assert ctl("AG (sigY -> AX (sigY || sigR))") == "holds"
    assert ctl("AF green") == "fails"
    assert ctl("EF (green && sigR)") == "fails"
    assert ctl("A[red W green]") == "holds"
    assert ctl("A[red U green]") == "fails"
    assert ctl("E[!yellow U green]") == "holds"


def test_evidence_replays_and_closes() -> None:
    r = check_ctl(LIGHT, T.parse("AF green", "ctl", atom=STATES))
    assert r.status == "fails" and r.counterexample is not None
    assert_closes(r.counterexample)
    w = check_ctl(LIGHT, T.parse("EF yellow", "ctl", atom=STATES))
    assert w.status == "holds" and w.counterexample is not None
    assert w.counterexample.final == "yellow"
    g = check_ctl(LIGHT, T.parse("AF !red", "ctl", atom=STATES))
    assert g.status == "fails" and g.counterexample is not None
    assert_closes(g.counterexample)  # EG red, from the initial reaction where it holds
    assert {s.state for s in g.counterexample.steps} == {"red"}
    u = check_ctl(LIGHT, T.parse("AG (red -> A[red U green])", "ctl", atom=STATES))
    assert u.status == "fails"


def test_fair_ctl() -> None:
    fair = Fairness((E.And((E.Signal("timeR"), E.Signal("isCar"))), E.Signal("timeG"),
                     E.Signal("timeY")))
    assert check_ctl(LIGHT, T.parse("AG AF green", "ctl", atom=STATES), fair).status == "holds"
    assert check_ctl(LIGHT, T.parse("AG AF green", "ctl", atom=STATES)).status == "fails"


@settings(max_examples=60, deadline=None)
@given(systems(), st.sampled_from(range(len(PAIRS))), st.data())
def test_ltl_and_ctl_agree_on_systems(system: System, k: int, data: st.DataObject) -> None:
    """The same on random compositions (interleaving, variables, range violations, which
    both report first), whose reaction arrays the vector expansion or the per-state one
    builds."""
    names = sorted({*system.inputs, *system.outputs} - set(system.hidden))
    pool = [E.Signal(n) for n in names] + [E.InState(s, m.name) for m in system.members
                                             for s in m.machine.states]
    p, q = (T.Atom(data.draw(st.sampled_from(pool))) for _ in range(2))
    ltl, ctl = PAIRS[k](p, q)
    r1, r2 = check_ltl(system, ltl), check_ctl(system, ctl)
    assert r1.status == r2.status, (T.to_string(ltl), r1.message, r2.message)


def test_more_than_62_signals() -> None:
    """Atoms on the Python-int arrays of a wide machine (one call per reaction)."""
    inputs = [f"i{k}" for k in range(64)]
    m = Machine.build("Wide", inputs=inputs, outputs=["o"], initial=["s0"], transitions=[
        ("s0", "s1", E.Signal("i63"), ["o"]), ("s0", "s0", E.Not(E.Signal("i63")), []),
        ("s1", "s0", None, [])])
    assert check_ctl(m, T.parse("AG (o -> i63 && AX !o)", "ctl")).status == "holds"
    # from s1 on i63 (read by the formula, so decided) s0 may emit o next:
    assert check_ctl(m, T.parse("AG (i63 -> AX !o)", "ctl")).status == "fails"
    r = check_ctl(m, T.parse("AG !o", "ctl"))
    assert r.status == "fails" and r.counterexample is not None
    assert r.counterexample.steps[-1].output == frozenset({"o"})
