"""Exports: KISS2 round trips, SPIN-accepted Promela, NuSMV, SCXML, Mermaid, DOT."""

from __future__ import annotations

import re
import shutil
import subprocess
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest

from fsmcheck.errors import FsmUsageError
from fsmcheck.export import FORMATS, export_machine
from fsmcheck.export.cubes import complement, to_cubes
from fsmcheck.export.dot import to_dot
from fsmcheck.export.kiss2 import to_kiss2
from fsmcheck.export.mermaid import to_mermaid
from fsmcheck.export.promela import to_promela
from fsmcheck.export.scxml import NAMESPACE, to_scxml
from fsmcheck.export.smv import to_smv
from fsmcheck.importers.kiss2 import load_kiss2, parse_kiss2
from fsmcheck.lang.loader import load_file
from fsmcheck.model import expr as E
from fsmcheck.model.machine import Machine

from ..importers.corpus import KISS2_FILES, needs_corpus
from .machines import COUNTER, ROOT, STUTTERING, spec_machines, symbols, update_relation

TRAFFIC = load_file(ROOT / "specs" / "traffic_light.fsm").machine("TrafficLight")
CARS = load_file(ROOT / "specs" / "cars.fsm").machine("Cars")
ALL = [*spec_machines(), COUNTER, STUTTERING]


def _round_trip(m: Machine) -> Machine:
    return parse_kiss2(to_kiss2(m), f"{m.name}.kiss2", name=m.name)


# -- cubes ---------------------------------------------------------------------------------

def test_cubes_cover_exactly_the_guard() -> None:
    order = ["a", "b", "c"]
    g = E.Or((E.And((E.Signal("a"), E.Not(E.Signal("b")))), E.Not(E.Signal("c"))))
    for g2 in (g, E.Not(g), E.TRUE, E.FALSE):
        cubes = to_cubes(g2, order)
        for x in symbols(Machine.build("M", inputs=order, outputs=[], initial=["s"],
                                       transitions=[])):
            covered = any(all((k in x) == v for k, v in c.items()) for c in cubes)
            assert covered == E.holds(g2, x)
    assert complement([{}], order) == []


def test_cubes_refuse_variables() -> None:
    with pytest.raises(FsmUsageError, match="reads variables"):
        to_cubes(E.Compare("<", E.Var("n"), E.IntLit(3)), [])


# -- KISS2 ---------------------------------------------------------------------------------

@pytest.mark.parametrize("m", [m for m in ALL if len(m.initial) == 1 and not m.variables],
                         ids=lambda m: m.name)
def test_kiss2_round_trip_keeps_the_update_relation(m: Machine) -> None:
    back = _round_trip(m)
    assert back.states == m.states and back.initial == m.initial
    assert back.inputs == m.inputs and back.outputs == m.outputs
    syms = symbols(m)
    assert update_relation(back, syms) == update_relation(m, syms)


@needs_corpus
@pytest.mark.parametrize("path", KISS2_FILES, ids=lambda p: p.stem)
def test_kiss2_round_trip_on_the_corpus(path: Path) -> None:
    m = load_kiss2(path)
    back = _round_trip(m)
    assert back.states == m.states and back.initial == m.initial
    syms = symbols(m, limit=64)
    assert update_relation(back, syms) == update_relation(m, syms)


def test_kiss2_refuses_what_it_cannot_hold() -> None:
    with pytest.raises(FsmUsageError, match="2 initial states"):
        to_kiss2(CARS)
    with pytest.raises(FsmUsageError, match="variables"):
        to_kiss2(COUNTER)


# -- Promela -------------------------------------------------------------------------------

@pytest.mark.skipif(shutil.which("spin") is None, reason="spin is not installed "
                    "(apt-get install spin; .ci/run installs it)")
@pytest.mark.parametrize("m", [*ALL, CARS], ids=lambda m: m.name)
def test_spin_accepts_the_promela(m: Machine, tmp_path: Path) -> None:
    (tmp_path / "model.pml").write_text(to_promela(m))
    r = subprocess.run(["spin", "-a", "model.pml"], cwd=tmp_path, capture_output=True,
                       text=True, timeout=60)
    assert r.returncode == 0 and "error" not in r.stdout.lower(), r.stdout + r.stderr
    assert (tmp_path / "pan.c").exists()


def test_promela_shape() -> None:
    text = to_promela(TRAFFIC)
    assert "active proctype TrafficLight()" in text
    assert "if :: timeR = true :: timeR = false fi;" in text
    assert text.count(":: state == S_") == len(TRAFFIC.transitions)
    counter = to_promela(COUNTER)
    assert "assert(0 <= n && n <= 3)" in counter and "tmp_n = (n + 1)" in counter
    assert "if :: state = S_noCar :: state = S_car fi;" in to_promela(CARS)


# -- NuSMV ---------------------------------------------------------------------------------

_SMV_WORDS = {"MODULE", "main", "IVAR", "VAR", "INIT", "TRANS", "boolean", "next", "in",
              "TRUE", "FALSE", "state", "count"}


@pytest.mark.parametrize("m", [*ALL, CARS], ids=lambda m: m.name)
def test_smv_declares_every_name_it_uses(m: Machine) -> None:
    text = to_smv(m)
    lines = text.splitlines()
    assert lines[1] == "MODULE main"
    body = "\n".join(ln for ln in lines if not ln.startswith("--"))
    declared = set(re.findall(r"^\s+(\w+) :", body, re.M))
    constants = {c for enum in re.findall(r"\{([^}]*)\}", body) for c in re.split(r",\s*", enum)}
    used = set(re.findall(r"[A-Za-z_]\w*", body))
    assert used <= declared | constants | _SMV_WORDS
    assert body.count("(") == body.count(")")
    assert "state : {" in body and "TRANS" in body
    assert declared.isdisjoint(constants)  # NuSMV rejects a constant named like a variable


def test_smv_inputs_are_ivars_and_variables_update() -> None:
    text = to_smv(COUNTER)
    assert "IVAR\n    tick : boolean;\n    reset : boolean;" in text
    assert "n : 0..3;" in text and "next(n) = (n + 1)" in text
    assert "state in {run} & !full & n = 0 & seen = FALSE" in text


# -- SCXML ---------------------------------------------------------------------------------

@pytest.mark.parametrize("m", [m for m in ALL if len(m.initial) == 1], ids=lambda m: m.name)
def test_scxml_is_valid_xml_in_the_w3c_namespace(m: Machine) -> None:
    root = ET.fromstring(to_scxml(m).encode())
    ns = {"s": NAMESPACE}
    assert root.tag == f"{{{NAMESPACE}}}scxml" and root.get("version") == "1.0"
    assert root.get("initial") == m.initial[0]
    states = root.findall("s:state", ns)
    assert [s.get("id") for s in states] == list(m.states)
    ids = {s.get("id") for s in states}
    trans = root.findall("s:state/s:transition", ns)
    assert all(t.get("target") in ids for t in trans if t.get("target") is not None)
    assert len([t for t in trans if t.get("target")]) == len(m.transitions)


def test_scxml_refuses_several_initial_states() -> None:
    with pytest.raises(FsmUsageError, match="2 initial states"):
        to_scxml(CARS)


# -- Mermaid and DOT -------------------------------------------------------------------------

def test_mermaid_state_diagram() -> None:
    text = to_mermaid(TRAFFIC)
    assert "stateDiagram-v2" in text.splitlines()
    assert "    [*] --> red" in text
    assert "    red --> green : timeR ∧ isCar / sigG" in text
    assert "    red --> red : else / sigR" in text
    m = Machine.build("E", inputs=[], outputs=[], initial=["end"],
                      transitions=[("end", "end", None, [])])
    assert 'state "end" as end_' in to_mermaid(m)  # 'end' is a Mermaid word


@pytest.mark.skipif(shutil.which("dot") is None, reason="Graphviz 'dot' is not installed")
@pytest.mark.parametrize("m", [*ALL, CARS], ids=lambda m: m.name)
def test_dot_is_accepted_by_graphviz(m: Machine) -> None:
    r = subprocess.run(["dot", "-Tcanon"], input=to_dot(m), capture_output=True, text=True,
                       timeout=60)
    assert r.returncode == 0, r.stderr


# -- the command ----------------------------------------------------------------------------

@pytest.mark.parametrize("fmt", FORMATS)
def test_cli_export(fmt: str) -> None:
    r = subprocess.run([sys.executable, "-m", "fsmcheck", "export", "--format", fmt,
                        str(ROOT / "specs" / "traffic_light.fsm"), "TrafficLight"],
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    if fmt != "dot":  # `dot` may come from the shared renderer, with its own layout
        assert r.stdout == export_machine(TRAFFIC, fmt)
    assert "TrafficLight" in r.stdout or (fmt == "kiss2" and ".r red" in r.stdout)


def test_cli_export_errors_are_one_line() -> None:
    r = subprocess.run([sys.executable, "-m", "fsmcheck", "export", "--format", "scxml",
                        str(ROOT / "specs" / "cars.fsm"), "Cars"], capture_output=True,
                       text=True)
    assert r.returncode == 2 and r.stderr.startswith("error: cannot write Cars as SCXML")
    r = subprocess.run([sys.executable, "-m", "fsmcheck", "export", "--format", "kiss2",
                        str(ROOT / "specs" / "cars.fsm"), "Car"], capture_output=True,
                       text=True)
    assert r.returncode == 2 and "did you mean 'Cars'?" in r.stderr
