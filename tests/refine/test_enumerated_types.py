"""Refinement and equivalence with enumerated signals: a signal is one port, its values
its type. An output value the specification never emits is a behavior it lacks (found
with a trace), never dropped by the projection on the specification's signals; an input
value the implementation does not know is a type error."""

from __future__ import annotations

from fsmcheck.analyses.bisimulation import check_bisimulation
from fsmcheck.analyses.refinement import check_containment
from fsmcheck.analyses.simulate import is_trace
from fsmcheck.analyses.simulation import check_simulation
from fsmcheck.lang.loader import load_text

SPEC = """
machine Spec {
    input  i : {a, b}
    output o : {x, y}
    initial s
    stutter
    s -> s when i == a / o = x
    s -> s when i == b
}
"""


def pair(impl_body: str, impl_inputs: str = "i : {a, b}",
         impl_outputs: str = "o : {x, y}"):  # type: ignore[no-untyped-def]
    spec = load_text(SPEC + f"""
machine Impl {{
    input  {impl_inputs}
    output {impl_outputs}
    initial s
    stutter
{impl_body}
}}""")
    return spec.machine("Impl"), spec.machine("Spec")


def test_an_output_value_the_spec_never_emits_there_is_found_with_a_trace() -> None:
    impl, spec = pair("    s -> s when i == a / o = x\n    s -> s when i == b / o = y")
    r = check_containment(impl, spec)
    assert r.status == "fails" and not r.type_errors
    assert r.counterexample is not None and is_trace(impl, r.counterexample) is None
    assert [s.output for s in r.counterexample.steps][-1] == frozenset({"o=y"})


def test_an_output_value_the_spec_does_not_declare_is_compared_too() -> None:
    # Spec emits nothing on i == b; Impl emits o = z there, a value Spec does not
    # even have: projected on Spec's signals it would vanish, and must not.
    impl, spec = pair("    s -> s when i == a / o = x\n    s -> s when i == b / o = z",
                      impl_outputs="o : {x, z}")
    r = check_containment(impl, spec)
    assert r.status == "fails" and not r.type_errors
    assert r.counterexample is not None and is_trace(impl, r.counterexample) is None
    assert r.counterexample.steps[-1].output == frozenset({"o=z"})
    assert check_simulation(impl, spec).status == "fails"
    b = check_bisimulation(impl, spec)
    assert b.status == "fails" and "signals differ" not in b.message


def test_fewer_output_values_and_more_input_values_refine() -> None:
    impl, spec = pair("    s -> s when i == a / o = x\n    s -> s when i == b || i == c",
                      impl_inputs="i : {a, b, c}", impl_outputs="o : {x}")
    assert check_containment(impl, spec).status == "holds"
    assert check_simulation(impl, spec).status == "holds"


def test_an_input_value_the_implementation_lacks_is_a_type_error() -> None:
    impl, spec = pair("    s -> s when i == a / o = x", impl_inputs="i : {a}")
    r = check_containment(impl, spec)
    assert r.status == "fails"
    assert r.type_errors == ("Impl has no reaction to i=b, a value of the input 'i' that "
                             "Spec's environment may provide",)
    b = check_bisimulation(impl, spec)
    assert b.status == "fails" and "input 'i=b' of Spec is not an input of Impl" in b.message
