"""``fsmcheck check --engine bdd``: exit codes, the BDD statistics in JSON, the node
limit, and a usage error for a bad ``--max-nodes``."""

from __future__ import annotations

import json
from pathlib import Path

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


def test_info_counts_exactly_beyond_a_double(tmp_path: Path,
                                             capsys: pytest.CaptureFixture[str]) -> None:
    """``info --engine bdd``: sixty members with a flag each, set from an input of its
    own, reach 2^60 states after one reaction, each with 2^60 reactions: 2^120, counted
    in Python's integers past the 2^52 where CUDD's double stops being exact. The JSON
    has the manager's figures, and the text says the same."""
    members = ", ".join(f"m{k} = Flag(i -> i{k})" for k in range(60))
    spec = tmp_path / "flags.fsm"
    spec.write_text("machine Flag {\n    input i\n    var f : bool = false\n    initial s\n"
                    f"    s -> s do f := i\n}}\nsystem Flags {{\n    compose {members}\n}}\n")
    assert main(["info", str(spec), "Flags", "--engine", "bdd", "--format", "json"]) == 0
    info = json.loads(capsys.readouterr().out)
    assert info["reachable"] == 2 ** 60 and info["diameter"] == 1 and info["complete"]
    assert info["transitions"] == 2 ** 120 and info["range_violations"] == 0
    assert info["bdd"]["backend"] in ("cudd", "autoref") and info["bdd"]["peak_nodes"] > 0
    assert main(["info", str(spec), "Flags", "--engine", "bdd"]) == 0
    assert f"reachable:   {2 ** 60:,} states" in capsys.readouterr().out
