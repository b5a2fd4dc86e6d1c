"""Enumerated signals: ``input x : {a, b}``, guards ``x == a``, outputs ``/ y = p``.

An enumerated signal is absent or present with one of its values; fsmcheck keeps it as
valued names (``x=a``) of which at most one is present (fsmcheck/model/signals.py).
"""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from fsmcheck.analyses.determinacy import check_deterministic, check_receptive
from fsmcheck.analyses.simulate import is_trace, run
from fsmcheck.errors import FsmError
from fsmcheck.lang.loader import load_text
from fsmcheck.model import signals
from fsmcheck.model.fsm_text import to_fsm_text, without_lines
from fsmcheck.strategies import input_sequences, machines

SELECTOR = """
machine Selector {
    input  x : {a, b, "c d", 3}, go
    output y : {p, q}, z
    initial s

    s -> s when x == a && go / y = p
    s -> t when x == "c d"   / y = q, z
    s -> s else
    t -> s when x != b && x  / z
    t -> t else
}
"""


def load(text: str, name: str = "Selector"):  # type: ignore[no-untyped-def]
    return load_text(text).machine(name)


def test_declarations_become_valued_names_in_order() -> None:
    m = load(SELECTOR)
    assert m.inputs == ("x=a", "x=b", "x=c d", "x=3", "go")
    assert m.outputs == ("y=p", "y=q", "z")
    assert signals.declarations(m.inputs) == [("x", ("a", "b", "c d", "3")), ("go", None)]


def test_guards_and_outputs_mean_one_value() -> None:
    m = load(SELECTOR)
    trace = run(m, [frozenset({"x=a", "go"}), frozenset({"x=c d"}), frozenset({"x=b"}),
                    frozenset({"x=3"})])
    assert [s.output for s in trace.steps] == [
        frozenset({"y=p"}), frozenset({"y=q", "z"}), frozenset(), frozenset({"z"})]
    assert [s.state for s in trace.steps] == ["s", "s", "t", "t"]
    assert trace.final == "s"


def test_one_value_per_signal_makes_value_guards_deterministic() -> None:
    # Over pure signals x=a and x=b could be present together and both transitions
    # would be enabled; an enumerated signal has one value, so they never are.
    m = load("""
machine Pick {
    input x : {a, b}
    output o : {left, right}
    initial s
    s -> s when x == a / o = left
    s -> s when x == b / o = right
    s -> s when !x
}""", "Pick")
    assert check_deterministic(m).status == "holds"
    assert check_receptive(m).status == "holds"


def test_a_missing_value_is_not_receptive_with_that_value_as_witness() -> None:
    m = load("""
machine Partial {
    input x : {a, b, c}
    initial s
    s -> s when x == a || !x
    s -> s when x == c
}""", "Partial")
    result = check_receptive(m)
    assert result.status == "fails"
    assert [(w.state, w.input) for w in result.witnesses] == [("s", frozenset({"x=b"}))]


def test_the_fsm_writer_round_trips_values_that_need_quotes() -> None:
    m = load(SELECTOR)
    text = to_fsm_text(m)
    assert 'input x : {a, b, "c d", 3}, go' in text
    assert "/ y = q, z" in text
    assert without_lines(load(text)) == without_lines(m)


def test_quotes_and_backslashes_in_values() -> None:
    m = load(r'''
machine Q {
    input x : {"say \"hi\"", "a\\b", "semi;colon"}
    output y : {"p/q"}
    initial s
    s -> s when x == "say \"hi\"" / y = "p/q"
    s -> s else
}''', "Q")
    assert m.inputs == ('x=say "hi"', "x=a\\b", "x=semi;colon")
    assert without_lines(load(to_fsm_text(m), "Q")) == without_lines(m)


@pytest.mark.parametrize(("line", "message"), [
    ("s -> s when x == c", "'c' is not a value of 'x'"),
    ("s -> s when x < a", "'x' is an enumerated signal; it can only be compared with"),
    ("s -> s / y", "'y' is an enumerated output; say which value it has"),
    ("s -> s / z = p", "'z' is a pure output; it has no value"),
    ("s -> s / y = r", "'r' is not a value of 'y'"),
    ("s -> s / y = p, y = q", "'y' is given two values in one reaction"),
    ("s -> s when y == p", "'y' is an output of M; a guard reads inputs only"),
    ('s -> s when "a"', "a quoted value is only meaningful compared with an enumerated"),
    ("s -> s when x == go", "'go' is not a value of 'x'"),
])
def test_mistakes_are_located(line: str, message: str) -> None:
    text = f"""machine M {{
    input x : {{a, b}}, go
    output y : {{p, q}}, z
    initial s
    {line}
}}"""
    with pytest.raises(FsmError) as info:
        load_text(text)
    first = info.value.diagnostics[0]
    assert first.message.startswith(message), first.message
    assert first.span is not None and first.span.line == 5


def test_a_value_listed_twice_is_an_error() -> None:
    with pytest.raises(FsmError) as info:
        load_text("machine M {\n input x : {a, b, a}\n initial s\n}")
    d = info.value.diagnostics[0]
    assert d.message == "value 'a' of 'x' is listed twice"
    assert (d.span.line, d.span.column) == (2, 19)  # type: ignore[union-attr]


LINK = """
machine Sender {
    input go
    output msg : {ping, pong}
    initial a
    a -> b when go / msg = ping
    a -> a else
    b -> a when go / msg = pong
    b -> b else
}
machine Receiver {
    input msg : {ping, pong, reset}
    output ack, count : {one, two}
    initial w
    w -> w when msg == ping / ack, count = one
    w -> w when msg == pong / count = two
    w -> z when msg == reset
    w -> w else
    z -> z
}
system Link {
    compose Sender, Receiver
    hide msg
}
"""


def test_a_system_connects_an_enumerated_signal_as_a_whole() -> None:
    spec = load_text(LINK)
    system = spec.systems["Link"]
    # `reset` is never emitted: the receiver reads it as absent, it is not an input.
    assert system.inputs == ("go",)
    assert spec.machines["Link"].outputs == ("ack", "count=one", "count=two")
    from fsmcheck.analyses.invariants import check_never
    from fsmcheck.model.expr import InState
    assert check_never(system, InState("z", "Receiver")).status == "holds"


def test_a_renamed_enumerated_signal_keeps_its_values() -> None:
    spec = load_text(LINK.replace("compose Sender, Receiver\n    hide msg",
                                  "compose s = Sender(msg -> m), r = Receiver(msg -> m)"))
    flat = spec.machines["Link"]
    assert "m=ping" in flat.outputs and "m=pong" in flat.outputs


@pytest.mark.parametrize(("sender_out", "message"), [
    ("msg : {ping, pang}", "Sender emits msg = pang, which is not a value of the input"),
    ("msg", "'msg' is a pure output of Sender but an enumerated input of Receiver"),
])
def test_mismatched_domains_are_errors(sender_out: str, message: str) -> None:
    text = LINK.replace("output msg : {ping, pong}", f"output {sender_out}")
    if sender_out == "msg":
        text = text.replace("/ msg = ping", "/ msg").replace("/ msg = pong", "/ msg")
    else:
        text = text.replace("msg = pong", "msg = pang")
    with pytest.raises(FsmError) as info:
        load_text(text)
    assert any(d.message.startswith(message) for d in info.value.diagnostics), \
        [d.message for d in info.value.diagnostics]


def test_temporal_atoms_read_values() -> None:
    spec = load_text(SELECTOR.replace("t -> t else", """t -> t else
    check ltl G (y == q -> X !(y == q))
    check ctl AG (x == "c d" -> AX t)
    check never y == p && z"""))
    from fsmcheck.checks import run_checks
    outcomes = {o.check.text: o.status for o in run_checks(spec)}
    assert outcomes == {"ltl G (y == q -> X !(y == q))": "holds",
                        'ctl AG (x == "c d" -> AX t)': "fails",
                        "never y == p && z": "holds"}


@settings(max_examples=60, deadline=None)
@given(st.data())
def test_generated_machines_with_enumerated_signals_round_trip_and_run(
        data: st.DataObject) -> None:
    m = data.draw(machines(enumerated=True, max_inputs=2))
    assert without_lines(load(to_fsm_text(m), m.name)) == without_lines(m)
    for x in data.draw(input_sequences(m, max_len=5)):
        assert signals.is_valid_symbol(x)
    if check_deterministic(m).status == "holds" and check_receptive(m).status == "holds":
        xs = data.draw(input_sequences(m, max_len=6))
        assert is_trace(m, run(m, xs)) is None


def _fsmcheck(*args: str, cwd: Path) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", "fsmcheck", *args], cwd=cwd,
                          capture_output=True, text=True, timeout=120)


def test_cli_reads_values_and_writes_them(tmp_path: Path) -> None:
    (tmp_path / "sel.fsm").write_text(SELECTOR)
    out = _fsmcheck("run", "sel.fsm", "Selector", "--inputs", 'x=a go; x="c d"; x=3',
                    "--format", "json", cwd=tmp_path)
    assert out.returncode == 0, out.stderr
    steps = json.loads(out.stdout)["steps"]
    assert [s["input"] for s in steps] == [["go", "x=a"], ["x=c d"], ["x=3"]]
    assert [s["output"] for s in steps] == [["y=p"], ["y=q", "z"], ["z"]]
    text = _fsmcheck("run", "sel.fsm", "Selector", "--inputs", 'x="c d"', cwd=tmp_path)
    assert '{x="c d"}' in text.stdout and "{y=q, z}" in text.stdout


@pytest.mark.parametrize(("inputs", "message", "hint"), [
    ("x=e", "reaction 0: 'e' is not a value of 'x'", 'its values are a, b, "c d", 3'),
    ("x", "reaction 0: 'x' is an enumerated signal; give its value", "write x=a"),
    ("x=a x=b", "reaction 0: x=a and x=b give 'x' two values at once", None),
])
def test_cli_rejects_bad_values(tmp_path: Path, inputs: str, message: str,
                                hint: str | None) -> None:
    (tmp_path / "sel.fsm").write_text(SELECTOR)
    out = _fsmcheck("run", "sel.fsm", "Selector", "--inputs", inputs, cwd=tmp_path)
    assert out.returncode == 2
    assert message in out.stderr and "Traceback" not in out.stderr
    if hint:
        assert hint in out.stderr
