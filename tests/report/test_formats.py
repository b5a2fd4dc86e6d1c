"""JUnit, SARIF (validated against the OASIS schema) and GitHub annotations."""

from __future__ import annotations

import json
import subprocess
import sys
import xml.etree.ElementTree as ET
from pathlib import Path

import jsonschema
import pytest

from fsmcheck.checks import CheckOutcome, NotImplementedCheck, run_checks
from fsmcheck.errors import Diagnostic, FsmError
from fsmcheck.lang.loader import load_file, load_text
from fsmcheck.model.trace import Step, Trace
from fsmcheck.report import FileReport, write_report
from fsmcheck.report.github import escape_data, escape_property
from fsmcheck.results import CheckResult

HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[1]
SCHEMA = json.loads((HERE / "sarif-schema-2.1.0.json").read_text())

BROKEN = """machine Broken {
    input a, b
    output x
    initial s
    s -> t when a / x
    s -> s when a || b
    t -> s when b
    check deterministic
    check receptive
    check never x
}
"""


def _report(path: str, text: str) -> FileReport:
    spec = load_text(text, path)
    items: list[CheckOutcome | FsmError] = []
    for item in run_checks(spec):
        items.append(item)
    return FileReport(path, spec, tuple(items))


def _with_counterexample(rep: FileReport) -> FileReport:
    """The outcome of 'check never x' with a counterexample, independent of which
    analysis decides 'never' in this version."""
    spec = rep.spec
    assert spec is not None
    check = next(c for c in spec.checks if c.kind == "never")
    trace = Trace((Step("s", frozenset({"a"}), frozenset({"x"}), line=5),), "t")
    outcome = CheckOutcome(check, "fails", "a reachable reaction satisfies x",
                           CheckResult("fails", "a reachable reaction satisfies x",
                                       counterexample=trace))

    def is_never(i: CheckOutcome | FsmError) -> bool:
        if isinstance(i, CheckOutcome):
            return i.check == check
        span = i.diagnostics[0].span if i.diagnostics else None
        return span is not None and span.line == check.line

    items = tuple(outcome if is_never(i) else i for i in rep.items)
    return FileReport(rep.path, spec, items)


def _load_error() -> FileReport:
    try:
        load_text("machine M {\n  initial a\n  a -> b when zz\n}\n", "bad.fsm")
    except FsmError as err:
        return FileReport("bad.fsm", None, (err,))
    raise AssertionError("the spec should not load")


REPORTS = [_with_counterexample(_report("broken.fsm", BROKEN)), _load_error()]


def test_junit_one_suite_per_file_one_case_per_check() -> None:
    root = ET.fromstring(write_report("junit", REPORTS))
    suites = root.findall("testsuite")
    assert [s.get("name") for s in suites] == ["broken.fsm", "bad.fsm"]
    cases = suites[0].findall("testcase")
    assert [c.get("name") for c in cases] == ["check deterministic", "check receptive",
                                              "check never x"]
    assert all(c.get("classname") == "Broken" for c in cases)
    det = cases[0].find("failure")
    assert det is not None and "update(s, {a}) enables lines 5 and 6" in (det.text or "")
    never = cases[2].find("failure")
    assert never is not None and "step  state  input  output" in (never.text or "")
    assert suites[0].get("failures") == "3" and suites[0].get("tests") == "3"
    err = suites[1].find("testcase/error")
    assert err is not None and err.get("type") == "fsmcheck/semantic-error"
    assert "bad.fsm:3:3" in (err.text or "") or "bad.fsm:3" in (err.text or "")
    assert root.get("failures") == "3" and root.get("errors") == "1"


def test_sarif_validates_against_the_schema() -> None:
    log = json.loads(write_report("sarif", REPORTS))
    jsonschema.validate(log, SCHEMA, cls=jsonschema.Draft4Validator)
    assert log["version"] == "2.1.0"
    run = log["runs"][0]
    ids = [r["id"] for r in run["tool"]["driver"]["rules"]]
    assert ids == sorted(ids) and "fsmcheck/deterministic" in ids
    by_rule = {r["ruleId"]: r for r in run["results"]}
    det = by_rule["fsmcheck/deterministic"]
    assert det["locations"][0]["physicalLocation"]["region"]["startLine"] == 8
    assert [loc["physicalLocation"]["region"]["startLine"]
            for loc in det["relatedLocations"]] == [5, 6]
    flow = by_rule["fsmcheck/never"]["codeFlows"][0]["threadFlows"][0]["locations"]
    assert flow[0]["location"]["physicalLocation"]["region"]["startLine"] == 5
    assert "input {a} gives {x}" in flow[0]["location"]["message"]["text"]
    assert by_rule["fsmcheck/semantic-error"]["level"] == "error"
    assert run["invocations"][0]["executionSuccessful"] is False


def test_sarif_rule_ids_name_negated_checks() -> None:
    rep = _report("n.fsm", "machine N {\n  initial s\n  s -> s\n  check not deterministic\n}\n")
    log = json.loads(write_report("sarif", [rep]))
    jsonschema.validate(log, SCHEMA, cls=jsonschema.Draft4Validator)
    assert [r["ruleId"] for r in log["runs"][0]["results"]] == ["fsmcheck/not-deterministic"]


def test_sarif_schema_rejects_a_broken_log() -> None:
    # The fixture is a real schema: a log without 'runs' or with a bad level fails it.
    with pytest.raises(jsonschema.ValidationError):
        jsonschema.validate({"version": "2.1.0"}, SCHEMA, cls=jsonschema.Draft4Validator)
    log = json.loads(write_report("sarif", REPORTS))
    log["runs"][0]["results"][0]["level"] = "fatal"
    with pytest.raises(jsonschema.ValidationError):
        jsonschema.validate(log, SCHEMA, cls=jsonschema.Draft4Validator)


def test_github_annotations() -> None:
    lines = write_report("github", REPORTS).splitlines()
    assert lines[0].startswith("::error file=broken.fsm,line=8,col=5,"
                               "title=fsmcheck/deterministic::Broken: check deterministic: ")
    assert "%0A" in lines[0] and "\n" not in lines[0]
    assert any(ln.startswith("::error file=bad.fsm,line=3,") for ln in lines)
    assert lines[-1] == "fsmcheck: 3 checks: 0 hold, 3 fail, 0 unknown; 1 errors"
    assert escape_data("a%b\r\n") == "a%25b%0D%0A"
    assert escape_property("x,y:z") == "x%2Cy%3Az"


def test_unknown_and_not_implemented_never_look_like_passes() -> None:
    spec = load_text(BROKEN, "broken.fsm")
    c = spec.checks[0]
    unknown = CheckOutcome(c, "unknown", "state limit reached", CheckResult("unknown", "x"))
    nie = NotImplementedCheck(Diagnostic("'check ltl' is not implemented", c.span))
    rep = FileReport("broken.fsm", spec, (unknown, nie))
    root = ET.fromstring(write_report("junit", [rep]))
    assert root.get("errors") == "2" and root.find(".//error") is not None
    assert write_report("github", [rep]).startswith("::warning file=broken.fsm,line=8")
    log = json.loads(write_report("sarif", [rep]))
    jsonschema.validate(log, SCHEMA, cls=jsonschema.Draft4Validator)
    assert {r["ruleId"] for r in log["runs"][0]["results"]} == {
        "fsmcheck/deterministic", "fsmcheck/not-implemented"}


@pytest.mark.parametrize("fmt", ["junit", "sarif", "github"])
def test_cli_formats_keep_exit_codes(fmt: str, tmp_path: Path) -> None:
    ok = subprocess.run([sys.executable, "-m", "fsmcheck", "check", "--format", fmt,
                         str(ROOT / "specs" / "traffic_light.fsm")], capture_output=True,
                        text=True)
    assert ok.returncode == 0, ok.stderr
    bad = tmp_path / "broken.fsm"
    bad.write_text(BROKEN.replace("    check never x\n", ""))
    r = subprocess.run([sys.executable, "-m", "fsmcheck", "check", "--format", fmt, str(bad)],
                       capture_output=True, text=True)
    assert r.returncode == 1, r.stderr
    if fmt == "sarif":
        jsonschema.validate(json.loads(r.stdout), SCHEMA, cls=jsonschema.Draft4Validator)
    elif fmt == "junit":
        assert ET.fromstring(r.stdout).get("failures") == "2"
    else:
        assert r.stdout.count("::error ") == 2


def test_cli_junit_reports_files_that_do_not_load(tmp_path: Path) -> None:
    bad = tmp_path / "typo.fsm"
    bad.write_text("machine M {\n  initial a\n  a -> b when zz\n}\n")
    r = subprocess.run([sys.executable, "-m", "fsmcheck", "check", "--format", "junit",
                        str(bad), str(ROOT / "specs" / "traffic_light.fsm")],
                       capture_output=True, text=True)
    assert r.returncode == 2
    root = ET.fromstring(r.stdout)
    assert root.get("errors") == "1" and len(root.findall("testsuite")) == 2
    assert load_file(ROOT / "specs" / "traffic_light.fsm").checks  # the other file ran
