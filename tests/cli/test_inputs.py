"""Input sequences as written on the command line and in files (cli.md)."""

from __future__ import annotations

from pathlib import Path

import pytest

from fsmcheck.cli import exit_codes
from fsmcheck.cli.inputs import parse_inputs, read_inputs_file, validate_inputs
from fsmcheck.errors import FsmUsageError
from fsmcheck.lang.loader import load_file

from ..conftest import SPECS


def s(*names: str) -> frozenset[str]:
    return frozenset(names)


@pytest.mark.parametrize(("text", "symbols"), [
    ("timeR; timeR isCar; absent; timeG", [s("timeR"), s("timeR", "isCar"), s(), s("timeG")]),
    ("a,b ;  b , a;;", [s("a", "b"), s("a", "b"), s(), s()]),
    ("", [s()]),
    ("absent", [s()]),
    ("  a\tb  ", [s("a", "b")]),
])
def test_parse_inputs(text: str, symbols: list[frozenset[str]]) -> None:
    assert parse_inputs(text) == symbols


@pytest.mark.parametrize(("text", "message"), [
    ("a; absent b", "--inputs: reaction 1: 'absent' cannot be combined with present signals"),
    ("a; 3x", "--inputs: reaction 1: '3x' is not a signal name"),
    ("a+1", "--inputs: reaction 0: 'a+1' is not a signal name"),
    ('x="open', "--inputs: a quoted value is not closed (a '\"' is missing)"),
    ("x=a =b", "--inputs: unexpected '=' at column 5"),
])
def test_parse_inputs_errors(text: str, message: str) -> None:
    with pytest.raises(FsmUsageError) as info:
        parse_inputs(text)
    assert info.value.diagnostics[0].message == message


def test_lines_file(tmp_path: Path) -> None:
    f = tmp_path / "in.txt"
    f.write_text("# a comment line is skipped\na b   # trailing comment\n\nabsent\nc\n")
    # an empty line is an empty reaction (absent), like an empty part of --inputs
    assert read_inputs_file(str(f)) == [s("a", "b"), s(), s(), s("c")]
    f.write_text("a\nabsent a\n")
    with pytest.raises(FsmUsageError, match=r"in.txt:2: 'absent' cannot be combined"):
        read_inputs_file(str(f))


def test_csv_file(tmp_path: Path) -> None:
    f = tmp_path / "in.csv"
    f.write_text("a, b ,c\n1,0,1\n\n0,0,0\n 1 , 1 , 0 \n")
    assert read_inputs_file(str(f)) == [s("a", "c"), s(), s("a", "b")]
    f.write_text("")
    assert read_inputs_file(str(f)) == []


def test_csv_cells_other_than_0_and_1_are_values(tmp_path: Path) -> None:
    f = tmp_path / "in.csv"
    f.write_text("go,x\n1,a\n0,\n0,SYN(V)\n")
    assert read_inputs_file(str(f)) == [s("go", "x=a"), s(), s("x=SYN(V)")]


@pytest.mark.parametrize(("content", "message"), [
    ("a,b\n1\n", "in.csv:2: 1 cells, but the header has 2"),
    ("a,b c\n1,0\n", "in.csv:1: header cell 'b c' is not a signal name"),
])
def test_csv_errors(tmp_path: Path, content: str, message: str) -> None:
    f = tmp_path / "in.csv"
    f.write_text(content)
    with pytest.raises(FsmUsageError) as info:
        read_inputs_file(str(f))
    assert info.value.diagnostics[0].message.endswith(message)


def test_unreadable_inputs_file(tmp_path: Path) -> None:
    with pytest.raises(FsmUsageError, match="cannot read inputs file"):
        read_inputs_file(str(tmp_path / "missing.txt"))
    (tmp_path / "latin1.txt").write_bytes(b"caf\xe9\n")
    with pytest.raises(FsmUsageError, match="cannot read inputs file"):
        read_inputs_file(str(tmp_path / "latin1.txt"))


def test_validate_inputs() -> None:
    cars = load_file(SPECS / "cars.fsm").machine("Cars")
    validate_inputs(cars, [s(), s()])
    with pytest.raises(FsmUsageError) as info:
        validate_inputs(cars, [s(), s("car")])
    assert info.value.render() == ("error: reaction 1: 'car' is not an input of Cars\n"
                                   "hint: Cars has no inputs: use 'absent'")


def test_exit_codes_are_those_of_cli_md() -> None:
    assert (exit_codes.OK, exit_codes.FAILS, exit_codes.ERROR, exit_codes.INCONCLUSIVE) == \
        (0, 1, 2, 3)


def test_enumerated_values_are_read_with_or_without_quotes() -> None:
    got = parse_inputs('x=a go; x == "SYN(V,V,0); y" ; x="say \\"hi\\""')
    assert got == [frozenset({"x=a", "go"}), frozenset({"x=SYN(V,V,0); y"}),
                   frozenset({'x=say "hi"'})]
