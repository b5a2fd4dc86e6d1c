"""The pytest plugin, run inside pytest by pytester."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

from fsmcheck import checks
from fsmcheck.lang.loader import Spec
from fsmcheck.lang.lower import CheckSpec
from fsmcheck.model.trace import Step, Trace
from fsmcheck.results import CheckResult

pytest_plugins = ["pytester"]

ROOT = Path(__file__).resolve().parents[2]

GOOD = """machine Toggle {
    input t
    output on
    initial off
    off -> lit when t / on
    off -> off else
    lit -> off
    check deterministic
    check receptive
}
"""

BAD = """machine Broken {
    input a, b
    initial s
    s -> s when a
    s -> s when a || b
    check deterministic
    check receptive
}
"""


def test_checks_become_items_named_after_subject_and_check(pytester: pytest.Pytester) -> None:
    pytester.makefile(".fsm", good=GOOD)
    result = pytester.runpytest("--fsm", "-v")
    result.assert_outcomes(passed=2)
    result.stdout.fnmatch_lines(["*good.fsm::Toggle: check deterministic PASSED*",
                                 "*good.fsm::Toggle: check receptive PASSED*"])


def test_nothing_is_collected_without_the_option(pytester: pytest.Pytester) -> None:
    pytester.makefile(".fsm", good=GOOD)
    result = pytester.runpytest()
    assert result.ret == pytest.ExitCode.NO_TESTS_COLLECTED


def test_the_ini_option_enables_it(pytester: pytest.Pytester) -> None:
    pytester.makefile(".fsm", good=GOOD)
    pytester.makeini("[pytest]\nfsm_specs = true\n")
    pytester.runpytest().assert_outcomes(passed=2)


def test_a_failing_check_fails_with_its_witness(pytester: pytest.Pytester) -> None:
    pytester.makefile(".fsm", bad=BAD)
    result = pytester.runpytest("--fsm")
    result.assert_outcomes(failed=2)
    result.stdout.fnmatch_lines([
        "*bad.fsm:6: Broken: check deterministic fails",
        "Broken is not deterministic: overlapping guards in s",
        "    update(s, {a}) enables lines 4 and 5",
        "*bad.fsm:7: Broken: check receptive fails",
        "    update(s, absent) enables no transition",
    ])
    assert "Traceback" not in result.stdout.str()


def test_items_are_located_at_their_check_line(pytester: pytest.Pytester) -> None:
    pytester.makefile(".fsm", bad=BAD)
    reprec = pytester.inline_run("--fsm")
    reports = reprec.getreports("pytest_runtest_logreport")
    locations = sorted({r.location for r in reports})
    assert locations == [("bad.fsm", 5, "Broken: check deterministic"),
                         ("bad.fsm", 6, "Broken: check receptive")]


def test_a_counterexample_is_shown_as_a_trace_table(pytester: pytest.Pytester,
                                                     monkeypatch: pytest.MonkeyPatch) -> None:
    def fake_never(spec: Spec, check: CheckSpec) -> CheckResult:
        trace = Trace((Step("off", frozenset({"t"}), frozenset({"on"}), line=5),), "lit")
        return CheckResult("fails", "a reachable reaction satisfies on", (), trace)

    monkeypatch.setitem(checks._ANALYSES, "never", fake_never)
    pytester.makefile(".fsm", spec=GOOD.replace("check receptive", "check never on"))
    result = pytester.runpytest_inprocess("--fsm")
    result.assert_outcomes(passed=1, failed=1)
    result.stdout.fnmatch_lines(["*spec.fsm:9: Toggle: check never on fails",
                                 "a reachable reaction satisfies on",
                                 "    step  state  input  output",
                                 "    0     off    {t}    {on}",
                                 "    final state: lit"])


def test_an_unimplemented_check_fails(pytester: pytest.Pytester,
                                      monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.delitem(checks._ANALYSES, "receptive")
    pytester.makefile(".fsm", good=GOOD)
    result = pytester.runpytest_inprocess("--fsm")
    result.assert_outcomes(passed=1, failed=1)
    result.stdout.fnmatch_lines(["*'check receptive' is not implemented*"])


def test_an_undecided_check_fails(pytester: pytest.Pytester,
                                  monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setitem(checks._ANALYSES, "receptive",
                        lambda spec, check: CheckResult("unknown", "state limit reached"))
    pytester.makefile(".fsm", good=GOOD)
    result = pytester.runpytest_inprocess("--fsm")
    result.assert_outcomes(passed=1, failed=1)
    result.stdout.fnmatch_lines(["*check receptive could not be decided (unknown)",
                                 "state limit reached"])


def test_a_syntax_error_is_a_collection_error_with_the_diagnostic(
        pytester: pytest.Pytester) -> None:
    pytester.makefile(".fsm", typo="machine M {\n    initial a\n    a -> b when\n}\n",
                      good=GOOD)
    result = pytester.runpytest("--fsm")
    result.assert_outcomes(errors=1)
    result.stdout.fnmatch_lines(["*ERROR collecting typo.fsm*", "typo.fsm:3:*: error: *"])
    assert "Traceback" not in result.stdout.str()
    assert "^" in result.stdout.str()


def test_pytest_fsm_specs_runs_the_spec_checks() -> None:
    n_checks = sum(1 for f in (ROOT / "specs").glob("*.fsm")
                   for line in f.read_text().splitlines()
                   if line.strip().startswith("check "))
    r = subprocess.run([sys.executable, "-m", "pytest", "--fsm", "specs/", "-o", "addopts=", "-q",
                        "-p", "no:cacheprovider"], cwd=ROOT, capture_output=True, text=True,
                       timeout=300)
    assert r.returncode == 0, r.stdout + r.stderr
    assert f"{n_checks} passed" in r.stdout
