"""``fsmcheck refines``, ``minimise`` and ``conform`` (in process, through ``main``)."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import pytest

from fsmcheck.analyses.simulate import is_trace
from fsmcheck.cli.main import main
from fsmcheck.lang.loader import load_file, load_text
from fsmcheck.model.trace import Trace

from ..conftest import SPECS

REF = str(SPECS / "refinement.fsm")


def run(capsys: pytest.CaptureFixture[str], *args: str) -> tuple[int, str, str]:
    code = main(list(args))
    out, err = capsys.readouterr()
    return code, out, err


def run_json(capsys: pytest.CaptureFixture[str], *args: str) -> tuple[int, Any]:
    code, out, _ = run(capsys, *args, "--format", "json")
    return code, json.loads(out)


def test_refines_holds(capsys: pytest.CaptureFixture[str]) -> None:
    code, out, _ = run(capsys, "refines", REF, "TrafficLight", "LightOrder")
    assert code == 0
    assert out.startswith("TrafficLight refines LightOrder (trace containment) ... holds")


def test_refines_fails_with_a_replayable_json_counterexample(
        capsys: pytest.CaptureFixture[str]) -> None:
    code, data = run_json(capsys, "refines", REF, "SkippedYellow", "LightOrder")
    assert code == 1
    assert data["subject"] == "SkippedYellow" and data["check"] == "refines LightOrder"
    assert data["status"] == "fails" and data["failing_step"] == 1
    assert data["spec_states_before"] == ["green"]
    assert "step 1" in data["message"]
    trace = Trace.from_json(data["counterexample"])
    assert [s.to_json() for s in trace.steps] == [
        {"state": "red", "input": ["isCar", "timeR"], "output": ["sigG"], "vars": {}},
        {"state": "green", "input": ["timeG"], "output": ["sigR"], "vars": {}}]
    assert is_trace(load_file(REF).machine("SkippedYellow"), trace) is None


def test_refines_text_counterexample(capsys: pytest.CaptureFixture[str]) -> None:
    code, out, _ = run(capsys, "refines", REF, "LightOrder", "TrafficLight")
    assert code == 1
    assert "... FAILS" in out and "counterexample (a trace of LightOrder):" in out
    assert "final: green" in out


def test_simulation_relation_is_shown(capsys: pytest.CaptureFixture[str]) -> None:
    code, out, _ = run(capsys, "refines", REF, "TrafficLight", "LightOrder", "--relation",
                       "simulation", "--show-relation")
    assert code == 0
    assert "red <= red" in out and "green <= green" in out and "yellow <= yellow" in out
    code, data = run_json(capsys, "refines", REF, "TrafficLight", "LightOrder", "--relation",
                          "simulation", "--show-relation")
    assert data["simulation_relation"] == [["red", "red"], ["green", "green"],
                                           ["yellow", "yellow"]]


def test_bisimulation_relation(capsys: pytest.CaptureFixture[str]) -> None:
    code, data = run_json(capsys, "refines", REF, "TrafficLight", "TrafficLightSpelledOut",
                          "--relation", "bisimulation")
    assert code == 0 and data["status"] == "holds"
    code, data = run_json(capsys, "refines", REF, "TrafficLight", "LightOrder", "--relation",
                          "bisimulation")
    assert code == 1 and data["trace_of"] == "LightOrder"


def test_limit_is_inconclusive(capsys: pytest.CaptureFixture[str]) -> None:
    code, out, _ = run(capsys, "refines", REF, "TrafficLight", "LightOrder", "--max-states",
                       "1")
    assert code == 3 and "unknown" in out


def test_usage_errors(capsys: pytest.CaptureFixture[str]) -> None:
    code, _, err = run(capsys, "refines", REF, "TrafficLite", "LightOrder")
    assert code == 2 and "no machine 'TrafficLite'" in err and "TrafficLight" in err
    code, _, err = run(capsys, "refines", REF, "TrafficLight", "LightOrder", "--show-relation")
    assert code == 2 and "--relation simulation" in err


def test_minimise_prints_fsm_text_that_loads(capsys: pytest.CaptureFixture[str]) -> None:
    code, out, _ = run(capsys, "minimise", str(SPECS / "cars.fsm"), "Cars")
    assert code == 0
    assert "# Cars minimised by fsmcheck: 2 states -> 1 state" in out
    assert "#   noCar stands for noCar, car" in out
    m = load_text(out).machine("Cars")
    assert m.states == ("noCar",)


def test_conform(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    log = tmp_path / "log.jsonl"
    log.write_text('{"input": ["timeR"], "output": ["sigR"]}\n'
                   '{"input": ["timeR", "isCar"], "output": ["sigR"]}\n')
    code, out, _ = run(capsys, "conform", REF, "TrafficLight", str(log))
    assert code == 1 and "reaction 1 (line 2)" in out and "before it: {red}" in out
    code, data = run_json(capsys, "conform", REF, "LightOrder", str(log))
    assert code == 0 and data["status"] == "holds" and data["reactions"] == 2
    code, _, err = run(capsys, "conform", REF, "LightOrder", str(tmp_path / "none.csv"))
    assert code == 2 and "cannot read log" in err


def test_type_mismatch_is_reported_by_name(capsys: pytest.CaptureFixture[str],
                                          tmp_path: Path) -> None:
    f = tmp_path / "types.fsm"
    f.write_text("machine A {\n input x, z\n output o\n initial s\n s -> s / o\n}\n"
                 "machine B {\n input x\n output o, p\n initial s\n s -> s / o\n}\n")
    code, data = run_json(capsys, "refines", str(f), "A", "B")
    assert code == 1 and "counterexample" not in data
    assert data["type_errors"] == ["A requires input 'z', which B's environment does not "
                                   "provide", "A does not produce output 'p' of B"]
