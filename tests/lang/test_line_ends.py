"""Line ends: only ``\\n`` separates lines, and CRLF and a lone CR end a line too (issue 14,
items 4 and 5). The parser's positions and the line quoted under the caret must agree."""

from __future__ import annotations

from pathlib import Path

import pytest

from fsmcheck.cli.main import main
from fsmcheck.errors import FsmError, Source
from fsmcheck.lang.loader import load_file

# line 6 holds the mistake: an unknown target state
LINES = ["machine M {", "    # a comment", "    input go", "    states red, green",
         "    initial red", "    red -> gren when go", "}", ""]
EXPECTED = ("m.fsm:6:12: error: unknown state 'gren' (target of a transition); "
            "it is not in 'states'\n"
            "        red -> gren when go\n"
            "               ^^^^\n")


def run_check(tmp_path: Path, data: bytes, capsys: pytest.CaptureFixture[str],
              monkeypatch: pytest.MonkeyPatch) -> tuple[int, str]:
    (tmp_path / "m.fsm").write_bytes(data)
    monkeypatch.chdir(tmp_path)
    capsys.readouterr()
    code = main(["check", "m.fsm"])
    return code, capsys.readouterr().err


@pytest.mark.parametrize("sep", ["\f", "\v", "\x1c", "\x1d", "\x1e", "\x85", "\u2028",
                                 "\u2029"], ids=repr)
def test_a_separator_that_is_not_a_line_end_does_not_shift_the_quoted_line(
        sep: str, tmp_path: Path, capsys: pytest.CaptureFixture[str],
        monkeypatch: pytest.MonkeyPatch) -> None:
    # str.splitlines breaks at all of these; the parser (and a person's editor) does not
    lines = list(LINES)
    lines[1] = f"    # a{sep}comment"
    code, err = run_check(tmp_path, "\n".join(lines).encode(), capsys, monkeypatch)
    assert code == 2
    assert err.startswith(EXPECTED.split("hint")[0])


@pytest.mark.parametrize("end", ["\r\n", "\r"], ids=["CRLF", "CR"])
def test_crlf_and_cr_files_read_as_lf_files(end: str, tmp_path: Path,
                                            capsys: pytest.CaptureFixture[str],
                                            monkeypatch: pytest.MonkeyPatch) -> None:
    code, err = run_check(tmp_path, end.join(LINES).encode(), capsys, monkeypatch)
    assert code == 2
    assert err.startswith(EXPECTED)


def test_a_cr_only_file_defines_its_machine(tmp_path: Path) -> None:
    # Before: the first comment ran to the end of the file ("defines no machine").
    text = "# Old Mac OS line ends\rmachine M {\r  input go\r  output lit\r  initial a\r" \
           "  a -> a when go / lit\r  check deterministic\r}\r"
    path = tmp_path / "old.fsm"
    path.write_bytes(text.encode())
    spec = load_file(path)
    m = spec.machine("M")
    assert (m.inputs, m.outputs, m.states) == (("go",), ("lit",), ("a",))
    assert [t.line for t in m.transitions] == [6]
    assert [(c.kind, c.line) for c in spec.checks] == [("deterministic", 7)]


def test_mixed_line_ends_count_each_end_once(tmp_path: Path) -> None:
    path = tmp_path / "mixed.fsm"
    path.write_bytes(b"machine M {\r\n initial a\r a -> a when nope\n}\n")
    with pytest.raises(FsmError) as info:
        load_file(path)
    [d] = info.value.diagnostics
    assert d.span is not None and (d.span.line, d.span.column) == (3, 14)
    assert d.span.source.line_text(3) == " a -> a when nope"


def test_source_lines_are_what_newline_separates() -> None:
    s = Source("x", "one\r\ntwo\x0cstill two\rthree\u2028still three\n")
    assert [s.line_text(i) for i in (1, 2, 3, 4)] == ["one", "two\x0cstill two",
                                                      "three\u2028still three", ""]
    assert s.line_text(5) == ""
