"""LTL safety by bounded model checking against the explicit LTL checker: the specs'
formulas, random machines with random safety formulas, and the command line."""

from __future__ import annotations

from pathlib import Path

from hypothesis import given, settings
from hypothesis import strategies as st

from fsmcheck.lang import formula as T
from fsmcheck.lang.loader import load_file
from fsmcheck.model.expr import Signal
from fsmcheck.model.machine import Machine, Transition
from fsmcheck.results import CheckResult
from fsmcheck.symbolic.ltl_bmc import check_ltl_symbolic, is_safety
from fsmcheck.temporal.fairness import Fairness
from fsmcheck.temporal.ltl import check_ltl

from ..cli.console import fsmcheck
from ..random_machines import machines
from ..temporal.formulas import atoms

LIGHT = load_file("specs/traffic_light.fsm").machine("TrafficLight")
CROSSING = load_file("specs/intersection.fsm").systems["Intersection"]
DEPTH = 8


def agree(subject: Machine | object, f: T.Formula, depth: int = DEPTH) -> CheckResult:
    """bmc to ``depth`` and the explicit checker agree on ``f``: the same shortest bad
    prefix when it fails within the bound, and bmc never says holds."""
    explicit = check_ltl(subject, f)  # type: ignore[arg-type]
    bmc = check_ltl_symbolic(subject, f, None, "bmc", depth=depth)  # type: ignore[arg-type]
    assert bmc.status in ("fails", "unknown"), bmc.message
    if bmc.status == "fails":
        assert explicit.status == "fails", (explicit.message, bmc.message)
        assert explicit.counterexample is not None and bmc.counterexample is not None
        assert explicit.counterexample.loop_start is None
        assert bmc.counterexample.loop_start is None
        n = len(bmc.counterexample.steps)
        assert len(explicit.counterexample.steps) == n
        assert f"is violated after {n} reaction" in bmc.message
        assert "every continuation of this prefix violates it" in bmc.message
    else:
        assert f"no violation of {T.to_string(f)} up to depth {depth}" in bmc.message
        assert "proves nothing beyond it" in bmc.message
        cex = explicit.counterexample
        # a violation the explicit checker finds within the bound, bmc finds too
        assert explicit.status != "fails" or cex is None or cex.loop_start is not None \
            or len(cex.steps) > depth, (explicit.message, bmc.message)
    return bmc


def test_the_traffic_light_formulas() -> None:
    states = T.states_named(LIGHT.states)
    for text, status, n in [("G (sigY -> X (sigY || sigR))", "unknown", None),
                            ("G (green -> sigG || sigY)", "unknown", None),
                            ("G (sigG -> X sigG)", "fails", 2),
                            ("G !sigY", "fails", 2),
                            ("G (red -> X red)", "fails", 2),
                            ("G !sigG", "fails", 1)]:
        r = agree(LIGHT, T.parse(text, atom=states))
        assert r.status == status, (text, r.message)
        if n is not None:
            assert r.counterexample is not None and len(r.counterexample.steps) == n, text


def test_the_intersection_formulas() -> None:
    for text, status in [("G !(sigG && pedG)", "unknown"), ("G !(sigY && pedG)", "unknown"),
                         ("G (sigG -> X sigG)", "fails"), ("G !pedG", "fails"),
                         ("G (pedG -> X (pedG || pedR))", None)]:
        r = agree(CROSSING, T.parse(text), depth=6)
        assert status is None or r.status == status, (text, r.message)


def test_a_formula_that_holds_is_unknown_under_bmc_never_holds() -> None:
    f = T.parse("G (sigY -> X (sigY || sigR))")
    assert check_ltl(LIGHT, f).status == "holds"
    r = check_ltl_symbolic(LIGHT, f, None, "bmc", depth=3)
    assert r.status == "unknown"
    assert "no violation of G (sigY -> X (sigY || sigR)) up to depth 3" in r.message


def test_a_bad_prefix_that_cannot_go_on_is_no_violation() -> None:
    """Runs are infinite: a prefix into a state without a reaction violates nothing."""
    from fsmcheck.model.expr import TRUE

    m = Machine("Stop", (), ("x",), ("s0", "s1", "s2"), ("s0",),
                (Transition("s0", "s0", TRUE, frozenset(), line=10),
                 Transition("s0", "s1", TRUE, frozenset({"x"}), line=11),
                 Transition("s1", "s2", TRUE, frozenset(), line=12)))
    f = T.parse("G !x")
    assert check_ltl(m, f).status == "holds"
    r = agree(m, f, depth=4)
    assert r.status == "unknown"
    # with a way on from s2, the same prefix is a violation
    m2 = Machine("Go", (), ("x",), m.states, m.initial,
                 (*m.transitions, Transition("s2", "s0", TRUE, frozenset(), line=13)))
    r = agree(m2, f, depth=4)
    assert r.status == "fails" and r.counterexample is not None
    assert len(r.counterexample.steps) == 1 and r.counterexample.final == "s1"


def test_liveness_and_fairness_are_left_to_the_explicit_engine() -> None:
    live = T.parse("G F sigG")
    assert not is_safety(live) and is_safety(T.parse("G (sigY -> X sigR)"))
    for engine in ("bmc", "induction", "pdr"):
        r = check_ltl_symbolic(LIGHT, live, None, engine)  # type: ignore[arg-type]
        assert r.status == "unknown" and "only safety LTL formulas" in r.message
        assert "--engine explicit" in r.message
    r = check_ltl_symbolic(LIGHT, T.parse("G !sigY"), Fairness((Signal("timeG"),)), "bmc")
    assert r.status == "unknown" and "fairness" in r.message
    # auto on a small system: the explicit checker decides, as without --engine
    r = check_ltl_symbolic(LIGHT, live, None, "auto")
    assert r.status == check_ltl(LIGHT, live).status == "fails"
    assert "[auto: explicit" in r.message


def _safety(base: st.SearchStrategy[T.Formula]) -> st.SearchStrategy[T.Formula]:
    """Safety formulas: literals under && || X G W R (never U or F)."""
    leaf = st.one_of(base, base.map(T.Not), st.sampled_from([T.TRUE, T.FALSE]))

    def extend(sub: st.SearchStrategy[T.Formula]) -> st.SearchStrategy[T.Formula]:
        unary = st.sampled_from([T.Always, T.Next])
        binary = st.sampled_from([T.And, T.Or, T.WeakUntil, T.Release])
        return st.one_of(st.tuples(unary, sub).map(lambda p: p[0](p[1])),
                         st.tuples(binary, sub, sub).map(lambda p: p[0](p[1], p[2])),
                         st.tuples(leaf, sub).map(lambda p: T.Always(T.Implies(*p))))

    return st.recursive(leaf, extend, max_leaves=5)


SAFETY = _safety(atoms(signals=("a", "b", "x", "y"), states=("s0", "s1")))


@settings(max_examples=30, deadline=None)
@given(machines(max_inputs=2, max_states=3), SAFETY)
def test_bmc_failures_are_the_explicit_failures(m: Machine, f: T.Formula) -> None:
    assert is_safety(f)
    # stutter: every state has a reaction, so every bad prefix continues forever
    m = Machine(m.name, m.inputs, m.outputs, m.states, m.initial, m.transitions, True)
    agree(m, f, depth=5)


SPEC = """\
machine Blink {
    input go
    output on
    states off, lit
    initial off
    off -> lit when go / on
    lit -> off
    check ltl G (on -> X on)
    check ltl G F on
}
"""


def test_the_command_line(tmp_path: Path) -> None:
    path = tmp_path / "blink.fsm"
    path.write_text(SPEC)
    proc = fsmcheck("check", str(path), "--engine", "bmc")
    out = proc.stdout
    assert proc.returncode == 1, out
    assert "is violated after 2 reactions: every continuation of this prefix violates it" \
        in out
    assert "{go}" in out and "{on}" in out  # the prefix
    line = next(x for x in out.splitlines() if "G F on" in x)
    assert "holds" not in line and "unknown" in line
    assert "only safety LTL formulas" in out
    assert fsmcheck("check", str(path)).returncode == 1  # explicit: fails too


BIG = """\
machine Counter {
    input go
    output hi
    var n : 0..3000000 = 0
    initial s
    s -> s when go && n < 3000000 / hi do n := n + 1
    s -> s when !go || n == 3000000
}
"""


def test_auto_on_a_large_system_decides_safety_by_bmc() -> None:
    from fsmcheck.lang.loader import load_text

    m = load_text(BIG, "<big>").machine("Counter")
    r = check_ltl_symbolic(m, T.parse("G (hi -> X hi)"), None, "auto")
    assert r.status == "fails" and "[auto: bmc to depth 20" in r.message, r.message
    t = r.counterexample
    assert t is not None and len(t.steps) == 2 and t.loop_start is None
    assert "hi" in t.steps[0].output and "hi" not in t.steps[1].output
    # beyond the bound: n > 30 takes 31 reactions
    r = check_ltl_symbolic(m, T.parse("G !hi || G (n <= 30)"), None, "auto")
    assert r.status == "unknown" and "up to depth 20" in r.message, r.message


def test_the_module_examples_run() -> None:
    import doctest

    from fsmcheck.symbolic import ltl_bmc

    result = doctest.testmod(ltl_bmc, optionflags=doctest.ELLIPSIS)
    assert result.attempted > 0 and result.failed == 0
