"""Syntax errors: every catalogue entry, and golden diagnostics of bad files.

Also the files that cannot be read as ``.fsm`` text at all: binary junk, non-UTF-8, a
control character, an empty file, a directory, a missing file.
"""

from __future__ import annotations

from pathlib import Path

import pytest

from fsmcheck.cli.main import main
from fsmcheck.errors import FsmError, FsmSyntaxError
from fsmcheck.lang.loader import load_file
from fsmcheck.lang.parser import SYNTAX_CATALOGUE, parse_text

from .golden import assert_golden, assert_well_formed, check_stderr

CATALOGUE = [(label, example) for label, examples in SYNTAX_CATALOGUE.items()
             for example in examples]


@pytest.mark.parametrize(("label", "example"), CATALOGUE,
                         ids=[f"{label[:30]}|{ex!r}" for label, ex in CATALOGUE])
def test_catalogue_entry_gets_its_own_label(label: str, example: str) -> None:
    with pytest.raises(FsmSyntaxError) as info:
        parse_text(example, "cat.fsm")
    first = info.value.diagnostics[0]
    assert first.message == label
    assert first.span is not None and first.span.path == "cat.fsm"


def test_catalogue_labels_are_distinct_and_each_has_examples() -> None:
    assert all(SYNTAX_CATALOGUE.values())
    assert len(set(SYNTAX_CATALOGUE)) == len(SYNTAX_CATALOGUE)


SYNTAX_FILES = [
    "unterminated_block.fsm",
    "several_syntax_errors.fsm",
    "missing_arrow.fsm",
    "keyword_as_name.fsm",
    "unmatched_brace.fsm",
    "bad_operator.fsm",
    "control_character.fsm",
]
UNREADABLE_FILES = ["binary_junk.fsm", "not_utf8.fsm", "empty.fsm", "only_comments.fsm"]


@pytest.mark.parametrize("name", SYNTAX_FILES + UNREADABLE_FILES)
def test_golden_diagnostic(name: str, capsys: pytest.CaptureFixture[str],
                           monkeypatch: pytest.MonkeyPatch) -> None:
    code, stderr = check_stderr(name, capsys, monkeypatch)
    assert code == 2
    assert_well_formed(stderr)
    assert_golden(name, stderr)


def test_several_syntax_errors_reported_at_once(capsys: pytest.CaptureFixture[str],
                                                monkeypatch: pytest.MonkeyPatch) -> None:
    _code, stderr = check_stderr("several_syntax_errors.fsm", capsys, monkeypatch)
    heads = [line for line in stderr.splitlines() if ": error: " in line]
    assert [h.split(":")[1] for h in heads] == ["7", "8", "10"]


def test_unterminated_block_points_at_the_open_brace(capsys: pytest.CaptureFixture[str],
                                                     monkeypatch: pytest.MonkeyPatch) -> None:
    _code, stderr = check_stderr("unterminated_block.fsm", capsys, monkeypatch)
    assert stderr.startswith("unterminated_block.fsm:2:16: error: unterminated block: "
                             "machine 'Toggle'")


def test_a_directory_given_as_a_file(tmp_path: Path, capsys: pytest.CaptureFixture[str],
                                     monkeypatch: pytest.MonkeyPatch) -> None:
    (tmp_path / "specs.fsm").mkdir()
    monkeypatch.chdir(tmp_path)
    with pytest.raises(FsmError) as info:
        load_file("specs.fsm")
    assert info.value.render() == ("specs.fsm: error: is a directory, not a file\n"
                                   "hint: 'fsmcheck check' takes directories")
    assert main(["run", "specs.fsm", "M", "--inputs", "a"]) == 2
    assert capsys.readouterr().err == info.value.render() + "\n"


def test_a_missing_file(tmp_path: Path, capsys: pytest.CaptureFixture[str],
                        monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.chdir(tmp_path)
    with pytest.raises(FsmError) as info:
        load_file("nowhere.fsm")
    assert info.value.render() == "nowhere.fsm: error: no such file"
    assert main(["check", "nowhere.fsm"]) == 2
    assert capsys.readouterr().err == "nowhere.fsm: error: no such file or directory\n"
    assert main(["run", "nowhere.fsm", "M", "--inputs", "a"]) == 2
    assert capsys.readouterr().err == "nowhere.fsm: error: no such file\n"


@pytest.mark.parametrize("text", [
    "\x00\x01\x02", "machine", "machine M", "machine M {", "}", "{", "->", "/", "#",
    "machine M {\n a -> b when ((((((a\n}", "machine M {\n check ltl\n}", "import",
    'import "', "machine M {\n var x : 1.. = 0\n}", "\ufeffmachine M {\n}", "machine M {\r\n}",
    "machine M {\n a -> b when a ∧∧ b\n}", "machine M {\n a -> b when ¬\n}",
    # a block with a syntax error on a long line, then one that parses: the rest is
    # read at the original offsets (the fuzzer's case: an IndexError once)
    "machine M {\n input x : {always}" + " " * 300 + "\n}\n"
    "machine N {\n initial s\n check deterministic\n}\n",
])
def test_malformed_text_never_escapes_as_another_exception(text: str) -> None:
    """Whatever the text, parsing either succeeds or raises a located FsmSyntaxError."""
    try:
        parse_text(text, "m.fsm")
    except FsmSyntaxError as err:
        for d in err.diagnostics:
            assert d.span is not None and d.span.line >= 1 and d.span.column >= 1
            assert d.render().startswith("m.fsm:")
