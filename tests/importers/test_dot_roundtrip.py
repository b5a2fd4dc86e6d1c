"""DOT round trips: fsmcheck.export.dot.to_dot, then fsmcheck.importers.dot, gives the
machine back: exactly for Mealy machines (the corpus models, .fsm specs with one
enumerated input and output), and reaction for reaction for pure-signal specs (written
over their input symbols)."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import pytest

from fsmcheck.analyses.bisimulation import check_bisimulation
from fsmcheck.analyses.simulate import possible_updates
from fsmcheck.errors import FsmSyntaxError, Source
from fsmcheck.export.dot import MAX_LETTERS, dfa_labels, mealy_labels, to_dot
from fsmcheck.importers.dot import parse_dot, read_dot, read_dot_machine, to_machine
from fsmcheck.lang.loader import load_file, load_text
from fsmcheck.model.machine import Machine
from fsmcheck.model.signals import symbols, valued
from fsmcheck.model.trace import format_symbol

from .test_dot import AALPY_FILES, WIKI_FILES, needs_corpus

ROOT = Path(__file__).resolve().parents[2]
S = frozenset

# The round trip of every corpus model under 200 kB (the big ASML ones take the same
# path; test_every_corpus_file_loads reads them all).
SMALL = [p for p in WIKI_FILES + AALPY_FILES if p.stat().st_size < 200_000]


def _strip(m: Machine) -> Machine:
    from fsmcheck.model.fsm_text import without_lines

    return without_lines(m)


@needs_corpus
@pytest.mark.parametrize("path", SMALL, ids=lambda p: f"{p.parent.name}/{p.stem}")
def test_corpus_models_round_trip(path: Path) -> None:
    dm = read_dot_machine(path)
    m = dm.machine
    text = to_dot(m)
    back = parse_dot(text, f"{m.name}.dot")
    # a Moore machine reads as a Mealy machine (the output of the state entered) and is
    # written as one; a DFA is written as a DFA
    assert (mealy_labels(m) if dm.kind != "dfa" else dfa_labels(m)) is not None
    if dm.kind == "moore":
        # a state output no reaction emits (the initial state's, when no edge enters
        # it) is declared by m and not said by the edges
        emitted = {o for t in m.transitions for o in t.outputs}
        assert set(back.outputs) == emitted <= set(m.outputs)
        m = dataclasses.replace(m, outputs=back.outputs)
    assert _strip(back) == _strip(m)
    assert text.count(" -> ") == len(m.transitions) + len(m.initial)
    again = to_machine(read_dot(Source("x.dot", text)), "x").kind
    assert again == ("mealy" if dm.kind == "moore" else dm.kind)


def _assert_same_reactions(m: Machine, back: Machine) -> None:
    """``back`` is ``m`` written over its input symbols: the same states, initial
    states, and, in each state, the same reactions to each symbol."""
    assert back.states == m.states and back.initial == m.initial and back.stutter
    for s in m.states:
        for x in symbols(m.inputs):
            want = {(t, format_symbol(y, m.outputs)) for t, y in possible_updates(m, s, x)}
            if not x and m.stutter:
                got = {(t, "absent") for t, y in possible_updates(back, s, S()) if not y}
            else:
                letter = S({valued("i", format_symbol(x, m.inputs))})
                got = {(t, next(iter(y)).partition("=")[2])
                       for t, y in possible_updates(back, s, letter)}
            assert got == want, (s, x)


def test_a_fsm_mealy_spec_round_trips() -> None:
    spec = load_text('''machine Door {
    input i : {open, "lock/unlock", close, "x y"}
    output o : {ok, "SYN(V,V,0)", err}
    states shut, ajar
    initial shut
    stutter
    shut -> ajar when i == open / o = ok
    shut -> shut when i == "lock/unlock" / o = "SYN(V,V,0)"
    ajar -> shut when i == close / o = ok
    ajar -> ajar when i == "x y" / o = err
}''')
    m = spec.machine("Door")
    text = to_dot(m)
    assert '"shut" -> "shut" [label="lock/unlock / SYN(V,V,0)"];' in text
    back = parse_dot(text, "Door.dot")
    assert _strip(back) == _strip(m)


def test_a_mealy_spec_with_other_names_comes_back_as_i_and_o() -> None:
    m = load_text('''machine M {
    input cmd : {a, b}
    output resp : {x}
    initial p
    stutter
    p -> p when cmd == a / resp = x
    p -> p when cmd == b / resp = x
}''').machine("M")
    back = parse_dot(to_dot(m), "M.dot")
    assert back.inputs == ("i=a", "i=b") and back.outputs == ("o=x",)
    assert [(t.source, t.target) for t in back.transitions] == [("p", "p"), ("p", "p")]


def test_a_label_that_would_not_split_back_is_written_over_symbols() -> None:
    m = load_text('''machine M {
    input i : {"a / b", c}
    output o : {x}
    initial p
    stutter
    p -> p when i == "a / b" / o = x
    p -> p when i == c / o = x
}''').machine("M")
    assert mealy_labels(m) is None
    # over symbols the label would be '{i="a / b"} / {o=x}', as ambiguous: a drawing
    text = to_dot(m)
    assert '"p" -> "p" [label="i == \\"a / b\\" / o=x"];' in text
    with pytest.raises(FsmSyntaxError, match="2 separators"):
        parse_dot(text, "M.dot")


@pytest.mark.parametrize("spec", ["traffic_light.fsm"])
def test_pure_signal_specs_round_trip_over_their_symbols(spec: str) -> None:
    loaded = load_file(ROOT / "specs" / spec)
    for name in loaded.own:
        m = loaded.machine(name)
        if m.variables:
            continue
        back = parse_dot(to_dot(m), f"{name}.dot")
        _assert_same_reactions(m, back)


def test_non_deterministic_and_else_machines_round_trip_over_symbols() -> None:
    m = load_text('''machine N {
    input a, b
    output x, y
    initial s
    s -> s when a / x
    s -> t when a / y
    s -> t else
    t -> s when a && !b / x, y
}''').machine("N")
    assert not m.stutter
    back = parse_dot(to_dot(m), "N.dot")
    _assert_same_reactions(m, back)
    # written over its symbols, the machine is not receptive where N is not
    assert possible_updates(back, "t", S({"i={b}"})) == frozenset()


def test_machines_with_variables_or_many_inputs_are_drawn() -> None:
    m = load_text('''machine V {
    input go
    var n : 0..3 = 0
    initial s
    s -> s when go && n < 3 do n := n + 1
}''').machine("V")
    assert '"s" -> "s" [label="go ∧ n < 3"];' in to_dot(m)
    many = ", ".join(f"x{k}" for k in range(9))  # 2^9 symbols > MAX_LETTERS
    big = load_text(f"machine B {{\n input {many}\n initial s\n s -> s\n}}").machine("B")
    assert MAX_LETTERS < 2 ** 9
    assert "[label=\"true\"]" in to_dot(big)


@needs_corpus
def test_round_trip_keeps_equivalence() -> None:
    path = next(p for p in WIKI_FILES if p.name == "TCP_Linux_Client.dot")
    m = read_dot_machine(path).machine
    back = parse_dot(to_dot(m), "TCP_Linux_Client.dot")
    assert check_bisimulation(m, back).holds
