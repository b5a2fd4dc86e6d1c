"""Hierarchical state machines (docs/statecharts.md): small machines whose flattening is
worked out by hand, the specs of Exercise 5 and of the maintenance light, golden errors
for misuse, and the flat language unchanged."""

from __future__ import annotations

from pathlib import Path

import pytest

from fsmcheck.analyses.determinacy import check_deterministic
from fsmcheck.analyses.simulate import is_trace, run
from fsmcheck.checks import run_check
from fsmcheck.cli.main import main
from fsmcheck.lang.ast import is_hierarchical
from fsmcheck.lang.loader import load_file, load_text
from fsmcheck.lang.parser import parse_text

from ..conftest import DATA
from .golden import REGEN, assert_well_formed

ROOT = Path(__file__).resolve().parents[2]
BAD = DATA / "bad_hierarchy"

LIGHT = """
machine Light {
    input tick, fault, repaired
    output red, green, flash
    initial normal
    normal -> maintenance MARK when fault / flash
    maintenance -> normal ENTRY when repaired
    normal {
        initial r
        r -> g when tick / green
        r -> r else / red
        g -> r when tick / red
        g -> g else / green
    }
    maintenance {
        initial dark
        dark -> dark
    }
}
"""


def light(mark: str = "", entry: str = "") -> str:
    return LIGHT.replace("MARK", mark).replace("ENTRY", entry)


def outputs(text: str, inputs: str) -> list[tuple[str, set[str]]]:
    m = load_text(text).machine("Light")
    xs = [frozenset(x.split()) for x in inputs.split(";")]
    trace = run(m, xs)
    assert is_trace(m, trace) is None
    return [(s.state, set(s.output)) for s in trace.steps] + [(trace.final, set())]


def test_non_preemptive_exit_lets_the_refinement_react_and_merges_outputs() -> None:
    # In normal.r on {tick, fault}: the refinement takes r -> g (green) and the outer
    # transition leaves for maintenance (flash), in one reaction.
    assert outputs(light(), "tick fault") == [
        ("normal.r", {"green", "flash"}), ("maintenance.dark", set())]


def test_preemptive_exit_stops_the_refinement() -> None:
    assert outputs(light("preemptive"), "tick fault") == [
        ("normal.r", {"flash"}), ("maintenance.dark", set())]


def test_reset_entry_restarts_and_history_entry_resumes() -> None:
    # tick: r -> g; fault: leave (g reacts first: stays g / green); repaired: re-enter.
    reset = outputs(light("preemptive"), "tick; fault; repaired")
    assert [s for s, _o in reset] == ["normal.r", "normal.g", "maintenance.dark", "normal.r"]
    hist = outputs(light("preemptive", "history"), "tick; fault; repaired")
    assert [s for s, _o in hist] == ["normal.r", "normal.g",
                                     "maintenance.dark H(normal.g)", "normal.g"]


def test_history_remembers_the_state_after_the_refinement_reacted() -> None:
    # Non-preemptive: on {tick, fault} in normal.r the refinement moves to g, and that
    # is the state history resumes.
    hist = outputs(light("", "history"), "tick fault; repaired")
    assert [s for s, _o in hist] == ["normal.r", "maintenance.dark H(normal.g)", "normal.g"]


def test_done_is_enabled_by_a_final_state_of_the_refinement() -> None:
    m = load_text("""
machine Job {
    input go
    output finished
    initial busy
    busy -> idle when done / finished
    idle -> busy when go
    idle -> idle else
    busy {
        initial step1
        final step2
        step1 -> step2
    }
}""").machine("Job")
    trace = run(m, [frozenset()] * 3 + [frozenset({"go"})])
    assert is_trace(m, trace) is None
    assert [(s.state, set(s.output)) for s in trace.steps] == [
        ("busy.step1", set()), ("busy.step2", {"finished"}), ("idle", set()),
        ("idle", set())]
    assert trace.final == "busy.step1"


def test_in_reads_a_parallel_region_at_the_start_of_the_reaction() -> None:
    m = load_text("""
machine Pair {
    input t
    output x
    initial run
    run {
        region A {
            initial a0
            a0 -> a1 when t
            a0 -> a0 else
            a1 -> a0
        }
        region B {
            initial b
            b -> b when in(A.a1) / x
            b -> b else
        }
    }
}""").machine("Pair")
    trace = run(m, [frozenset({"t"}), frozenset(), frozenset()])
    assert [(s.state, set(s.output)) for s in trace.steps] == [
        ("run.{A: a0, B: b}", set()), ("run.{A: a1, B: b}", {"x"}),
        ("run.{A: a0, B: b}", set())]


def test_a_witness_of_non_determinism_names_the_configuration() -> None:
    m = load_text(light().replace("r -> r else / red", "r -> r when tick / red")
                  ).machine("Light")
    result = check_deterministic(m)
    assert result.status == "fails"
    assert "normal.r" in result.message, result.message


def test_exercise_5_statechart_is_the_composed_system() -> None:
    spec = load_file(ROOT / "specs" / "intersection_statechart.fsm")
    outcomes = {c.text: run_check(spec, c) for c in spec.checks}
    assert all(o.status == "holds" for o in outcomes.values()), outcomes
    m = spec.machine("IntersectionChart")
    # One cycle of operation, as the composed system of specs/intersection.fsm runs it.
    system = spec.machine("Intersection")
    xs = [frozenset()] * 9
    chart, product = run(m, xs), run(system, xs)
    assert is_trace(m, chart) is None
    assert [s.output for s in chart.steps] == [s.output for s in product.steps]
    assert chart.steps[4].state == "run.{Environment: counting, Traffic: green, Ped: pedRed}"


def test_history_matters_for_the_maintenance_light() -> None:
    spec = load_file(ROOT / "specs" / "maintenance_light.fsm")
    by_line = {(c.subject, c.kind, c.negated): c for c in spec.checks}
    held = run_check(spec, by_line[("MaintainedLight", "ltl", False)])
    assert held.status == "holds"
    reset = by_line[("ResetLight", "ltl", True)]
    outcome = run_check(spec, reset)
    assert outcome.status == "holds"  # `check not`: the property fails under reset
    trace = outcome.result.counterexample
    assert trace is not None
    assert is_trace(spec.machine("ResetLight"), trace) is None
    assert any(s.state.startswith("maintenance") for s in trace.steps)


def test_flat_files_are_not_hierarchical() -> None:
    for path in sorted((ROOT / "specs").glob("*.fsm")):
        ast = parse_text(path.read_text(), str(path))
        expected = path.name in ("intersection_statechart.fsm", "maintenance_light.fsm")
        assert any(is_hierarchical(m) for m in ast.machines) == expected, path


def test_new_words_stay_names_in_flat_machines() -> None:
    m = load_text("""
machine Words {
    input region, final, history, preemptive, done
    output in
    initial region
    region -> final when history && !preemptive / in
    final -> region when done
}""").machine("Words")
    assert m.states == ("region", "final")


BAD_FILES = sorted(p.name for p in BAD.glob("*.fsm"))


@pytest.mark.parametrize("name", BAD_FILES)
def test_golden_diagnostic(name: str, capsys: pytest.CaptureFixture[str],
                           monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.chdir(BAD)
    capsys.readouterr()
    code = main(["check", name])
    stderr = capsys.readouterr().err
    assert code == 2
    assert_well_formed(stderr)
    expected = BAD / (Path(name).stem + ".expected")
    if REGEN:
        expected.write_text(stderr, encoding="utf-8")
        return
    assert stderr == expected.read_text(encoding="utf-8")
