"""Semantic errors: the list at the end of language.md, each as a bad file with its golden
diagnostic, plus the other name and declaration errors lowering reports.
"""

from __future__ import annotations

import pytest

from fsmcheck.errors import FsmSemanticError
from fsmcheck.lang.loader import load_text

from .golden import BAD, assert_golden, assert_well_formed, check_stderr

# language.md: "an unknown state (with did you mean), an undeclared signal in a guard, an
# output that is not declared output, two else from one state, an initial state that is
# not in states, a variable out of range at initialisation, a duplicate machine name, an
# import cycle, an unterminated block" (the last is a syntax error: test_syntax_errors.py).
LANGUAGE_MD_FILES = [
    "unknown_state.fsm",
    "undeclared_signal.fsm",
    "undeclared_output.fsm",
    "two_else.fsm",
    "initial_not_in_states.fsm",
    "var_out_of_range.fsm",
    "duplicate_machine.fsm",
    "import_cycle_a.fsm",
]
OTHER_FILES = [
    "import_cycle_b.fsm",
    "several_semantic_errors.fsm",
    "output_in_guard.fsm",
    "duplicate_declarations.fsm",
    "no_initial.fsm",
    "unknown_machine_in_check.fsm",
]


@pytest.mark.parametrize("name", LANGUAGE_MD_FILES + OTHER_FILES)
def test_golden_diagnostic(name: str, capsys: pytest.CaptureFixture[str],
                           monkeypatch: pytest.MonkeyPatch) -> None:
    code, stderr = check_stderr(name, capsys, monkeypatch)
    assert code == 2
    assert_well_formed(stderr)
    assert_golden(name, stderr)


def test_every_bad_file_has_a_golden_test() -> None:
    from ..cli.test_messages import FILES as MESSAGE_FILES
    from .test_syntax_errors import SYNTAX_FILES, UNREADABLE_FILES

    listed = set(LANGUAGE_MD_FILES + OTHER_FILES + SYNTAX_FILES + UNREADABLE_FILES
                 + MESSAGE_FILES)
    on_disk = {p.name for p in BAD.glob("*.fsm")}
    assert listed == on_disk
    assert {p.stem for p in BAD.glob("*.expected")} == {n.removesuffix(".fsm") for n in listed}


@pytest.mark.parametrize(("name", "hint"), [
    ("unknown_state.fsm", "hint: did you mean 'green'?"),
    ("undeclared_signal.fsm", "hint: did you mean 'isCar'?"),
    ("initial_not_in_states.fsm", "hint: did you mean 'idle'?"),
    ("unknown_machine_in_check.fsm", "hint: did you mean 'Spec'?"),
])
def test_misspelled_names_get_did_you_mean(name: str, hint: str,
                                           capsys: pytest.CaptureFixture[str],
                                           monkeypatch: pytest.MonkeyPatch) -> None:
    _code, stderr = check_stderr(name, capsys, monkeypatch)
    assert hint in stderr.splitlines()


def test_several_semantic_errors_reported_at_once(capsys: pytest.CaptureFixture[str],
                                                  monkeypatch: pytest.MonkeyPatch) -> None:
    _code, stderr = check_stderr("several_semantic_errors.fsm", capsys, monkeypatch)
    heads = [line.split(": error: ")[0] for line in stderr.splitlines() if ": error: " in line]
    assert heads == ["several_semantic_errors.fsm:8:16", "several_semantic_errors.fsm:9:37",
                     "several_semantic_errors.fsm:10:36", "several_semantic_errors.fsm:12:24"]


def _errors(text: str) -> list[str]:
    with pytest.raises(FsmSemanticError) as info:
        load_text(text, "t.fsm")
    return [d.message for d in info.value.diagnostics]


def test_a_bad_variable_declaration_does_not_cascade() -> None:
    assert _errors("machine C {\n var n : 0..3 = 5\n initial s\n"
                   " s -> s when n == 1 do n := n + 1\n}") == [
        "initial value 5 of 'n' is outside its range 0..3"]
    assert _errors("machine C {\n var n : 3..0 = 1\n initial s\n s -> s do n := 1\n}") == [
        "empty range 3..0 for variable 'n'"]
    assert _errors("machine C {\n var f : bool = 2\n initial s\n s -> s when f\n}") == [
        "initial value 2 of 'f' is not a bool"]
    assert _errors("machine C {\n var n : 0..3 = true\n initial s\n s -> s when n > 0\n}") == [
        "initial value true of 'n' is not a number"]


@pytest.mark.parametrize(("guard", "message"), [
    ("count", "variable 'count' is a number; expected a condition"),
    ("3", "expected a condition, found a number"),
    ("go + 1 > 0", "'go' is a signal, not a number"),
    ("flag + 1 > 0", "variable 'flag' is a bool; expected a number"),
    ("M.go", "'M.go' names a member of a system, but M is a machine"),
])
def test_type_errors_in_guards(guard: str, message: str) -> None:
    text = ("machine M {\n input go\n var count : 0..3 = 0\n var flag : bool = false\n"
            f" initial s\n s -> s when {guard}\n}}")
    assert _errors(text) == [message]


def test_check_names_must_exist() -> None:
    assert _errors("machine M {\n initial s\n s -> s\n check reachable t\n}") == [
        "'t' is not a state of M"]
