"""Where the KISS2 corpus is: ``../shared/corpora/kiss2`` beside the repository."""

from __future__ import annotations

from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
KISS2_DIR = next((p for p in (ROOT.parent / "shared" / "corpora" / "kiss2",
                              Path("/work/shared/corpora/kiss2")) if p.is_dir()),
                 ROOT.parent / "shared" / "corpora" / "kiss2")
KISS2_FILES = sorted(KISS2_DIR.glob("*.kiss2"))

needs_corpus = pytest.mark.skipif(not KISS2_FILES,
                                  reason=f"the KISS2 corpus is not at {KISS2_DIR}")
