"""docs/kiss2-report.md is what docs/make_kiss2_report.py writes today."""

from __future__ import annotations

import importlib.util
from pathlib import Path

from .corpus import KISS2_DIR, needs_corpus

ROOT = Path(__file__).resolve().parents[2]


@needs_corpus
def test_the_committed_kiss2_report_is_current() -> None:
    spec = importlib.util.spec_from_file_location("make_kiss2_report",
                                                  ROOT / "docs" / "make_kiss2_report.py")
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    fresh = module.render_report(KISS2_DIR)
    committed = (ROOT / "docs" / "kiss2-report.md").read_text(encoding="utf-8")
    assert fresh == committed, "docs/kiss2-report.md is stale: run python docs/make_kiss2_report.py"
    assert "| bbara | 4/2 | 10 | 60 | 60 | yes | yes |" in fresh
    assert fresh.count("\n| ") == 53 + 1  # a row per file, and the header
