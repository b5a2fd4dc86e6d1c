"""``fsmcheck check`` end to end, through the console script (cli.md)."""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest

from ..conftest import DATA, SPECS
from ..lang.golden import BAD, HEAD
from .console import fsmcheck, fsmcheck_json

SEED_SPECS = ["specs/traffic_light.fsm", "specs/cars.fsm", "specs/light_order.fsm"]
BROKEN = "tests/data/broken_light.fsm"
RESULT_KEYS = {"file", "line", "subject", "check", "status", "message"}


def test_seed_specs_hold() -> None:
    proc = fsmcheck("check", *SEED_SPECS)
    assert proc.returncode == 0 and proc.stderr == ""
    lines = proc.stdout.splitlines()
    assert "specs/traffic_light.fsm:16: TrafficLight: check deterministic ... holds" in lines
    assert "specs/traffic_light.fsm:17: TrafficLight: check receptive ... holds" in lines
    assert "specs/cars.fsm:12: Cars: check not deterministic ... holds" in lines
    assert "    update(noCar, absent) enables lines 7 and 8" in lines
    assert "    several initial states: noCar, car" in lines
    assert lines[-1] == "11 checks: 11 hold, 0 fail, 0 unknown"


def test_json_shape() -> None:
    code, data = fsmcheck_json("check", *SEED_SPECS)
    assert code == 0
    assert set(data) == {"results", "summary", "errors"}
    assert data["errors"] == []
    assert data["summary"] == {"holds": 11, "fails": 0, "unknown": 0}
    by_key = {(r["file"], r["check"]): r for r in data["results"]}
    assert len(by_key) == 11
    for r in data["results"]:
        assert set(r) >= RESULT_KEYS
        assert isinstance(r["line"], int) and r["status"] in ("holds", "fails", "unknown")
        assert isinstance(r["message"], str) and r["message"]
    tl = by_key[("specs/traffic_light.fsm", "deterministic")]
    assert {k: tl[k] for k in RESULT_KEYS - {"message"}} == {
        "file": "specs/traffic_light.fsm", "line": 16, "subject": "TrafficLight",
        "check": "deterministic", "status": "holds"}
    assert "witness" not in tl
    # `check not deterministic` holds, and still carries the evidence.
    cars = by_key[("specs/cars.fsm", "not deterministic")]
    assert cars["status"] == "holds" and cars["line"] == 12 and cars["subject"] == "Cars"
    assert cars["witness"] == {"state": "noCar", "input": [], "transitions": [7, 8]}
    assert {"state": "car", "input": [], "transitions": [9, 10]} in cars["witnesses"]
    lo = by_key[("specs/light_order.fsm", "not deterministic")]
    assert lo["witness"] == {"state": "red", "input": [], "transitions": [10, 11]}


def test_failing_check_exits_1_with_the_witness_in_seed_notation() -> None:
    proc = fsmcheck("check", BROKEN)
    assert proc.returncode == 1
    lines = proc.stdout.splitlines()
    assert f"{BROKEN}:15: BrokenLight: check deterministic ... FAILS" in lines
    assert "    update(red, {timeR, isCar}) enables lines 7 and 9" in lines
    assert "    update(red, {isCar}) enables lines 8 and 9" in lines
    assert f"{BROKEN}:16: BrokenLight: check receptive ... FAILS" in lines
    assert "    update(red, {timeR}) enables no transition" in lines
    assert lines[-1] == "2 checks: 0 hold, 2 fail, 0 unknown"


def test_failing_check_json() -> None:
    code, data = fsmcheck_json("check", BROKEN)
    assert code == 1
    assert data["summary"] == {"holds": 0, "fails": 2, "unknown": 0}
    det, rec = data["results"]
    assert det["status"] == "fails" and det["check"] == "deterministic" and det["line"] == 15
    assert det["witness"] == {"state": "red", "input": ["isCar", "timeR"], "transitions": [7, 9]}
    assert rec["status"] == "fails" and rec["check"] == "receptive"
    assert rec["witness"] == {"state": "red", "input": ["timeR"], "transitions": []}


def test_check_not_fails_when_the_property_holds(tmp_path: Path) -> None:
    f = tmp_path / "tl.fsm"
    f.write_text((SPECS / "traffic_light.fsm").read_text().replace(
        "check deterministic", "check not deterministic"))
    code, data = fsmcheck_json("check", str(f))
    assert code == 1
    r = data["results"][0]
    assert r["check"] == "not deterministic" and r["status"] == "fails"
    assert r["message"] == ("TrafficLight is deterministic, but the check expects it not "
                            "to be")


def test_a_directory_and_several_paths(tmp_path: Path) -> None:
    (tmp_path / "nested" / "deeper").mkdir(parents=True)
    shutil.copy(SPECS / "traffic_light.fsm", tmp_path / "traffic_light.fsm")
    shutil.copy(SPECS / "cars.fsm", tmp_path / "nested" / "cars.fsm")
    shutil.copy(SPECS / "light_order.fsm", tmp_path / "nested" / "deeper" / "lo.fsm")
    (tmp_path / "notes.txt").write_text("not a spec")
    code, data = fsmcheck_json("check", ".", cwd=tmp_path)
    assert code == 0
    assert sorted({r["file"] for r in data["results"]}) == [
        "nested/cars.fsm", "nested/deeper/lo.fsm", "traffic_light.fsm"]
    # a directory plus a file in it: each file once
    code, data = fsmcheck_json("check", "nested", "nested/cars.fsm", cwd=tmp_path)
    assert code == 0 and data["summary"]["holds"] == 4
    # a good and a failing file: fails (1); with a bad file too: error (2) wins
    assert fsmcheck("check", str(tmp_path), str(DATA / "broken_light.fsm")).returncode == 1
    proc = fsmcheck("check", str(tmp_path), str(BAD / "unknown_state.fsm"))
    assert proc.returncode == 2
    assert "traffic_light.fsm:16: TrafficLight: check deterministic ... holds" in proc.stdout


def test_directory_without_specs_and_missing_path(tmp_path: Path) -> None:
    proc = fsmcheck("check", str(tmp_path), "missing.fsm", cwd=tmp_path)
    assert proc.returncode == 2
    assert proc.stderr == (f"{tmp_path}: error: no .fsm files in this directory\n"
                           "missing.fsm: error: no such file or directory\n")


@pytest.mark.parametrize("name", sorted(p.name for p in BAD.glob("*.fsm")))
def test_bad_file(name: str) -> None:
    """Exit 2, the golden diagnostic (file:line:col, caret), never a traceback."""
    proc = fsmcheck("check", name, cwd=BAD)
    assert proc.returncode == 2
    assert HEAD.match(proc.stderr)
    assert proc.stderr == (BAD / name).with_suffix(".expected").read_text(encoding="utf-8")


def test_bad_file_with_json_keeps_stdout_json(tmp_path: Path) -> None:
    code, data = fsmcheck_json("check", str(BAD / "two_else.fsm"), *SEED_SPECS)
    assert code == 2
    assert data["summary"] == {"holds": 11, "fails": 0, "unknown": 0}


def test_help_and_version() -> None:
    assert fsmcheck("--version").stdout.startswith("fsmcheck ")
    proc = fsmcheck("check", "--help")
    assert proc.returncode == 0 and "--format" in proc.stdout
    proc = fsmcheck("check")
    assert proc.returncode == 2 and "the following arguments are required: PATH" in proc.stderr


def test_a_system_counterexample_is_printed_without_flattening_the_system(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch,
        capsys: pytest.CaptureFixture[str]) -> None:
    """The trace table of a system's counterexample needs only its signals and its
    members' variables: flattening 100 free toggles (2^100 product states) to print
    them never ended."""
    import fsmcheck.lang.lower_system as lower_system
    from fsmcheck.cli.main import main

    def refuse(system: object) -> None:
        raise AssertionError("the system was flattened")

    monkeypatch.setattr(lower_system, "flatten", refuse)
    members = ", ".join(f"t{k} = T(x -> x{k}, y -> y{k})" for k in range(100))
    spec = tmp_path / "toggles.fsm"
    spec.write_text("machine T {\n  input x\n  output y\n  var n : 0..1 = 0\n  initial a\n"
                    "  a -> b when x / y do n := 1\n  a -> a else\n  b -> b\n}\n"
                    f"system S {{\n  compose {members}\n  check never y7\n}}\n")
    assert main(["check", str(spec), "--engine", "bdd"]) == 1
    out = capsys.readouterr().out
    assert "check never y7 ... FAILS" in out
    assert "t7.n=0" in out and "final: (" in out  # the members' variables, by their names
