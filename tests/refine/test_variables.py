"""Refinement, simulation and bisimulation of machines with variables and of systems,
through the engine, against a reference that knows nothing of cubes or packed states:
a subset construction over (state, valuation) configurations with the plain simulator.
"""

from __future__ import annotations

import itertools

from hypothesis import given, settings
from hypothesis import strategies as st

from fsmcheck.analyses.bisimulation import check_bisimulation
from fsmcheck.analyses.refinement import check_containment
from fsmcheck.analyses.simulate import is_trace, reactions
from fsmcheck.analyses.simulation import check_simulation
from fsmcheck.engine.model import StateSpace
from fsmcheck.engine.search import explore
from fsmcheck.lang.loader import load_file, load_text
from fsmcheck.model import expr as E
from fsmcheck.model.machine import Assignment, Machine, Symbol, Transition, Variable

from ..conftest import SPECS

LIGHTS = """
machine NoCarGreen {
    output sigG
    initial s
    s -> s
}
machine NotBothGreen {
    output sigG, pedG
    initial s
    s -> s / sigG
    s -> s / pedG
    s -> s
}
"""


def _intersection() -> tuple[Machine, Machine]:
    spec = load_file(SPECS / "intersection.fsm")
    return spec.machine("Intersection"), spec.machine("Environment")


def _lights(name: str) -> Machine:
    return load_text(LIGHTS).machine(name)


def test_intersection_refines_its_environment() -> None:
    # A system (its Environment has a counter) against a machine with a variable.
    system, env = _intersection()
    assert system.variables
    r = check_containment(system, env)
    assert r.holds, r.message
    assert check_simulation(system, env).holds


def test_intersection_refines_a_small_safety_specification() -> None:
    system, _env = _intersection()
    r = check_containment(system, _lights("NotBothGreen"))
    assert r.holds, r.message
    # One pair per reachable state of the system (the specification has one state),
    # as many as the engine's own search of the system finds.
    assert r.pairs == explore(StateSpace(load_file(SPECS / "intersection.fsm")
                                         .systems["Intersection"])).count == 16


def test_intersection_fails_a_specification_with_the_shortest_trace() -> None:
    system, _env = _intersection()
    r = check_containment(system, _lights("NoCarGreen"))
    assert r.status == "fails" and r.counterexample is not None
    # count 0..2: nothing, timeR, isCar; count 3: timeR && isCar turns the light green.
    assert r.failing_step == 3 and len(r.counterexample.steps) == 4
    assert "sigG" in r.counterexample.steps[-1].output
    assert dict(r.counterexample.steps[-1].vars) == {"Environment.count": 3}
    assert is_trace(system, r.counterexample) is None


def test_a_system_and_its_environment_are_not_bisimilar_by_type() -> None:
    system, env = _intersection()
    assert check_bisimulation(env, env).holds
    assert check_bisimulation(system, system).holds
    assert not check_bisimulation(system, env).holds


# -- random machines with a variable, against the reference ------------------------------

INPUTS = ("a",)
OUTPUTS = ("x", "y")
N = Variable("n", 0, 2, 0)


def _guard_atoms() -> list[E.Expr]:
    n = E.Var("n")
    return [E.TRUE, E.Signal("a"), E.negate(E.Signal("a")),
            E.Compare("==", n, E.IntLit(0)), E.Compare("<", n, E.IntLit(2)),
            E.conj(E.Signal("a"), E.Compare("==", n, E.IntLit(1)))]


def _updates() -> list[tuple[Assignment, ...]]:
    n = E.Var("n")
    return [(), (Assignment("n", E.IntLit(0)),),
            (Assignment("n", E.Arith("+", n, E.IntLit(1))),)]  # may leave 0..2: blocks


@st.composite
def machines_with_a_variable(draw: st.DrawFn, name: str) -> Machine:
    k = draw(st.integers(1, 3))
    states = [f"s{i}" for i in range(k)]
    transitions = []
    for s in states:
        for _ in range(draw(st.integers(0, 3))):
            transitions.append(Transition(
                s, draw(st.sampled_from(states)), draw(st.sampled_from(_guard_atoms())),
                frozenset(draw(st.lists(st.sampled_from(OUTPUTS), unique=True))),
                assignments=draw(st.sampled_from(_updates())), line=len(transitions) + 1))
    initial = draw(st.lists(st.sampled_from(states), min_size=1, max_size=2, unique=True))
    return Machine(name, INPUTS, OUTPUTS, tuple(states), tuple(initial),
                   tuple(transitions), False, (N,))


SYMBOLS: list[Symbol] = [frozenset(c) for r in range(len(INPUTS) + 1)
                         for c in itertools.combinations(INPUTS, r)]


def reference_contains(impl: Machine, spec: Machine) -> bool:
    """Subset construction over configurations (state, valuation), by the simulator."""
    def start(m: Machine) -> frozenset[tuple[str, tuple[tuple[str, int | bool], ...]]]:
        vals = tuple((v.name, v.initial) for v in m.variables)
        return frozenset((s, vals) for s in m.initial)

    todo = [(p, start(spec)) for p in start(impl)]
    seen = set(todo)
    while todo:
        (p, pv), ss = todo.pop()
        for x in SYMBOLS:
            for r in reactions(impl, p, x, pv):
                if r.violation is not None:
                    continue
                nxt = frozenset((q.target, q.valuation) for s, sv in ss
                                for q in reactions(spec, s, x, sv)
                                if q.output == r.output and q.violation is None)
                if not nxt:
                    return False
                key = ((r.target, r.valuation), nxt)
                if key not in seen:
                    seen.add(key)
                    todo.append(key)
    return True


@settings(max_examples=300, deadline=None)
@given(machines_with_a_variable("Impl"), machines_with_a_variable("Spec"))
def test_containment_with_variables_agrees_with_the_reference(impl: Machine,
                                                               spec: Machine) -> None:
    r = check_containment(impl, spec)
    assert r.holds == reference_contains(impl, spec)
    if not r.holds:  # replayed on both sides before it is reported; check again here
        assert r.counterexample is not None
        assert is_trace(impl, r.counterexample) is None


@settings(max_examples=150, deadline=None)
@given(machines_with_a_variable("Impl"), machines_with_a_variable("Spec"))
def test_simulation_with_variables_implies_containment(impl: Machine, spec: Machine) -> None:
    s = check_simulation(impl, spec)
    if s.holds:
        assert reference_contains(impl, spec)
    else:
        assert s.counterexample is not None
        assert is_trace(impl, s.counterexample) is None


@settings(max_examples=150, deadline=None)
@given(machines_with_a_variable("A"))
def test_a_machine_with_a_variable_is_bisimilar_to_itself(a: Machine) -> None:
    b = Machine("B", a.inputs, a.outputs, a.states, a.initial, a.transitions, False,
                a.variables)
    assert check_bisimulation(a, b).holds
