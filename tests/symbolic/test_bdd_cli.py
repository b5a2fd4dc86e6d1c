"""``fsmcheck check --engine bdd``: exit codes, the BDD statistics in JSON, the node
limit, and a usage error for a bad ``--max-nodes``."""

from __future__ import annotations

import json

import pytest

from fsmcheck.cli.main import main


def test_json_carries_the_bdd_statistics(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["check", "specs/intersection.fsm", "--engine", "bdd", "--format",
                 "json"]) == 0
    results = json.loads(capsys.readouterr().out)["results"]
    never = next(r for r in results if r["check"] == "never sigG && pedG")
    stats = never["statistics"]
    assert stats["engine"] == "bdd" and stats["states"] == 16 and stats["depth"] == 15
    assert stats["peak_nodes"] > 0 and stats["reorderings"] >= 0
    reached = next(r for r in results if r["check"] == "reachable CycleMonitor.done")
    assert reached["status"] == "holds" and len(reached["counterexample"]["steps"]) == 8


def test_failures_and_the_node_limit(capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["check", "examples/temporal_light.fsm", "--engine", "bdd"]) == 1
    out = capsys.readouterr().out
    assert "the loop starts again at step" in out and "3 fail" in out
    assert main(["check", "specs/liveness.fsm", "--engine", "bdd", "--max-nodes", "5"]) == 3
    assert "the BDD node limit (--max-nodes)" in capsys.readouterr().out
    assert main(["check", "specs/liveness.fsm", "--engine", "bdd", "--max-nodes", "0"]) == 2
    assert "--max-nodes must be at least 1" in capsys.readouterr().err
