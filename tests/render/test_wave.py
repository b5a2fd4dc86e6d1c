"""Timing diagrams: rows from traces, SVG, VCD read back with pyvcd, WaveDrom, the CLI."""

from __future__ import annotations

import io
import json
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest
from vcd.reader import TokenKind, tokenize

from fsmcheck.analyses.simulate import is_trace, run
from fsmcheck.cli.inputs import parse_inputs
from fsmcheck.errors import FsmUsageError
from fsmcheck.lang.loader import load_file, load_text
from fsmcheck.model.machine import Machine
from fsmcheck.render.wave import to_svg, to_wavedrom, wave_of_trace, write_vcd

from .conftest import EXAMPLE_1_10, SPECS, assert_clean_error, fsmcheck

SVG = "{http://www.w3.org/2000/svg}"


def traffic_light() -> Machine:
    return load_file(SPECS / "traffic_light.fsm").machine("TrafficLight")


def example_1_10_wave():  # type: ignore[no-untyped-def]
    m = traffic_light()
    return wave_of_trace(m, run(m, parse_inputs(EXAMPLE_1_10)))


def read_vcd(text: str) -> tuple[dict[str, tuple[str, int | None]], dict[str, list[object]]]:
    """The variables (name -> (type, size)) and each one's value at times 0..end."""
    names: dict[str, str] = {}
    types: dict[str, tuple[str, int | None]] = {}
    changes: dict[str, dict[int, object]] = {}
    time = 0
    end = 0
    scopes: list[str] = []
    for tok in tokenize(io.BytesIO(text.encode())):
        if tok.kind is TokenKind.SCOPE:
            scopes.append(tok.scope.ident)
        elif tok.kind is TokenKind.UPSCOPE:
            scopes.pop()
        elif tok.kind is TokenKind.VAR:
            # Named below the top scope (the machine): "sigR", or "A.state" in a system.
            ref = ".".join([*scopes[1:], tok.var.reference])
            names[tok.var.id_code] = ref
            types[ref] = (tok.var.type_.value, tok.var.size)
            changes[ref] = {}
        elif tok.kind is TokenKind.CHANGE_TIME:
            time = end = tok.time_change
        elif tok.kind is TokenKind.CHANGE_SCALAR:
            v = tok.scalar_change.value
            changes[names[tok.scalar_change.id_code]][time] = int(v) if v in ("0", "1") else v
        elif tok.kind is TokenKind.CHANGE_STRING:
            changes[names[tok.string_change.id_code]][time] = tok.string_change.value
        elif tok.kind is TokenKind.CHANGE_VECTOR:
            changes[names[tok.vector_change.id_code]][time] = tok.vector_change.value
    values: dict[str, list[object]] = {}
    for name, ch in changes.items():
        seq: list[object] = []
        for t in range(end + 1):
            seq.append(ch.get(t, seq[-1] if seq else None))
        values[name] = seq
    return types, values


def test_rows_of_example_1_10() -> None:
    w = example_1_10_wave()
    rows = {r.name: r.values for r in w.rows}
    assert w.rows[0].name == "state"
    # The seed: trace (.., red, ..), (.., red, ..), green, green, yellow, red; final red.
    assert rows["state"] == ("red", "red", "green", "green", "yellow", "red", "red")
    # Outputs {sigR}, {sigG}, {sigG}, {sigY}, {sigR}, {sigR}.
    assert rows["sigR"] == (True, False, False, False, True, True)
    assert rows["sigG"] == (False, True, True, False, False, False)
    assert rows["sigY"] == (False, False, False, True, False, False)
    assert rows["isCar"] == (False, True, False, False, False, False)
    assert [r.name for r in w.rows] == ["state", "timeR", "timeG", "timeY", "isCar",
                                        "sigR", "sigG", "sigY"]


def test_signals_select_and_order_rows() -> None:
    m = traffic_light()
    trace = run(m, parse_inputs(EXAMPLE_1_10))
    w = wave_of_trace(m, trace, ["sigY", "sigR", "timeG"])
    assert [r.name for r in w.rows] == ["state", "sigY", "sigR", "timeG"]
    with pytest.raises(FsmUsageError, match="'sigX' is not a signal") as info:
        wave_of_trace(m, trace, ["sigX"])
    assert "did you mean" in info.value.render()
    with pytest.raises(FsmUsageError, match="named twice"):
        wave_of_trace(m, trace, ["sigR", "sigR"])


def test_vcd_reads_back() -> None:
    buf = io.StringIO()
    write_vcd(example_1_10_wave(), buf)
    types, values = read_vcd(buf.getvalue())
    assert types["state"][0] == "string"
    for s in ("timeR", "timeG", "timeY", "isCar", "sigR", "sigG", "sigY"):
        assert types[s] == ("wire", 1)
    assert values["state"] == ["red", "red", "green", "green", "yellow", "red", "red"]
    assert values["sigR"] == [1, 0, 0, 0, 1, 1, 0]
    assert values["sigG"] == [0, 1, 1, 0, 0, 0, 0]
    assert values["timeY"] == [0, 0, 0, 0, 1, 0, 0]
    assert "$date" not in buf.getvalue()  # the same trace gives the same file


def test_vcd_of_variables() -> None:
    m = load_text("""machine C {
        output tick
        var n : 0..3 = 0
        var b : bool = false
        initial run
        run -> run when n == 3 / tick do n := 0, b := !b
        run -> run else do n := n + 1
    }""").machine("C")
    w = wave_of_trace(m, run(m, [frozenset()] * 5))
    buf = io.StringIO()
    write_vcd(w, buf)
    types, values = read_vcd(buf.getvalue())
    assert types["n"][0] == "integer" and types["b"] == ("wire", 1)
    assert values["n"] == [0, 1, 2, 3, 0, 1]
    assert values["b"] == [0, 0, 0, 0, 1, 1]
    assert values["tick"] == [0, 0, 0, 1, 0, 0]


def test_wavedrom() -> None:
    data = to_wavedrom(example_1_10_wave())
    sig = {s["name"]: s for s in data["signal"]}
    assert sig["state"] == {"name": "state", "wave": "=.=.==",
                            "data": ["red", "green", "yellow", "red"]}
    assert sig["sigR"]["wave"] == "10..1."
    assert sig["isCar"]["wave"] == "010..."
    assert data["foot"]["text"] == "final state: red"


def test_svg_parses_and_names_every_row_and_state() -> None:
    svg = to_svg(example_1_10_wave())
    root = ET.fromstring(svg)
    texts = [t.text for t in root.iter(f"{SVG}text")]
    for name in ("state", "timeR", "isCar", "sigR", "sigG", "sigY", "red", "green", "yellow",
                 "final", "0", "5"):
        assert name in texts, name
    # One polyline per signal row; high exactly in the reactions where it is present.
    assert len(list(root.iter(f"{SVG}polyline"))) == 7


def test_svg_escapes_names() -> None:
    m = Machine.build("E<&>", inputs=[], outputs=[], states=['a"b', "<x>"], initial=['a"b'],
                      transitions=[('a"b', "<x>", None, [])])
    root = ET.fromstring(to_svg(wave_of_trace(m, run(m, [frozenset()]))))
    texts = [t.text for t in root.iter(f"{SVG}text")]
    assert 'a"b' in texts and "<x>" in texts and "E<&>" in texts


# -- the command ---------------------------------------------------------------------------


@pytest.mark.parametrize("ext", ["svg", "vcd", "json"])
def test_wave_command_formats(tmp_path: Path, ext: str) -> None:
    out = tmp_path / f"w.{ext}"
    done = fsmcheck("wave", "specs/traffic_light.fsm", "TrafficLight", "--inputs",
                    EXAMPLE_1_10, "-o", str(out), "--signals", "sigR,sigY,sigG")
    assert done.returncode == 0, done.stderr
    text = out.read_text()
    if ext == "svg":
        ET.fromstring(text)
    elif ext == "vcd":
        _types, values = read_vcd(text)
        assert list(values) == ["state", "sigR", "sigY", "sigG"]
    else:
        assert [s["name"] for s in json.loads(text)["signal"]] == ["state", "sigR", "sigY",
                                                                   "sigG"]


def test_wave_steps_are_random_inputs_from_the_seed(tmp_path: Path) -> None:
    args = ("wave", "specs/traffic_light.fsm", "TrafficLight", "--steps", "12", "--format",
            "json")
    a = fsmcheck(*args, "--seed", "3")
    b = fsmcheck(*args, "--seed", "3")
    c = fsmcheck(*args, "--seed", "4")
    assert a.returncode == 0, a.stderr
    assert a.stdout == b.stdout and a.stdout != c.stdout
    assert len(json.loads(a.stdout)["signal"][1]["wave"]) == 12


def test_wave_of_a_nondeterministic_machine_needs_a_seed() -> None:
    args = ("wave", "specs/light_order.fsm", "LightOrder", "--inputs", EXAMPLE_1_10)
    assert_clean_error(fsmcheck(*args), "not deterministic", "--seed")
    done = fsmcheck(*args, "--seed", "1", "--format", "json")
    assert done.returncode == 0, done.stderr


def test_random_inputs_give_a_trace() -> None:
    from fsmcheck.analyses.simulate import random_trace
    from fsmcheck.cli.wave_cmd import random_inputs

    m = load_file(SPECS / "light_order.fsm").machine("LightOrder")
    inputs = random_inputs(m, 20, seed=5)
    assert len(inputs) == 20 and any(inputs) and not all(inputs)
    assert is_trace(m, random_trace(m, inputs, 5)) is None


def test_run_format_vcd() -> None:
    done = fsmcheck("run", "specs/traffic_light.fsm", "TrafficLight", "--inputs",
                    EXAMPLE_1_10, "--format", "vcd")
    assert done.returncode == 0, done.stderr
    _types, values = read_vcd(done.stdout)
    assert values["sigG"] == [0, 1, 1, 0, 0, 0, 0]
    assert_clean_error(fsmcheck("run", "specs/cars.fsm", "Cars", "--inputs", "absent",
                                "--all", "--format", "vcd"), "one trace")


def test_wave_bad_arguments(tmp_path: Path) -> None:
    tl = ("wave", "specs/traffic_light.fsm")
    ok = ("--inputs", EXAMPLE_1_10)
    assert_clean_error(fsmcheck(*tl, "Traffic", *ok, "-o", str(tmp_path / "w.svg")),
                       "no machine 'Traffic'")
    assert_clean_error(fsmcheck(*tl, "TrafficLight", *ok, "-o", str(tmp_path / "w.svg"),
                                "--signals", "sigR,sigQ"), "'sigQ' is not a signal")
    assert_clean_error(fsmcheck(*tl, "TrafficLight", *ok, "-o", str(tmp_path / "w.png")),
                       "'.png' is not a supported output format")
    assert_clean_error(fsmcheck(*tl, "TrafficLight", *ok, "-o",
                                str(tmp_path / "missing" / "w.svg")), "cannot write")
    assert_clean_error(fsmcheck(*tl, "TrafficLight", "--steps", "0", "-o",
                                str(tmp_path / "w.svg")), "--steps must be at least 1")


SYSTEM = """machine A {
  output x
  initial a0
  a0 -> a1 / x
  a1 -> a0
}
machine B {
  input x
  output y
  initial b0
  b0 -> b1 when x / y
  b0 -> b0 else
  b1 -> b0
}
system S {
  compose A, B
}"""


def test_a_system_gets_one_state_row_per_member() -> None:
    m = load_text(SYSTEM).machine("S")
    w = wave_of_trace(m, run(m, [frozenset()] * 3))
    rows = {r.name: r.values for r in w.rows}
    assert [r.name for r in w.rows] == ["A", "B", "x", "y"]
    assert rows["A"] == ("a0", "a1", "a0", "a1") and rows["B"] == ("b0", "b1", "b0", "b1")
    # B reacts to A's x in the same reaction (cascade).
    assert rows["y"] == rows["x"] == (True, False, True)
    buf = io.StringIO()
    write_vcd(w, buf)
    _types, values = read_vcd(buf.getvalue())
    assert values["A.state"] == ["a0", "a1", "a0", "a1"]
    assert values["B.state"] == ["b0", "b1", "b0", "b1"]
    assert to_wavedrom(w)["foot"]["text"] == "final state: a1, b1"
