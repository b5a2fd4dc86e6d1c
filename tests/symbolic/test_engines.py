"""The symbolic engines against the explicit one: random machines and systems, random
invariants; every trace replays (the engines replay before returning) and BMC's is
shortest."""

from __future__ import annotations

from hypothesis import given, settings
from hypothesis import strategies as st

from fsmcheck.analyses.invariants import check_always, check_never
from fsmcheck.compose.build import make_system
from fsmcheck.lang.loader import load_file
from fsmcheck.model import expr as E
from fsmcheck.model.machine import Machine
from fsmcheck.model.system import Member, System, rename_machine
from fsmcheck.symbolic.engines import check_always_symbolic, check_never_symbolic

from ..random_machines import guards, machines


@st.composite
def systems(draw: st.DrawFn) -> System:
    """Two random machines in cascade: the second reads the first's outputs."""
    a = draw(machines(max_inputs=2, max_states=3))
    b = draw(machines(max_inputs=2, max_states=3))
    second = rename_machine(b, "B", {"a": "x", "b": "y", "x": "u", "y": "v"})
    return make_system("S", (Member("A", rename_machine(a, "A", {})), Member("B", second)))


def properties(names: tuple[str, ...], states: list[E.Expr]) -> st.SearchStrategy[E.Expr]:
    leaf = st.one_of(guards(names, max_leaves=3), st.sampled_from(states))
    return st.one_of(leaf, st.tuples(leaf, leaf).map(lambda p: E.And(p)))


def agree(subject: Machine | System, g: E.Expr, bounded: bool = False) -> None:
    explicit = check_never(subject, g)
    for engine in ("bmc", "induction", "pdr"):
        if engine == "bmc" and explicit.status == "holds" and not bounded:
            continue  # BMC to its whole bound; the intersection test covers it
        r = check_never_symbolic(subject, g, engine)  # type: ignore[arg-type]
        if engine == "bmc" and explicit.status == "holds":
            assert r.status == "unknown"  # a bound proves nothing
            continue
        assert r.status == explicit.status, (engine, E.to_text(g), r.message,
                                             explicit.message)
        if r.status == "fails":
            assert r.counterexample is not None and explicit.counterexample is not None
            if engine == "bmc":
                assert len(r.counterexample.steps) == len(explicit.counterexample.steps)


@settings(max_examples=40, deadline=None)
@given(st.data())
def test_engines_agree_on_random_machines(data: st.DataObject) -> None:
    m = data.draw(machines(max_inputs=2, max_states=4))
    g = data.draw(properties(("a", "b", "x", "y"), [E.InState(s) for s in m.states]))
    agree(m, g)


@settings(max_examples=25, deadline=None)
@given(st.data())
def test_engines_agree_on_random_systems(data: st.DataObject) -> None:
    s = data.draw(systems())
    states = [E.InState(st_, m.name) for m in s.members for st_ in m.machine.states]
    g = data.draw(properties(("a", "b", "x", "y", "u", "v"), states))
    agree(s, g)


def test_variables_and_the_intersection() -> None:
    system = load_file("specs/intersection.fsm").systems["Intersection"]
    agree(system, E.And((E.Signal("sigG"), E.Signal("pedG"))), bounded=True)
    for g in [E.Compare("==", E.Var("Environment.count"), E.IntLit(5)),
              E.And((E.InState("green", "TrafficLight"),
                     E.Compare("<", E.Var("Environment.count"), E.IntLit(3))))]:
        agree(system, g)
    a = check_always_symbolic(system, E.Or((E.Signal("pedG"), E.Signal("pedR"))), "pdr")
    assert a.status == check_always(system, E.Or((E.Signal("pedG"), E.Signal("pedR")))).status
    assert a.status == "holds" and "every reachable reaction satisfies" in a.message


def test_a_range_violation_is_unknown_not_holds() -> None:
    spec = load_file("specs/environment.fsm")
    m = spec.machine("Environment")
    from dataclasses import replace

    broken = replace(m, variables=tuple(replace(v, high=5) for v in m.variables))
    for engine in ("bmc", "induction", "pdr"):
        r = check_never_symbolic(broken, E.FALSE, engine)  # type: ignore[arg-type]
        assert r.status == "unknown" and "leaves its range" in r.message


def test_a_time_limit_gives_unknown_never_holds() -> None:
    import importlib.util
    from pathlib import Path

    from fsmcheck.engine.search import Limits
    from fsmcheck.lang.loader import load_text

    path = Path(__file__).resolve().parents[2] / "benchmarks" / "bench_temporal.py"
    spec = importlib.util.spec_from_file_location("bench_temporal", path)
    assert spec is not None and spec.loader is not None
    bench = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(bench)
    system = load_text(bench.token_lights_text(8), "<token lights>").systems["Lights"]
    two_green = E.disj(*(E.And((E.InState("green", f"l{i}"), E.InState("green", f"l{j}")))
                         for i in range(8) for j in range(i + 1, 8)))
    r = check_never_symbolic(system, two_green, "pdr", Limits(timeout=0.5))
    assert r.status == "unknown" and "pdr could not decide" in r.message


def test_an_enumerated_input_has_one_value_at_a_time() -> None:
    both = E.And((E.Signal("x=a"), E.Signal("x=b")))
    m = Machine.build("Enum", inputs=["x=a", "x=b", "go"], outputs=["hit"],
                      initial=["idle"],
                      transitions=[("idle", "done", both, ["hit"]),
                                   ("idle", "near", E.And((E.Signal("x=b"), E.Signal("go"))),
                                    []),
                                   ("idle", "idle", None, []), ("near", "near", None, []),
                                   ("done", "done", None, [])])
    done = E.InState("done")
    bmc = check_never_symbolic(m, done, "bmc")
    assert bmc.status == "unknown" and bmc.counterexample is None, bmc.message
    assert check_never_symbolic(m, done, "pdr").status == "holds"
    assert check_never_symbolic(m, both, "pdr").status == "holds"  # never both, even read
    near = check_never_symbolic(m, E.InState("near"), "bmc")  # one value with go: reachable
    assert near.status == "fails" and near.counterexample is not None
    assert near.counterexample.steps[0].input == frozenset({"x=b", "go"})


def test_pdr_checks_its_invariant_before_holds() -> None:
    from fsmcheck.compile import z3ic3 as ic3
    from fsmcheck.compile.z3system import Encoding

    system = load_file("specs/intersection.fsm").systems["Intersection"]
    enc = Encoding(system)
    bad = lambda s, x, t: enc.prop(E.And((E.InState("green", "TrafficLight"),  # noqa: E731
                                          E.InState("pedGreen", "PedestrianLight"))), s, None)
    clock = ic3._Clock(None)
    assert not ic3.verify(enc, bad, [], clock)  # the property alone is not inductive
    verdict, how = ic3.prove(enc, bad, None)
    assert verdict == "unreachable" and "verified" in how
    assert check_never(system, E.And((E.InState("green", "TrafficLight"),
                                      E.InState("pedGreen", "PedestrianLight")))).status == "holds"
