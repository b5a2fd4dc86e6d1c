"""Notation (issue 18 item 6): inputs as fsmcheck prints them, compose lines that go on,
the 'only changes' trace display, refines across files."""

from __future__ import annotations

from pathlib import Path

import pytest

from fsmcheck.cli.inputs import parse_inputs
from fsmcheck.cli.main import main
from fsmcheck.errors import FsmUsageError
from fsmcheck.lang.loader import load_text

from ..conftest import ROOT


@pytest.mark.parametrize(("text", "expected"), [
    ("{timeR, isCar}; {}; absent; timeG", [{"timeR", "isCar"}, set(), set(), {"timeG"}]),
    ("{timeR isCar};{timeG}", [{"timeR", "isCar"}, {"timeG"}]),
    ('{ x="a b" }', [{"x=a b"}]),
])
def test_inputs_in_braces(text: str, expected: list[set[str]]) -> None:
    assert [set(x) for x in parse_inputs(text)] == expected


@pytest.mark.parametrize(("text", "message"), [
    ("{timeR", "--inputs: a '{' is not closed"),
    ("{timeR; timeG}", "--inputs: a '{' is not closed before ';'"),
    ("{timeR} isCar", "--inputs: unexpected 'isCar' at column 9"),
    ("timeR}", "--inputs: unexpected '}' at column 6"),
    ("timeR {isCar}", "--inputs: unexpected '{' at column 7"),
])
def test_inputs_with_stray_braces(text: str, message: str) -> None:
    with pytest.raises(FsmUsageError) as err:
        parse_inputs(text)
    assert err.value.diagnostics[0].message == message


LIGHT = """machine Light {
    input  isCar
    output sig
    initial red
    red -> red when isCar / sig
    red -> red else
}
"""


def test_a_compose_line_goes_on_after_a_comma_and_in_parentheses() -> None:
    long = LIGHT + """system Two {
    compose north = Light(isCar -> carN,
                          sig -> sigN),   # a comment is allowed at a line's end
            south = Light(
                isCar -> carS, sig -> sigS
            )
}
"""
    one_line = LIGHT + """system Two {
    compose north = Light(isCar -> carN, sig -> sigN), south = Light(isCar -> carS, sig -> sigS)
}
"""
    a, b = load_text(long).systems["Two"], load_text(one_line).systems["Two"]
    assert (a.inputs, a.outputs, a.members) == (b.inputs, b.outputs, b.members)
    assert a.inputs == ("carN", "carS")


def test_only_changes(capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch
                      ) -> None:
    monkeypatch.chdir(ROOT)
    argv = ["run", "specs/intersection.fsm", "--inputs", "absent; absent; absent; absent; absent"]
    assert main([*argv, "--changes"]) == 0
    assert capsys.readouterr().out == """\
state = (Environment, TrafficLight, PedestrianLight, CycleMonitor)
step  state                         input   output                      vars
0     (run, red, pedRed, waiting)   absent  {sigR, pedG}                Environment.count=0
1     (·, ·, pedGreen, ·)           absent  {timeR, sigR, pedG}         Environment.count=1
2     ·                             absent  {isCar, sigR, pedG}         Environment.count=2
3     ·                             absent  {timeR, isCar, sigG, pedR}  Environment.count=3
4     (·, green, pedRed, sawGreen)  absent  {isCar, sigG, pedR}         Environment.count=4
final: (run, green, pedRed, sawGreen) with Environment.count=5
"""
    assert main(argv) == 0
    assert "2     (run, red, pedGreen, waiting)" in capsys.readouterr().out


def test_refines_across_files_says_import(capsys: pytest.CaptureFixture[str],
                                          monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.chdir(ROOT)
    assert main(["refines", "specs/traffic_light.fsm", "TrafficLight",
                 "specs/light_order.fsm"]) == 2
    assert capsys.readouterr().err == (
        "error: no machine 'specs/light_order.fsm' in specs/traffic_light.fsm or the files it "
        "imports\nhint: SPEC is a machine of specs/traffic_light.fsm or of a file it imports: "
        "to refine a machine of another file, add 'import \"light_order.fsm\"' at the top of "
        "specs/traffic_light.fsm\n")


def test_run_takes_the_printed_notation(capsys: pytest.CaptureFixture[str],
                                        monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.chdir(ROOT)
    spec = Path("specs/traffic_light.fsm")
    assert main(["run", str(spec), "--inputs", "{timeR, isCar}; {timeG}"]) == 0
    braces = capsys.readouterr().out
    assert main(["run", str(spec), "--inputs", "timeR isCar; timeG"]) == 0
    assert braces == capsys.readouterr().out
