"""Terminal conventions (issue 18 items 6 and 7): colour, -q/-v, one-line progress,
running one check (-k, FILE:LINE), the evidence of `check not`, files that are no spec."""

from __future__ import annotations

import io
from pathlib import Path

import pytest

from fsmcheck.cli import terminal
from fsmcheck.cli.main import main

SPEC = """machine M {
    input go
    output x
    initial a
    a -> b when go / x
    a -> a else
    b -> a
    check not never x
    check never x
    check deterministic
}
"""

NOT_NEVER = """m.fsm:8: M: check not never x ... holds
    x holds at reaction 0 (shortest trace: 1 reaction) (as expected)
    step  state  input  output
    0     a      {go}   {x}
    final: b
"""
NEVER = NOT_NEVER.replace("8: M: check not never x ... holds",
                          "9: M: check never x ... FAILS").replace(" (as expected)", "")
DETERMINISTIC = "m.fsm:10: M: check deterministic ... holds\n"


@pytest.fixture
def spec(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Path:
    monkeypatch.chdir(tmp_path)
    monkeypatch.delenv("NO_COLOR", raising=False)
    (tmp_path / "m.fsm").write_text(SPEC)
    return tmp_path


def check(capsys: pytest.CaptureFixture[str], *argv: str) -> tuple[int, str, str]:
    code = main(["check", *argv])
    out, err = capsys.readouterr()
    return code, out, err


def test_check_not_prints_its_evidence(spec: Path, capsys: pytest.CaptureFixture[str]) -> None:
    code, out, _ = check(capsys, "m.fsm")
    assert code == 1
    assert out == NOT_NEVER + NEVER + DETERMINISTIC + "3 checks: 2 hold, 1 fail, 0 unknown\n"


def test_quiet_prints_what_does_not_hold(spec: Path,
                                         capsys: pytest.CaptureFixture[str]) -> None:
    assert check(capsys, "m.fsm", "-q") == (1, NEVER + "3 checks: 2 hold, 1 fail, 0 unknown\n",
                                            "")


def test_verbose_prints_the_message_and_time(spec: Path,
                                             capsys: pytest.CaptureFixture[str]) -> None:
    _code, out, _ = check(capsys, "m.fsm:10", "-v")
    first, second, summary = out.splitlines()
    assert first.startswith("m.fsm:10: M: check deterministic ... holds (")
    assert first.endswith(" s)")
    assert (second, summary) == ("    M is deterministic", "1 check: 1 hold, 0 fail, 0 unknown")


@pytest.mark.parametrize(("argv", "expected"), [
    (["m.fsm", "-k", "NEVER"], NOT_NEVER + NEVER + "2 checks: 1 hold, 1 fail, 0 unknown\n"),
    (["m.fsm", "-k", "not never"], DETERMINISTIC + "1 check: 1 hold, 0 fail, 0 unknown\n"),
    (["m.fsm:9"], NEVER + "1 check: 0 hold, 1 fail, 0 unknown\n"),
    (["m.fsm:8", "m.fsm:10"], NOT_NEVER + DETERMINISTIC + "2 checks: 2 hold, 0 fail, 0 unknown\n"),
])
def test_one_check(spec: Path, capsys: pytest.CaptureFixture[str], argv: list[str],
                   expected: str) -> None:
    code, out, _ = check(capsys, *argv)
    assert out == expected
    assert code == (1 if "FAILS" in expected else 0)


def test_a_line_without_a_check(spec: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert check(capsys, "m.fsm:3") == (2, "", "error: no check on line 3 of m.fsm\n"
                                               "hint: its checks are on lines 8, 9, 10\n")


def test_no_match_checks_nothing(spec: Path, capsys: pytest.CaptureFixture[str]) -> None:
    code, _out, err = check(capsys, "m.fsm", "-k", "receptive")
    assert code == 4 and "nothing was checked" in err


def test_a_file_that_is_no_spec_is_refused(spec: Path,
                                           capsys: pytest.CaptureFixture[str]) -> None:
    (spec / "README.md").write_text("# machine M {\n")
    assert check(capsys, "README.md") == (2, "", (
        "README.md: error: not a spec: fsmcheck checks .fsm, .kiss2, .dot, .scxml files\n"
        "hint: name the .fsm files, or a directory to check every *.fsm below it\n"))


def test_color_always(spec: Path, capsys: pytest.CaptureFixture[str]) -> None:
    _code, out, _ = check(capsys, "m.fsm:10", "--color", "always")
    assert out == ("m.fsm:10: M: check deterministic ... \x1b[32mholds\x1b[0m\n"
                   "1 check: \x1b[32m1 hold\x1b[0m, 0 fail, 0 unknown\n")
    _code, out, _ = check(capsys, "m.fsm:9", "--color=always")
    assert "... \x1b[31mFAILS\x1b[0m\n" in out and "\x1b[31m1 fail\x1b[0m" in out
    _code, _out, err = check(capsys, "nothing.fsm", "--color", "always")
    assert err == "nothing.fsm: \x1b[31merror:\x1b[0m no such file or directory\n"


def test_no_color_into_a_pipe(spec: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert "\x1b" not in check(capsys, "m.fsm")[1]  # auto: capsys is no terminal


class FakeTerminal(io.StringIO):
    def isatty(self) -> bool:
        return True


@pytest.mark.parametrize(("color", "no_color", "painted"), [
    ("auto", None, True), ("auto", "1", False), ("never", None, False),
    ("always", "1", True)])
def test_auto_colors_a_terminal_unless_no_color(monkeypatch: pytest.MonkeyPatch, color: str,
                                                no_color: str | None, painted: bool) -> None:
    if no_color is None:
        monkeypatch.delenv("NO_COLOR", raising=False)
    else:
        monkeypatch.setenv("NO_COLOR", no_color)
    tty = FakeTerminal()
    terminal.configure(color)
    terminal.paint(terminal.VisibleText(tty), "FAILS", "red")
    assert tty.getvalue() == ("\x1b[31mFAILS\x1b[0m" if painted else "FAILS")
    terminal.configure()


def test_progress_is_one_line_on_a_terminal(monkeypatch: pytest.MonkeyPatch) -> None:
    tty = FakeTerminal()
    monkeypatch.setattr("sys.stderr", terminal.VisibleText(tty))
    terminal.configure()
    terminal.progress("exploring: 10 states")
    terminal.progress("exploring: 20 states")
    print("done", file=__import__("sys").stderr)
    assert tty.getvalue() == ("\rexploring: 10 states\x1b[K\rexploring: 20 states\x1b[K"
                              "\r\x1b[Kdone\n")


def test_progress_scrolls_in_a_log(monkeypatch: pytest.MonkeyPatch) -> None:
    log = io.StringIO()
    monkeypatch.setattr("sys.stderr", terminal.VisibleText(log))
    terminal.configure()
    terminal.progress("exploring: 10 states")
    terminal.progress("exploring: 20 states\x1b")
    assert log.getvalue() == "exploring: 10 states\nexploring: 20 states\\u001b\n"
    terminal.configure(verbosity=-1)
    terminal.progress("exploring: 30 states")
    assert log.getvalue().count("\n") == 2
    terminal.configure()


def test_progress_lines_leave_out_what_the_work_did_not_say(
        monkeypatch: pytest.MonkeyPatch) -> None:
    from fsmcheck.cli.limits import print_progress

    log = io.StringIO()
    monkeypatch.setattr("sys.stderr", terminal.VisibleText(log))
    terminal.configure()
    print_progress(2_000_000, 41, 2.0)
    print_progress(2_000_000, None, 2.0)
    print_progress(None, 7, 3.0)
    print_progress(None, None, 12.4)
    assert log.getvalue().splitlines() == [
        "fsmcheck: exploring: 2,000,000 states, depth 41, 1,000,000 states/s",
        "fsmcheck: exploring: 2,000,000 states, 1,000,000 states/s",
        "fsmcheck: working: depth 7, 3 s",
        "fsmcheck: working: 12 s"]
