"""The messages issue 18 item 5 found misleading, golden-tested (``tests/data/bad``;
``FSMCHECK_REGEN=1`` rewrites them), and mistyped commands and options."""

from __future__ import annotations

import pytest

from fsmcheck.cli.main import main

from ..lang.golden import assert_golden, assert_well_formed, check_stderr

FILES = ["misspelled_keyword.fsm", "otherwise_for_else.fsm", "pure_signal_compared.fsm",
         "syntax_and_semantic_errors.fsm"]


@pytest.mark.parametrize("name", FILES)
def test_golden_message(name: str, capsys: pytest.CaptureFixture[str],
                        monkeypatch: pytest.MonkeyPatch) -> None:
    code, stderr = check_stderr(name, capsys, monkeypatch)
    assert code == 2
    assert_well_formed(stderr)
    assert_golden(name, stderr)


def test_the_syntax_error_and_the_other_machines_errors(
        capsys: pytest.CaptureFixture[str], monkeypatch: pytest.MonkeyPatch) -> None:
    _code, stderr = check_stderr("syntax_and_semantic_errors.fsm", capsys, monkeypatch)
    heads = [line.split(": error: ")[0] for line in stderr.splitlines() if ": error: " in line]
    # The syntax error (line 5), then Light's and Counter's errors; nothing about the
    # system, whose member Broken was left out.
    assert heads == ["syntax_and_semantic_errors.fsm:5:10",
                     "syntax_and_semantic_errors.fsm:13:12",
                     "syntax_and_semantic_errors.fsm:21:26"]


@pytest.mark.parametrize(("argv", "expected"), [
    (["minimize", "x.fsm"], "fsmcheck: error: unknown command 'minimize'\n"
                            "hint: did you mean 'minimise'?\n"),
    (["chek", "x.fsm"], "fsmcheck: error: unknown command 'chek'\n"
                        "hint: did you mean 'check'?\n"),
])
def test_a_mistyped_command(capsys: pytest.CaptureFixture[str], argv: list[str],
                            expected: str) -> None:
    assert main(argv) == 2
    assert capsys.readouterr().err == expected


@pytest.mark.parametrize(("argv", "message", "hint"), [
    (["run", "x.fsm", "--input", "a"], "unknown option '--input'", "did you mean '--inputs'?"),
    (["check", "x.fsm", "--fromat", "json"], "unknown option '--fromat'",
     "did you mean '--format'?"),
    (["check", "x.fsm", "--format", "jsn"], "--format: 'jsn' is not one of text, json, "
                                            "junit, sarif, github", "did you mean 'json'?"),
])
def test_a_mistyped_option(capsys: pytest.CaptureFixture[str], argv: list[str], message: str,
                           hint: str) -> None:
    with pytest.raises(SystemExit) as stop:
        main(argv)
    assert stop.value.code == 2
    err = capsys.readouterr().err
    assert err.startswith(f"usage: fsmcheck {argv[0]} ")
    assert err.endswith(f"fsmcheck: error: {message}\nhint: {hint}\n")
