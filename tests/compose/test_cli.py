"""``fsmcheck info``, ``compose``, and ``check``/``run`` on systems, end to end."""

from __future__ import annotations

import json
import subprocess
from pathlib import Path

from fsmcheck.analyses.simulate import behaviors
from fsmcheck.lang.loader import load_file, load_text

from ..conftest import SPECS
from .helpers import BROKEN_PEDESTRIAN, lights_text


def fsmcheck(*args: str, cwd: Path | None = None) -> subprocess.CompletedProcess[str]:
    proc = subprocess.run(["fsmcheck", *args], capture_output=True, text=True, timeout=120,
                          cwd=cwd)
    assert "Traceback" not in proc.stderr
    return proc


def test_info_json_has_the_cli_md_shape() -> None:
    p = fsmcheck("info", str(SPECS / "intersection.fsm"), "Intersection", "--format", "json")
    assert p.returncode == 0
    info = json.loads(p.stdout)
    assert {"name", "inputs", "outputs", "states", "initial", "reachable",
            "transitions"} <= set(info)
    assert info["name"] == "Intersection" and info["inputs"] == []
    assert info["states"] == 1 * 3 * 2 * 4
    assert info["initial"] == [{"Environment": "run", "TrafficLight": "red",
                                "PedestrianLight": "pedRed", "CycleMonitor": "waiting"}]
    assert info["reachable"] == 16 and info["diameter"] == 15


def test_info_on_lights_counts_3k_to_the_n(tmp_path: Path) -> None:
    f = tmp_path / "lights.fsm"
    f.write_text(lights_text(2, 3))
    p = fsmcheck("info", str(f), "Lights", "--format", "json")
    assert json.loads(p.stdout)["reachable"] == 81
    text = fsmcheck("info", str(f), "Light").stdout
    assert "reachable:   9 states" in text


def test_info_with_a_state_limit_is_inconclusive(tmp_path: Path) -> None:
    f = tmp_path / "lights.fsm"
    f.write_text(lights_text(2, 3))
    p = fsmcheck("info", str(f), "Lights", "--max-states", "5")
    assert p.returncode == 3
    assert "so far (stopped by max-states)" in p.stdout


def test_check_limits_give_unknown_and_exit_3() -> None:
    p = fsmcheck("check", str(SPECS / "intersection.fsm"), "--max-states", "3")
    assert p.returncode == 3, p.stdout + p.stderr
    assert "check never sigG && pedG ... unknown" in p.stdout
    assert "stopped at the state limit (--max-states)" in p.stdout


def test_check_a_broken_pedestrian_light_prints_the_trace(tmp_path: Path) -> None:
    for name in ("traffic_light.fsm", "environment.fsm"):
        (tmp_path / name).write_text((SPECS / name).read_text())
    (tmp_path / "broken.fsm").write_text(
        'import "traffic_light.fsm"\nimport "environment.fsm"\n' + BROKEN_PEDESTRIAN)
    p = fsmcheck("check", "broken.fsm", cwd=tmp_path)
    assert p.returncode == 1
    assert "check never sigG && pedG ... FAILS" in p.stdout
    assert "state = (Environment, TrafficLight, BrokenPed)" in p.stdout
    assert "3     (run, red, pedGreen)  absent  {timeR, isCar, sigG, pedG}" in p.stdout
    j = json.loads(fsmcheck("check", "broken.fsm", "--format", "json", cwd=tmp_path).stdout)
    (r,) = j["results"]
    assert r["counterexample"]["final"] == {"Environment": "run", "TrafficLight": "green",
                                            "BrokenPed": "pedGreen"}
    assert r["counterexample"]["steps"][0]["vars"] == {"Environment.count": 0}


def test_run_json_on_a_system_has_member_states() -> None:
    p = fsmcheck("run", str(SPECS / "intersection.fsm"), "Intersection", "--inputs", ";",
                 "--format", "json")
    t = json.loads(p.stdout)
    assert t["steps"][1]["state"]["PedestrianLight"] == "pedGreen"
    assert t["final"]["TrafficLight"] == "red"


def test_compose_prints_fsm_text_with_the_same_behaviors(tmp_path: Path) -> None:
    p = fsmcheck("compose", str(SPECS / "intersection.fsm"), "Intersection")
    assert p.returncode == 0
    again = load_text(p.stdout).machine("Intersection")
    flat = load_file(SPECS / "intersection.fsm").machine("Intersection")
    xs = [frozenset()] * 17
    assert behaviors(again, xs) == behaviors(flat, xs)
    assert len(behaviors(again, xs)) == 1  # deterministic, closed system


def test_compose_of_a_machine_is_a_usage_error() -> None:
    p = fsmcheck("compose", str(SPECS / "intersection.fsm"), "TrafficLight")
    assert p.returncode == 2
    assert "TrafficLight is a machine, not a system" in p.stderr


DATA = Path(__file__).resolve().parent / "data"


def test_the_tour_files_give_their_verdicts() -> None:
    assert fsmcheck("check", str(DATA / "broken_intersection.fsm")).returncode == 1
    assert fsmcheck("check", str(DATA / "feedback.fsm")).returncode == 0
    p = fsmcheck("check", str(DATA / "not_constructive.fsm"))
    assert p.returncode == 2
    assert "A.x -> B.y -> A; it is not constructive in state (a, b)" in p.stderr


def test_compose_all_states_keeps_every_combination() -> None:
    every = fsmcheck("compose", str(SPECS / "intersection.fsm"), "Intersection",
                     "--all-states").stdout
    some = fsmcheck("compose", str(SPECS / "intersection.fsm"), "Intersection").stdout
    assert len(load_text(every).machine("Intersection").states) == 24
    assert len(load_text(some).machine("Intersection").states) == 7


def test_wave_draws_a_system() -> None:
    p = fsmcheck("wave", str(SPECS / "intersection.fsm"), "Intersection", "--steps", "8",
                 "--signals", "sigR,sigY,sigG,pedG,pedR", "--format", "json")
    assert p.returncode == 0
    names = [row.get("name") for row in json.loads(p.stdout)["signal"]
             if isinstance(row, dict)]
    assert {"sigR", "sigY", "sigG", "pedG", "pedR"} <= set(names)


def test_long_searches_report_progress_and_stop_at_the_timeout(tmp_path: Path) -> None:
    f = tmp_path / "lights.fsm"
    f.write_text(lights_text(5, 10))  # 24,300,000 states: far beyond 2.5 s
    p = fsmcheck("info", str(f), "Lights", "--timeout", "2.5")
    assert p.returncode == 3
    assert "so far (stopped by timeout)" in p.stdout
    assert "fsmcheck: exploring: " in p.stderr and "states/s" in p.stderr


def test_bad_limits_are_usage_errors() -> None:
    p = fsmcheck("check", str(SPECS / "intersection.fsm"), "--max-states", "0")
    assert p.returncode == 2 and "--max-states must be at least 1, got 0" in p.stderr
    p = fsmcheck("info", str(SPECS / "intersection.fsm"), "Intersection", "--timeout", "-1")
    assert p.returncode == 2
    assert "--timeout must be a positive number of seconds, got -1" in p.stderr


def test_info_counts_range_violations(tmp_path: Path) -> None:
    f = tmp_path / "m.fsm"
    f.write_text("machine M {\n input go\n var n : 0..2 = 0\n initial s\n"
                 " s -> s when go do n := n + 1\n s -> s else\n}\n")
    p = fsmcheck("info", str(f), "M")
    assert "reachable:   3 states" in p.stdout
    assert "violations:  1 reaction leaves a variable's range" in p.stdout
    assert json.loads(fsmcheck("info", str(f), "M", "--format", "json").stdout)[
        "range_violations"] == 1


def test_an_overflowing_counter_is_a_violation_with_a_trace() -> None:
    p = fsmcheck("check", str(DATA / "overflow.fsm"), "--format", "json")
    assert p.returncode == 1
    (r,) = json.loads(p.stdout)["results"]
    assert r["counterexample"]["blocked"]["reason"].startswith("count := 4 leaves the range")
    assert len(r["counterexample"]["steps"]) == 3
