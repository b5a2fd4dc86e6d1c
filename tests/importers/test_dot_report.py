"""docs/dot-report.md is what docs/make_dot_report.py writes today."""

from __future__ import annotations

import importlib.util
from pathlib import Path

from .test_dot import WIKI, needs_corpus

ROOT = Path(__file__).resolve().parents[2]


@needs_corpus
def test_the_committed_dot_report_is_current() -> None:
    spec = importlib.util.spec_from_file_location("make_dot_report",
                                                  ROOT / "docs" / "make_dot_report.py")
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    fresh = module.render_report(WIKI.parent)
    committed = (ROOT / "docs" / "dot-report.md").read_text(encoding="utf-8")
    assert fresh == committed, "docs/dot-report.md is stale: run python docs/make_dot_report.py"
    assert fresh.count("\n| ") == 159 + 33 + 3  # a row per model, two family rows, header
    assert "**192** models load (9 dfa, 178 mealy, 5 moore)" in fresh
    assert ("| TCP/TCP_Linux_Client.dot | TCP_Linux_Client | mealy | 15 | 150 | 10 | 11 | "
            "yes | yes |") in fresh
    assert "| onfsm_1.dot | onfsm_1 | mealy | 3 | 8 | 2 | 3 | no: 2 overlaps;" in fresh
    partial = [ln for ln in fresh.splitlines()
               if ln.startswith(("| Xray_system_PCS/", "| FromRhapsodyToDezyne/model2"))]
    assert len(partial) == 7 and all("| no: " in ln for ln in partial)
    assert "- MQTT: `VerneMQ__simple` = `emqtt__simple` = `mosquitto__mosquitto`" in fresh
