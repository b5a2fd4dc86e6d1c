"""SCXML import (fsmcheck/importers/scxml.py): the W3C run-to-completion meaning on small
charts worked out by hand, safety (no DTD, no entity, no code), refusals with the element
and its position, the round trip with `fsmcheck export --format scxml`, and the itemis
CREATE corpus with its report."""

from __future__ import annotations

import importlib.util
from pathlib import Path

import pytest

from fsmcheck.analyses.bisimulation import check_equivalent
from fsmcheck.analyses.determinacy import check_deterministic
from fsmcheck.analyses.simulate import is_trace, run
from fsmcheck.cli.main import main
from fsmcheck.errors import FsmError, Source
from fsmcheck.export.scxml import to_scxml
from fsmcheck.importers.scxml import load_scxml
from fsmcheck.lang.loader import load_file
from fsmcheck.model.signals import split

from ..export.machines import spec_machines

ROOT = Path(__file__).resolve().parents[2]
CORPORA = next((p for p in (ROOT.parent / "shared" / "corpora",
                            Path("/work/shared/corpora")) if (p / "scxml-itemis").is_dir()),
               ROOT.parent / "shared" / "corpora")
ITEMIS = sorted((CORPORA / "scxml-itemis").glob("*/*.scxml"))
needs_corpus = pytest.mark.skipif(not ITEMIS, reason="the scxml-itemis corpus is missing")

HEAD = '<scxml xmlns="http://www.w3.org/2005/07/scxml" version="1.0" name="C">'


def chart(body: str) -> str:
    return f'<?xml version="1.0"?>\n{HEAD}\n{body}\n</scxml>\n'


def steps(text: str, events: list[str | None]) -> list[tuple[str, set[str]]]:
    m = load_scxml(Source("c.scxml", text))
    xs = [frozenset({f"event={e}"}) if e else frozenset() for e in events]
    trace = run(m, xs)
    assert is_trace(m, trace) is None
    return [(s.state, set(s.output)) for s in trace.steps] + [(trace.final, set())]


def test_raised_events_and_eventless_transitions_run_to_completion() -> None:
    # On `go`, A -> B raises `ping`; in the same reaction the parallel region sees it,
    # and B's eventless transition goes on to C.
    text = chart("""
  <parallel id="P">
    <state id="R1" initial="A">
      <state id="A"><transition event="go" target="B"><raise event="ping"/></transition></state>
      <state id="B"><transition target="C"/></state>
      <state id="C"/>
    </state>
    <state id="R2" initial="X">
      <state id="X"><transition event="ping" target="Y"/></state>
      <state id="Y"/>
    </state>
  </parallel>""")
    assert steps(text, ["go", None]) == [
        ("P.{R1.A, R2.X}", {"ping"}), ("P.{R1.C, R2.Y}", set()), ("P.{R1.C, R2.Y}", set())]


HISTORY = """
  <state id="top" initial="S">
    <state id="S" initial="H">
      <history id="H" type="KIND"><transition target="S1"/></history>
      <state id="S1" initial="a">
        <state id="a"><transition event="t" target="b"/></state>
        <state id="b"/>
      </state>
      <state id="S2"/>
      <transition event="out" target="O"/>
    </state>
    <state id="O"><transition event="back" target="S"/></state>
  </state>"""


def test_shallow_history_resets_below_the_remembered_child_and_deep_does_not() -> None:
    events: list[str | None] = ["t", "out", "back"]
    shallow = steps(chart(HISTORY.replace("KIND", "shallow")), events)
    deep = steps(chart(HISTORY.replace("KIND", "deep")), events)
    assert shallow[-1][0] == "top.S.S1.a H(H: S1)"
    assert deep[-1][0] == "top.S.S1.b H(H: b)"


def test_guards_and_data_with_entry_actions() -> None:
    text = chart("""
  <datamodel><data id="n" expr="0"/></datamodel>
  <state id="A">
    <transition event="e" cond="n &lt; 2" target="A">
      <assign location="n" expr="n + 1"/></transition>
    <transition event="e" cond="n === 2" target="B"/>
  </state>
  <state id="B"><onentry><send event="done" target="#_parent"/></onentry></state>""")
    assert steps(text, ["e", "e", "e"]) == [
        ("A [n=0]", set()), ("A [n=1]", set()), ("A [n=2]", {"done"}), ("B [n=2]", set())]


@pytest.mark.parametrize(("body", "where", "message"), [
    ('<state id="A"><onentry><script>x = 1</script></onentry></state>', (3, 24),
     "<script>: this element is outside the SCXML subset"),
    ('<state id="A"><transition event="e" cond="alert(1)" target="A"/></state>', (3, 15),
     "<transition>: cond: unexpected '('"),
    ('<state id="A"><invoke src="x"/></state>', (3, 15), "<invoke>: this element is outside"),
    ('<state id="A"><onentry><send event="t" delay="1s"/></onentry></state>', (3, 24),
     "<send>: the attribute 'delay' is outside the subset"),
    ('<state id="A"><transition event="e" target="Nowhere"/></state>', (3, 1),
     "<state>: unknown target 'Nowhere'"),
])
def test_outside_the_subset_is_refused_with_the_element_and_its_position(
        body: str, where: tuple[int, int], message: str) -> None:
    with pytest.raises(FsmError) as info:
        load_scxml(Source("c.scxml", chart(body)))
    d = info.value.diagnostics[0]
    assert d.span is not None and (d.span.line, d.span.column) == where
    assert d.message.startswith(message), d.message
    assert "^" in d.render()


@pytest.mark.parametrize("prolog", [
    '<!DOCTYPE scxml [<!ENTITY big "x">]>',
    '<!DOCTYPE scxml SYSTEM "file:///etc/passwd">',
])
def test_document_types_and_entities_are_refused_before_anything_is_read(prolog: str) -> None:
    text = f'<?xml version="1.0"?>\n{prolog}\n{HEAD}<state id="A"/></scxml>'
    with pytest.raises(FsmError) as info:
        load_scxml(Source("c.scxml", text))
    assert "document type declaration" in info.value.diagnostics[0].message


def test_the_export_reads_back_as_the_same_machine() -> None:
    # SCXML takes the first enabled transition: only a deterministic machine keeps its
    # meaning in the export (fsmcheck/export/scxml.py says so in the file).
    # Enumerated signals travel as strings in the event data, outside the subset read.
    machines = [m for m in spec_machines() if check_deterministic(m).status == "holds"
                and not any(split(x) for x in (*m.inputs, *m.outputs))]
    assert len(machines) >= 4
    for m in machines:
        back = load_scxml(Source(f"{m.name}.scxml", to_scxml(m)), m.name)
        assert set(back.inputs) == set(m.inputs)
        assert check_equivalent(m, back).status == "holds", m.name


def test_cli_and_import(tmp_path: Path, capsys: pytest.CaptureFixture[str],
                        monkeypatch: pytest.MonkeyPatch) -> None:
    (tmp_path / "light.scxml").write_text(chart("""
  <state id="off"><transition event="push" target="on">
    <send event="lit" target="#_parent"/></transition></state>
  <state id="on"><transition event="push" target="off"/></state>"""))
    (tmp_path / "uses.fsm").write_text('import "light.scxml"\n'
                                       "machine Same {\n input event : {push}\n output lit\n"
                                       " initial off\n off -> on when event == push / lit\n"
                                       " off -> off else\n on -> off when event == push\n"
                                       " on -> on else\n check equivalent light\n}\n")
    monkeypatch.chdir(tmp_path)
    capsys.readouterr()
    assert main(["check", "light.scxml", "uses.fsm"]) == 0
    out = capsys.readouterr().out
    assert "Same: check equivalent light ... holds" in out
    (tmp_path / "bad.scxml").write_text(chart('<state id="A"><foo/></state>'))
    assert main(["check", "bad.scxml"]) == 2
    err = capsys.readouterr().err
    assert err.startswith("bad.scxml:3:15: error: <foo>: this element is outside"), err
    assert "Traceback" not in err
    assert load_file(tmp_path / "uses.fsm").machine("light").states == ("off", "on")


def _report_module() -> object:
    spec = importlib.util.spec_from_file_location("make_scxml_report",
                                                  ROOT / "docs" / "make_scxml_report.py")
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


@needs_corpus
def test_the_corpus_imports_or_is_refused_and_the_report_is_current() -> None:
    fresh: str = _report_module().render_report(CORPORA)  # type: ignore[attr-defined]
    committed = (ROOT / "docs" / "scxml-report.md").read_text(encoding="utf-8")
    assert fresh == committed, "docs/scxml-report.md is stale: python docs/make_scxml_report.py"
    rows = [ln for ln in fresh.splitlines() if ln.startswith("| ") and ".scxml" in ln]
    assert len(rows) == len(ITEMIS) == 49
    imported = [r for r in rows if "| imports |" in r]
    refused = [r for r in rows if "| refused |" in r]
    assert len(imported) + len(refused) == 49 and len(imported) >= 5
    for r in refused:  # the position and the element named
        cells = [c.strip() for c in r.strip("|").split(" | ")]
        assert cells[2].replace(":", "").isdigit() and cells[3].startswith("<"), r
    assert "| ShallowHistory/ShallowHistory.scxml | imports |" in fresh
    assert "StateTimeTriggerAfter.scxml | refused | 13:5 | <send>: the attribute 'delay'" in fresh
