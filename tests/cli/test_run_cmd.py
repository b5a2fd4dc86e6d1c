"""``fsmcheck run`` end to end, through the console script (cli.md)."""

from __future__ import annotations

import pytest

from fsmcheck.analyses.simulate import is_trace
from fsmcheck.lang.loader import load_file
from fsmcheck.model.trace import Trace

from ..conftest import DATA, SPECS
from ..lang.golden import BAD
from .console import fsmcheck, fsmcheck_json

TL = "specs/traffic_light.fsm"
EXAMPLE = "timeR; timeR isCar; absent; timeG; timeY; absent"

# Example 1.10 in the cli.md trace shape.
EXAMPLE_1_10 = {
    "steps": [
        {"state": "red", "input": ["timeR"], "output": ["sigR"], "vars": {}},
        {"state": "red", "input": ["isCar", "timeR"], "output": ["sigG"], "vars": {}},
        {"state": "green", "input": [], "output": ["sigG"], "vars": {}},
        {"state": "green", "input": ["timeG"], "output": ["sigY"], "vars": {}},
        {"state": "yellow", "input": ["timeY"], "output": ["sigR"], "vars": {}},
        {"state": "red", "input": [], "output": ["sigR"], "vars": {}},
    ],
    "final": "red",
    "loop_start": None,
}


def replay(file: str, machine: str, data: dict[str, object]) -> Trace:
    """The JSON trace, checked to be a trace of the machine (every trace is replayed)."""
    m = load_file(SPECS.parent / file).machine(machine)
    t = Trace.from_json(data)
    assert is_trace(m, t) is None
    return t


def test_example_1_10_as_json() -> None:
    code, data = fsmcheck_json("run", TL, "TrafficLight", "--inputs", EXAMPLE)
    assert code == 0
    assert data == EXAMPLE_1_10
    replay(TL, "TrafficLight", data)


def test_example_1_10_as_text() -> None:
    proc = fsmcheck("run", TL, "TrafficLight", "--inputs", EXAMPLE)
    assert proc.returncode == 0 and proc.stderr == ""
    assert proc.stdout == (
        "step  state   input           output\n"
        "0     red     {timeR}         {sigR}\n"
        "1     red     {timeR, isCar}  {sigG}\n"
        "2     green   absent          {sigG}\n"
        "3     green   {timeG}         {sigY}\n"
        "4     yellow  {timeY}         {sigR}\n"
        "5     red     absent          {sigR}\n"
        "final: red\n")


def test_example_1_10_as_csv() -> None:
    proc = fsmcheck("run", TL, "TrafficLight", "--inputs", EXAMPLE, "--format", "csv")
    assert proc.returncode == 0
    assert proc.stdout.splitlines() == [
        "step,state,timeR,timeG,timeY,isCar,sigR,sigG,sigY",
        "0,red,1,0,0,0,1,0,0",
        "1,red,1,0,0,1,0,1,0",
        "2,green,0,0,0,0,0,1,0",
        "3,green,0,1,0,0,0,0,1",
        "4,yellow,0,0,1,0,1,0,0",
        "5,red,0,0,0,0,1,0,0",
    ]


@pytest.mark.parametrize("name", ["example_1_10.txt", "example_1_10.csv"])
def test_inputs_file(name: str) -> None:
    code, data = fsmcheck_json("run", TL, "TrafficLight", "--inputs-file",
                               str(DATA / name))
    assert code == 0
    assert data == EXAMPLE_1_10


def test_all_traces_of_light_order() -> None:
    code, data = fsmcheck_json("run", "specs/light_order.fsm", "LightOrder", "--all",
                               "--inputs", EXAMPLE)
    assert code == 0
    assert set(data) == {"traces", "truncated"} and data["truncated"] is False
    assert len(data["traces"]) == 64  # Example 1.11
    outputs = set()
    for t in data["traces"]:
        trace = replay("specs/light_order.fsm", "LightOrder", t)
        outputs.add(tuple(tuple(sorted(s)) for s in trace.outputs))
    r, g, y = ("sigR",), ("sigG",), ("sigY",)
    assert (r, g, g, y, r, r) in outputs
    assert (r, r, r, g, g, g) in outputs


def test_all_traces_of_cars_and_max_traces() -> None:
    code, data = fsmcheck_json("run", "specs/cars.fsm", "Cars", "--all", "--inputs",
                               "absent; absent")
    assert code == 0 and len(data["traces"]) == 8  # 2 initial states x 2 x 2
    assert {t["steps"][0]["state"] for t in data["traces"]} == {"noCar", "car"}
    code, data = fsmcheck_json("run", "specs/cars.fsm", "Cars", "--all", "--max-traces", "3",
                               "--inputs", "absent; absent")
    assert code == 0 and len(data["traces"]) == 3 and data["truncated"] is True
    proc = fsmcheck("run", "specs/cars.fsm", "Cars", "--all", "--max-traces", "3", "--inputs",
                    "absent; absent")
    assert proc.stdout.startswith("trace 1 of 3+:\n")
    assert proc.stdout.endswith("(more traces exist; raise --max-traces above 3 to see them)\n")


@pytest.mark.parametrize(("file", "machine"), [("specs/cars.fsm", "Cars"),
                                               ("specs/light_order.fsm", "LightOrder")])
def test_seed_is_reproducible(file: str, machine: str) -> None:
    inputs = "absent; absent; absent; absent" if machine == "Cars" else EXAMPLE
    runs = [fsmcheck_json("run", file, machine, "--seed", str(seed), "--inputs", inputs)
            for seed in (7, 7, 8, 9, 10, 11)]
    assert all(code == 0 for code, _ in runs)
    assert runs[0][1] == runs[1][1]
    # Different seeds draw different choices (some of these do, with certainty here).
    assert len({str(data) for _, data in runs}) > 1
    _, every = fsmcheck_json("run", file, machine, "--all", "--inputs", inputs)
    for _, data in runs:
        replay(file, machine, data)
        assert data in every["traces"]


@pytest.mark.parametrize(("file", "machine", "message"), [
    ("specs/cars.fsm", "Cars", "error: Cars is not deterministic: it has 2 initial states "
                               "(noCar, car)"),
    ("specs/light_order.fsm", "LightOrder",
     "error: LightOrder is not deterministic: at step 0, update(red, {timeR}) has 2 "
     "possible updates (lines 10 and 11)"),
])
def test_non_deterministic_machine_needs_all_or_seed(file: str, machine: str,
                                                     message: str) -> None:
    proc = fsmcheck("run", file, machine, "--inputs", "timeR" if machine != "Cars" else "")
    assert proc.returncode == 2 and proc.stdout == ""
    first, hint = proc.stderr.splitlines()
    assert first == message
    assert hint.startswith("hint: it has ") and "use --all to list them, or --seed N" in hint


def test_unknown_machine() -> None:
    proc = fsmcheck("run", TL, "TraficLight", "--inputs", "timeR")
    assert proc.returncode == 2
    assert proc.stderr == ("error: no machine 'TraficLight' in specs/traffic_light.fsm\n"
                           "hint: did you mean 'TrafficLight'?\n")


@pytest.mark.parametrize(("inputs", "stderr"), [
    ("timeR; tmeG", "error: reaction 1: 'tmeG' is not an input of TrafficLight\n"
                    "hint: did you mean 'timeG'?\n"),
    ("sigG", "error: reaction 0: 'sigG' is not an input of TrafficLight\n"
             "hint: 'sigG' is an output of TrafficLight, not an input\n"),
    ("absent timeR", "error: --inputs: reaction 0: 'absent' cannot be combined with present "
                     "signals\n"),
    ("time-R", "error: --inputs: reaction 0: 'time-R' is not a signal name\n"),
])
def test_bad_inputs(inputs: str, stderr: str) -> None:
    proc = fsmcheck("run", TL, "TrafficLight", "--inputs", inputs)
    assert proc.returncode == 2
    assert proc.stderr == stderr


def test_blocked_run_exits_1_and_says_where() -> None:
    broken = str(DATA / "broken_light.fsm")
    proc = fsmcheck("run", broken, "BrokenLight", "--inputs", "absent; absent; timeR")
    assert proc.returncode == 1
    assert proc.stdout.splitlines()[-1] == (
        "blocked at step 2: in red on {timeR}: no transition of BrokenLight is enabled in "
        "state red on input {timeR}: the machine is not receptive there")
    code, data = fsmcheck_json("run", broken, "BrokenLight", "--inputs", "timeR")
    assert code == 1
    assert data["steps"] == [] and data["final"] == "red"
    assert data["blocked"] == {"step": 0, "state": "red", "input": ["timeR"],
                               "reason": "no transition of BrokenLight is enabled in state "
                                         "red on input {timeR}: the machine is not "
                                         "receptive there"}


@pytest.mark.parametrize("name", ["unknown_state.fsm", "unterminated_block.fsm",
                                  "binary_junk.fsm", "import_cycle_a.fsm"])
def test_bad_file(name: str) -> None:
    proc = fsmcheck("run", name, "M", "--inputs", "absent", cwd=BAD)
    assert proc.returncode == 2 and proc.stdout == ""
    assert proc.stderr == (BAD / name).with_suffix(".expected").read_text(encoding="utf-8")


@pytest.mark.parametrize(("args", "message"), [
    (["run", TL, "TrafficLight"], "one of the arguments --inputs --inputs-file is required"),
    (["run", TL, "TrafficLight", "--inputs", "a", "--inputs-file", "f"], "not allowed with"),
    (["run", TL, "TrafficLight", "--inputs", "a", "--all", "--seed", "1"], "not allowed with"),
    (["run", TL, "TrafficLight", "--inputs", "timeR", "--max-traces", "0"],
     "--max-traces must be at least 1, got 0"),
    (["run", TL, "TrafficLight", "--inputs-file", "/nonexistent/in.txt"],
     "cannot read inputs file"),
    (["run", TL, "TrafficLight", "--inputs", "timeR", "--format", "xml"],
     "--format: 'xml' is not one of text, json, csv, vcd"),
    ([], "the following arguments are required: COMMAND"),
])
def test_usage_errors_exit_2(args: list[str], message: str) -> None:
    proc = fsmcheck(*args)
    assert proc.returncode == 2
    assert message in proc.stderr
