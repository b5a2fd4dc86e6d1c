"""``fsmcheck testgen`` end to end: JSON traces, logs that conform reads, a pytest file."""

from __future__ import annotations

import importlib.util
import json
from pathlib import Path

import pytest

from fsmcheck.analyses.conformance import check_conformance, read_log
from fsmcheck.analyses.simulate import is_trace
from fsmcheck.cli.main import main
from fsmcheck.lang.loader import load_file
from fsmcheck.model.trace import Trace

from ..conftest import ROOT
from .console import fsmcheck_json

TL = "specs/traffic_light.fsm"


def test_json_tests_are_traces_of_the_spec_and_cover_every_symbol() -> None:
    code, data = fsmcheck_json("testgen", TL, "TrafficLight", "--method", "wp")
    assert code == 0
    tl = load_file(ROOT / TL).machine("TrafficLight")
    traces = [Trace.from_json(t) for t in data["tests"]]
    assert all(is_trace(tl, t) is None for t in traces)
    assert data["size"] == {"tests": len(traces), "length": sum(len(t.steps) for t in traces)}
    assert data["size"]["tests"] <= data["bound"]["tests"]
    # A transition cover: every (state, input symbol) of the spec is exercised.
    seen = {(s.state, s.input) for t in traces for s in t.steps}
    assert len(seen) == 3 * 16


def test_logs_conform_and_match_the_json(tmp_path: Path,
                                        capsys: pytest.CaptureFixture[str]) -> None:
    _code, data = fsmcheck_json("testgen", "specs/pedestrian_light.fsm", "PedestrianLight")
    expected = [[(frozenset(s["input"]), frozenset(s["output"])) for s in t["steps"]]
                for t in data["tests"]]
    for fmt in ("csv", "jsonl"):
        out = tmp_path / fmt
        code, stdout, _err = fsmcheck(capsys, "testgen", "specs/pedestrian_light.fsm",
                                      "PedestrianLight", "--format", fmt, "-o", str(out))
        assert code == 0
        assert f"wrote {len(expected)} logs" in stdout
        files = sorted(out.iterdir())
        ped = load_file(ROOT / "specs/pedestrian_light.fsm").machine("PedestrianLight")
        logs = [[(x, y) for x, y, _line in read_log(ped, str(f))] for f in files]
        assert logs == expected
        assert all(check_conformance(ped, log).holds for log in logs)


def fsmcheck(capsys: pytest.CaptureFixture[str], *args: str) -> tuple[int, str, str]:
    """``fsmcheck ARGS`` in this process (the console script is tested above)."""
    code = main(list(args))
    out = capsys.readouterr()
    return code, out.out, out.err


def _run_generated(path: Path) -> str | None:
    """The generated test function's failure message, or None when it passes."""
    spec = importlib.util.spec_from_file_location(path.stem, path)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    tests = [getattr(module, n) for n in dir(module) if n.startswith("test_")]
    assert len(tests) == 1
    try:
        tests[0]()
    except AssertionError as err:
        return str(err)
    return None


def test_the_pytest_file_passes_the_correct_controller_and_fails_the_hasty_one(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    for target, passes in (("TrafficLightController", True), ("HastyController", False)):
        out = tmp_path / f"test_{target.lower()}.py"
        code, _out, _err = fsmcheck(capsys, "testgen", TL, "TrafficLight", "--method", "hsi",
                                    "--extra-states", "1", "-o", str(out), "--target",
                                    f"examples.traffic_light_impl:{target}")
        assert code == 0
        failure = _run_generated(out)
        assert (failure is None) == passes, failure
        if failure is not None:
            # HastyController skips yellow on timeG with a car: the first such test.
            assert "the specification outputs ['sigY']" in failure
            assert "HastyController gave ['sigR']" in failure


def test_bad_requests_are_usage_errors(tmp_path: Path,
                                      capsys: pytest.CaptureFixture[str]) -> None:
    code, _out, err = fsmcheck(capsys, "testgen", "specs/light_order.fsm", "LightOrder")
    assert code == 2
    assert "LightOrder is not deterministic: update(red, absent) has 2 reactions" in err
    code, _out, err = fsmcheck(capsys, "testgen", TL, "TrafficLight", "-o",
                               str(tmp_path / "t.py"))
    assert code == 2 and "needs --target pkg.module:make" in err
    code, _out, err = fsmcheck(capsys, "testgen", TL, "TrafficLight", "-o",
                               str(tmp_path / "t.py"), "--target", "not a target")
    assert code == 2 and "--target must look like pkg.module:make" in err
    code, _out, err = fsmcheck(capsys, "testgen", TL, "TrafficLight", "--format", "csv")
    assert code == 2 and "give -o DIR" in err
    code, out, _err = fsmcheck(capsys, "testgen", TL, "TrafficLight", "--format", "json")
    assert json.loads(out)["machine"] == "TrafficLight"
