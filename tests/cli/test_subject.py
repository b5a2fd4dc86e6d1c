"""Every command takes its machine from a file that defines one (issue 18 item 2), and
the command line loads only what the chosen command needs (item 3)."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from fsmcheck.cli.main import COMMANDS, main

from ..conftest import ROOT

SPECS = ROOT / "specs"


@pytest.fixture
def specs(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Path:
    for f in SPECS.glob("*.fsm"):
        shutil.copy(f, tmp_path / f.name)
    monkeypatch.chdir(tmp_path)
    return tmp_path


def run(capsys: pytest.CaptureFixture[str], *argv: str) -> tuple[int, str, str]:
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


# Each command with the arguments it needs besides FILE and the machine's name.
IMPLIED = [
    ("run", "traffic_light.fsm", "TrafficLight", ["--inputs", "timeR isCar; timeG"]),
    ("tree", "cars.fsm", "Cars", ["--inputs", "absent; absent"]),
    ("wave", "traffic_light.fsm", "TrafficLight", ["--inputs", "timeR isCar; timeG"]),
    ("render", "traffic_light.fsm", "TrafficLight", []),
    ("info", "traffic_light.fsm", "TrafficLight", []),
    ("export", "traffic_light.fsm", "TrafficLight", ["--format", "mermaid"]),
    ("minimise", "cars.fsm", "Cars", []),
    ("compose", "intersection.fsm", "Intersection", []),  # the file's only system
    ("info", "intersection.fsm", "Intersection", []),
]


@pytest.mark.parametrize(("command", "file", "name", "more"), IMPLIED,
                         ids=[f"{c} {f}" for c, f, _n, _m in IMPLIED])
def test_the_machine_name_is_optional(specs: Path, capsys: pytest.CaptureFixture[str],
                                      command: str, file: str, name: str,
                                      more: list[str]) -> None:
    named = run(capsys, command, file, name, *more)
    implied = run(capsys, command, file, *more)
    assert named[0] == 0, named[2]
    if command == "info":  # the engine's time differs from run to run
        assert implied[1].split("engine:")[0] == named[1].split("engine:")[0]
    else:
        assert implied == named


def test_the_log_conforms_without_naming_the_spec(specs: Path,
                                                   capsys: pytest.CaptureFixture[str]) -> None:
    (specs / "log.csv").write_text("timeR,timeG,timeY,isCar,sigR,sigG,sigY\n"
                                   "1,0,0,1,0,1,0\n0,1,0,0,0,0,1\n")
    code, out, _err = run(capsys, "conform", "traffic_light.fsm", "log.csv")
    assert code == 0
    assert out.startswith("log.csv: conforms to TrafficLight ... holds")


@pytest.mark.parametrize("command", ["run", "render", "minimise", "export", "info"])
def test_several_machines_are_listed(specs: Path, capsys: pytest.CaptureFixture[str],
                                     command: str) -> None:
    more = {"run": ["--inputs", "timeR"], "export": ["--format", "dot"]}.get(command, [])
    code, out, err = run(capsys, command, "refinement.fsm", *more)
    assert (code, out) == (2, "")
    assert err.startswith("error: refinement.fsm defines TrafficLightSpelledOut, "
                          "LightOrderAgain, SkippedYellow, WrongOutput: name the one to ")
    assert f"hint: for example 'fsmcheck {command} refinement.fsm WrongOutput'" in err


def test_compose_needs_a_system(specs: Path, capsys: pytest.CaptureFixture[str]) -> None:
    code, _out, err = run(capsys, "compose", "traffic_light.fsm")
    assert code == 2
    assert err == "error: traffic_light.fsm defines no system to flatten\n"


def test_explore_writes_name_html(specs: Path, capsys: pytest.CaptureFixture[str]) -> None:
    code, out, err = run(capsys, "explore", "intersection.fsm")
    assert code == 0 and out == ""
    assert err == "wrote Intersection.html (Intersection, 0 traces)\n"
    page = (specs / "Intersection.html").read_text(encoding="utf-8")
    assert page.startswith("<!DOCTYPE html>") and "TrafficLight" in page
    code, out, _err = run(capsys, "explore", "traffic_light.fsm", "-o", "-")
    assert code == 0 and out.startswith("<!DOCTYPE html>")
    assert not (specs / "TrafficLight.html").exists()


PROBE = """
import sys
from fsmcheck.cli.main import main
for argv in (["--version"], ["--help"]):
    try:
        main(argv)
    except SystemExit:
        pass
heavy = sorted(m for m in ("lark", "numpy", "scipy", "z3", "networkx", "fsmcheck.lang.loader",
                           "fsmcheck.cli.render_cmd") if m in sys.modules)
print(" ".join(heavy), file=sys.stderr)
"""


def test_version_and_help_load_no_library() -> None:
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    proc = subprocess.run([sys.executable, "-c", PROBE], cwd=ROOT, capture_output=True,
                          text=True, timeout=60, env=env)
    assert proc.returncode == 0, proc.stderr
    assert proc.stderr.split() == [], proc.stderr


def test_help_lists_every_command(capsys: pytest.CaptureFixture[str]) -> None:
    with pytest.raises(SystemExit):
        main(["--help"])
    out = capsys.readouterr().out
    for name, (_module, help_text) in COMMANDS.items():
        assert f"    {name} " in out and help_text.split()[0] in out


@pytest.mark.parametrize("command", list(COMMANDS))
def test_every_positional_argument_has_help(command: str) -> None:
    import argparse

    from fsmcheck.cli.main import build_parser

    parser = build_parser(command)
    sub = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    for action in sub.choices[command]._actions:
        if not action.option_strings:
            assert action.help, f"{command} {action.metavar or action.dest} has no help"
