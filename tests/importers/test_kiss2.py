"""KISS2 import: the reading of cubes, '*' rows and '-' bits, errors, and the corpus."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

from fsmcheck.analyses.simulate import possible_updates
from fsmcheck.errors import FsmSyntaxError, FsmUsageError
from fsmcheck.importers.kiss2 import load_kiss2, machine_name, parse_kiss2
from fsmcheck.lang.loader import load_file, load_text
from fsmcheck.model.fsm_text import to_fsm_text, without_lines

from .corpus import KISS2_FILES, needs_corpus

S = frozenset


def test_cubes_become_guards_over_pure_signals() -> None:
    m = parse_kiss2(".i 2\n.o 2\n.s 2\n1- a b 10\n00 a a 01\n-1 b a 00\n", "x.kiss2")
    assert m.inputs == ("in0", "in1") and m.outputs == ("out0", "out1")
    assert possible_updates(m, "a", S({"in0"})) == {("b", S({"out0"}))}
    assert possible_updates(m, "a", S({"in0", "in1"})) == {("b", S({"out0"}))}
    assert possible_updates(m, "a", S()) == {("a", S({"out1"}))}
    # 01 in state a is covered by no row: incompletely specified, left unreceptive
    assert possible_updates(m, "a", S({"in1"})) == frozenset()
    assert [t.line for t in m.transitions] == [4, 5, 6]


def test_reset_state_and_first_row_state() -> None:
    text = ".i 1\n.o 1\n{r}0 s1 s2 0\n1 s2 s1 1\n"
    assert parse_kiss2(text.format(r=""), "x.kiss2").initial == ("s1",)
    assert parse_kiss2(text.format(r=".r s2\n"), "x.kiss2").initial == ("s2",)


def test_star_present_state_is_every_state() -> None:
    m = parse_kiss2(".i 1\n.o 1\n1 * rst 1\n0 rst a 0\n0 a a 0\n", "x.kiss2")
    assert m.initial == ("rst",)  # the first row naming a state: '*' names none
    for s in m.states:
        assert possible_updates(m, s, S({"in0"})) == {("rst", S({"out0"}))}


def test_star_next_state_is_a_choice_of_any_state() -> None:
    m = parse_kiss2(".i 1\n.o 1\n0 a b 0\n1 a * -\n0 b a 0\n", "x.kiss2")
    assert possible_updates(m, "a", S({"in0"})) == {("a", S()), ("b", S())}


def test_unspecified_output_bits() -> None:
    text = ".i 1\n.o 2\n1 a a 1-\n0 a a 00\n"
    absent = parse_kiss2(text, "x.kiss2")
    assert possible_updates(absent, "a", S({"in0"})) == {("a", S({"out0"}))}
    choice = parse_kiss2(text, "x.kiss2", dont_care="choice")
    assert possible_updates(choice, "a", S({"in0"})) == {("a", S({"out0"})),
                                                         ("a", S({"out0", "out1"}))}


def test_names_become_identifiers() -> None:
    m = parse_kiss2(".i 1\n.o 1\n1 000 01 1\n0 01 000 0\n", "2-bit counter.kiss2")
    assert m.name == "m2_bit_counter" and m.states == ("s000", "s01")
    assert machine_name("dir/else.kiss2") == "else_"


def test_labels_name_the_signals() -> None:
    m = parse_kiss2(".i 2\n.o 1\n.ilb go stop\n.ob on\n1- a a 1\n", "x.kiss2")
    assert m.inputs == ("go", "stop") and m.outputs == ("on",)


@pytest.mark.parametrize(("text", "where", "message"), [
    (".i 2\n.o 1\n1x a b 1\n", "3:2", "bad character 'x' in the input cube"),
    (".i 2\n.o 1\n1 a b 1\n", "3:1", "the input cube has 1 bits, the header declares 2"),
    (".i 1\n.o 1\n1 a b\n", "3:5", "a row has 3 fields, expected 4"),
    (".i 1\n.o 1\n1 a b 12\n", "3:8", "bad character '2' in the output cube"),
    ("1 a b 1\n", "1:1", "a row before the '.i' and '.o' header lines"),
    (".i 1\n.o 1\n.q 3\n", "3:1", "unknown KISS2 directive '.q'"),
    (".i x\n", "1:4", "'.i' needs one non-negative integer"),
    (".i 1\n.o 1\n1 a b 1\n.e\n0 a b 1\n", "5:1", "text after the end marker"),
])
def test_malformed_rows_are_located(text: str, where: str, message: str) -> None:
    with pytest.raises(FsmSyntaxError) as exc:
        parse_kiss2(text, "bad.kiss2")
    rendered = exc.value.render()
    assert rendered.startswith(f"bad.kiss2:{where}: error: {message}"), rendered
    assert "^" in rendered


def test_a_file_without_header_is_an_error() -> None:
    with pytest.raises(FsmSyntaxError, match=r"no '\.i' line"):
        parse_kiss2("# nothing\n", "empty.kiss2")


def test_choice_reading_refuses_huge_expansions() -> None:
    with pytest.raises(FsmSyntaxError, match="11 unspecified output bits"):
        parse_kiss2(".i 1\n.o 11\n1 a a -----------\n", "x.kiss2", dont_care="choice")
    with pytest.raises(FsmUsageError):
        parse_kiss2(".i 1\n.o 1\n1 a a 1\n", "x.kiss2", dont_care="maybe")  # type: ignore[arg-type]


def test_loader_reads_kiss2_files_and_checks_both_properties(tmp_path: Path) -> None:
    f = tmp_path / "toggle.kiss2"
    f.write_text(".i 1\n.o 1\n1 off on 1\n0 off off 0\n1 on off 0\n")
    spec = load_file(f)
    assert spec.own == ("toggle",)
    assert [c.kind for c in spec.checks] == ["deterministic", "receptive"]
    assert spec.checks[0].line == 3


def test_cli_check_and_import(tmp_path: Path) -> None:
    f = tmp_path / "toggle.kiss2"
    f.write_text(".i 1\n.o 1\n1 off on 1\n0 off off 0\n1 on off 0\n")
    r = subprocess.run([sys.executable, "-m", "fsmcheck", "check", str(f)],
                       capture_output=True, text=True)
    assert r.returncode == 1, r.stderr
    assert "toggle: check deterministic ... holds" in r.stdout
    assert "update(on, absent) enables no transition" in r.stdout
    r = subprocess.run([sys.executable, "-m", "fsmcheck", "import", "kiss2", str(f)],
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    back = load_text(r.stdout).machine("toggle")
    assert without_lines(back) == without_lines(load_kiss2(f))


def test_cli_reports_a_malformed_file_without_traceback(tmp_path: Path) -> None:
    f = tmp_path / "bad.kiss2"
    f.write_text(".i 2\n.o 1\n10 a b 1\n1 a b 1\n")
    for cmd in (["check", str(f)], ["import", "kiss2", str(f)]):
        r = subprocess.run([sys.executable, "-m", "fsmcheck", *cmd], capture_output=True,
                           text=True)
        assert r.returncode == 2
        assert f"{f}:4:1: error: the input cube has 1 bits" in r.stderr
        assert "Traceback" not in r.stderr


@needs_corpus
def test_the_corpus_has_53_files() -> None:
    assert len(KISS2_FILES) == 53


@needs_corpus
@pytest.mark.parametrize("path", KISS2_FILES, ids=lambda p: p.stem)
def test_every_corpus_file_loads_and_prints_as_fsm(path: Path) -> None:
    m = load_kiss2(path)
    assert m.name == machine_name(path) and m.transitions and m.states
    rows = [ln for ln in path.read_text().splitlines()
            if ln.strip() and not ln.lstrip().startswith((".", "#"))]
    stars = sum(ln.split()[1] == "*" or ln.split()[2] == "*" for ln in rows)
    if not stars:  # one transition per row when no '*' expands a row
        assert len(m.transitions) == len(rows)
    back = load_text(to_fsm_text(m)).machine(m.name)
    assert without_lines(back) == without_lines(m)


def test_a_spec_can_import_a_kiss2_machine(tmp_path: Path) -> None:
    (tmp_path / "toggle.kiss2").write_text(".i 1\n.o 1\n1 off on 1\n0 off off 0\n"
                                           "1 on off 0\n0 on on 0\n")
    (tmp_path / "spec.fsm").write_text("""import "toggle.kiss2"
machine Toggle {
    input in0
    output out0
    initial off
    off -> on when in0 / out0
    off -> off else
    on -> off when in0
    on -> on else
    check equivalent toggle
}
""")
    spec = load_file(tmp_path / "spec.fsm")
    assert "toggle" in spec.machines and spec.own == ("Toggle",)
    r = subprocess.run([sys.executable, "-m", "fsmcheck", "check", str(tmp_path / "spec.fsm")],
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stdout + r.stderr
    assert "check equivalent toggle ... holds" in r.stdout


def test_machines_without_inputs_or_outputs() -> None:
    m = parse_kiss2(".i 0\n.o 1\na b 1\nb a 0\n", "ring.kiss2")
    assert m.inputs == () and possible_updates(m, "a", S()) == {("b", S({"out0"}))}
    m = parse_kiss2(".i 1\n.o 0\n1 a b\n0 a a\n", "quiet.kiss2")
    assert m.outputs == () and possible_updates(m, "a", S({"in0"})) == {("b", S())}
