"""The parser: the machine part of language.md, as a syntax tree and as a model."""

from __future__ import annotations

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from fsmcheck.errors import FsmError, FsmSyntaxError
from fsmcheck.lang.loader import load_text
from fsmcheck.lang.parser import parse_text
from fsmcheck.model import expr as E

from ..conftest import SPECS

LANGUAGE_MD_EXAMPLE = """\
# Traffic light controller in a mostly-pedestrian zone (Figure 1.5)
machine TrafficLight {
    input  timeR, timeG, timeY, isCar
    output sigR, sigG, sigY
    states red, green, yellow      # optional; when present, every state used must be listed
    initial red

    red    -> green  when timeR && isCar  / sigG
    red    -> red    else                 / sigR
    green  -> yellow when timeG           / sigY
    green  -> green  else                 / sigG
    yellow -> red    when timeY           / sigR
    yellow -> yellow else                 / sigY

    check deterministic
    check receptive
}
"""


def test_the_example_of_language_md() -> None:
    spec = load_text(LANGUAGE_MD_EXAMPLE, "tl.fsm")
    m = spec.machine("TrafficLight")
    assert m.inputs == ("timeR", "timeG", "timeY", "isCar")
    assert m.outputs == ("sigR", "sigG", "sigY")
    assert m.states == ("red", "green", "yellow") and m.initial == ("red",)
    assert [t.line for t in m.transitions] == [8, 9, 10, 11, 12, 13]
    assert m.transitions[1].is_else
    assert m.transitions[1].guard == E.Not(E.And((E.Signal("timeR"), E.Signal("isCar"))))
    assert [(c.kind, c.negated, c.line) for c in spec.checks] == [
        ("deterministic", False, 15), ("receptive", False, 16)]
    # the spec in specs/ is the same machine
    other = load_text((SPECS / "traffic_light.fsm").read_text(), "x.fsm").machine(
        "TrafficLight")
    assert [(t.source, t.target, t.guard, t.outputs) for t in other.transitions] == \
        [(t.source, t.target, t.guard, t.outputs) for t in m.transitions]


def test_defaults_and_repeated_declarations() -> None:
    m = load_text("""machine M {
    input a
    input b, c
    output x
    output y
    initial s
    s -> t
    t -> s when a / x, y
    t -> u when b /
}""").machine("M")
    assert m.inputs == ("a", "b", "c") and m.outputs == ("x", "y")
    # without 'states': the states in order of first appearance
    assert m.states == ("s", "t", "u")
    assert m.transitions[0].guard == E.TRUE and m.transitions[0].outputs == frozenset()
    assert m.transitions[1].outputs == frozenset({"x", "y"})
    assert m.transitions[2].outputs == frozenset()
    assert not m.stutter


def test_machine_without_signals_and_several_initial_states() -> None:
    m = load_text("machine M {\n initial a, b\n a -> b\n b -> a\n}").machine("M")
    assert m.inputs == () and m.outputs == () and m.initial == ("a", "b")


def test_stutter_and_negated_checks() -> None:
    spec = load_text("""machine M {
    input a
    initial s
    stutter
    s -> s when a
    check not deterministic
    check not   receptive   # spaces are normalised in the check's text
}""")
    assert spec.machine("M").stutter
    assert [(c.kind, c.negated, c.text) for c in spec.checks] == [
        ("deterministic", True, "not deterministic"), ("receptive", True, "not receptive")]


def test_textbook_symbols_and_comments_everywhere() -> None:
    m = load_text("""# leading comment

machine M {   # after the brace
    input a, b   # after a declaration
    # a line of its own
    initial s

    s -> s when a ∧ ¬b ∨ ¬a ∧ b   # exclusive or
}
# trailing comment""").machine("M")
    g = m.transitions[0].guard
    assert [E.holds(g, frozenset(x)) for x in ("", "a", "b", "ab")] == [False, True, True, False]


def test_crlf_line_endings() -> None:
    text = LANGUAGE_MD_EXAMPLE.replace("\n", "\r\n")
    m = load_text(text, "crlf.fsm").machine("TrafficLight")
    assert [t.line for t in m.transitions] == [8, 9, 10, 11, 12, 13]


def test_a_one_line_block_and_an_empty_file() -> None:
    assert load_text("machine M { initial s }").machine("M").states == ("s",)
    assert parse_text("").machines == ()
    assert parse_text("# only a comment\n").machines == ()


@pytest.mark.parametrize("word", ["machine", "input", "when", "else", "check", "true",
                                  "stutter", "not", "deterministic"])
def test_keywords_are_reserved(word: str) -> None:
    with pytest.raises(FsmSyntaxError) as info:
        parse_text(f"machine M {{\n input {word}\n}}", "k.fsm")
    d = info.value.diagnostics[0]
    assert d.span is not None and (d.span.line, d.span.column) == (2, 8)


def test_names_that_merely_start_with_a_keyword_are_fine() -> None:
    m = load_text("machine M {\n input inputs, whenever, checked\n initial trueState\n"
                  " trueState -> trueState when whenever\n}").machine("M")
    assert m.inputs == ("inputs", "whenever", "checked")


def test_variables_and_do_parse() -> None:
    m = load_text("""machine Environment {
    output timeR, timeG, timeY, isCar
    var count : 0..7 = 0
    var car   : bool = false
    var t : -3..3 = -1
    initial run

    run -> run when count == 7 / timeR, timeG, timeY do count := 0
    run -> run else                                   do count := count + 1, car := !car
}""").machine("Environment")
    assert [(v.name, v.low, v.high, v.initial, v.is_bool) for v in m.variables] == [
        ("count", 0, 7, 0, False), ("car", 0, 1, False, True), ("t", -3, 3, -1, False)]
    assert [a.name for a in m.transitions[1].assignments] == ["count", "car"]


# Fragments of the language, put together at random: whatever comes out, the parser and
# the loader answer with a model or an FsmError, never with another exception.
FRAGMENTS = ["machine", "system", "import", '"x.fsm"', "M", "a", "b", "s", "t", "{", "}",
             "\n", " ", "->", "when", "else", "/", ",", "&&", "||", "!", "(", ")", "input",
             "output", "states", "initial", "stutter", "check", "not", "deterministic",
             "receptive", "var", ":", "0", "..", "7", "=", "==", "do", ":=", "+", "#", "∧",
             "¬", "true", "compose", "ltl", "G", "never", "refines", "\t", "'", ";", "\x00",
             "é"]


@settings(max_examples=300)
@given(st.lists(st.sampled_from(FRAGMENTS), max_size=40).map(" ".join))
def test_random_text_never_escapes_as_another_exception(text: str) -> None:
    try:
        load_text(text, "fuzz.fsm")
    except FsmError as err:
        rendered = err.render()
        assert rendered and "Traceback" not in rendered
        for d in err.diagnostics:
            assert d.span is None or d.span.line >= 1


@settings(max_examples=200)
@given(st.lists(st.sampled_from(FRAGMENTS), min_size=1, max_size=12).map(" ".join))
def test_random_lines_inside_a_valid_machine(body: str) -> None:
    text = f"machine M {{\n input a, b\n output x\n initial s\n {body}\n s -> t when a\n}}\n"
    try:
        load_text(text, "fuzz.fsm")
    except FsmError as err:
        assert err.diagnostics and all(d.render().startswith("fuzz.fsm") or
                                       d.render().startswith("error:")
                                       for d in err.diagnostics)
