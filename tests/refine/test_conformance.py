"""Conformance of recorded logs: CSV and JSON lines, streamed."""

from __future__ import annotations

import json
from collections.abc import Iterator
from pathlib import Path

import pytest

from fsmcheck.analyses.conformance import check_conformance, read_log
from fsmcheck.errors import FsmUsageError
from fsmcheck.lang.loader import load_file, load_text
from fsmcheck.model.machine import Machine, Symbol

from ..conftest import SPECS

# Example 1.10's inputs; Example 1.11: both output sequences are possible for LightOrder.
INPUTS = [{"timeR"}, {"timeR", "isCar"}, set(), {"timeG"}, {"timeY"}, set()]
OUT_1 = [{"sigR"}, {"sigG"}, {"sigG"}, {"sigY"}, {"sigR"}, {"sigR"}]
OUT_2 = [{"sigR"}, {"sigR"}, {"sigR"}, {"sigG"}, {"sigG"}, {"sigG"}]


def _lo() -> Machine:
    return load_file(SPECS / "light_order.fsm").machine("LightOrder")


def _tl() -> Machine:
    return load_file(SPECS / "traffic_light.fsm").machine("TrafficLight")


def _write_csv(path: Path, m: Machine, rows: list[tuple[set[str], set[str]]]) -> None:
    names = [*m.inputs, *m.outputs]
    lines = [",".join(names)]
    for x, y in rows:
        lines.append(",".join("1" if n in x or n in y else "0" for n in names))
    path.write_text("\n".join(lines) + "\n")


def test_example_1_11_both_output_sequences_conform(tmp_path: Path) -> None:
    for outs in (OUT_1, OUT_2):
        log = tmp_path / "log.csv"
        _write_csv(log, _lo(), list(zip(INPUTS, outs, strict=True)))
        r = check_conformance(_lo(), read_log(_lo(), str(log)))
        assert r.holds and r.reactions == 6


def test_first_unmatched_reaction_and_states_before(tmp_path: Path) -> None:
    log = tmp_path / "log.jsonl"
    rows = list(zip(INPUTS, OUT_2, strict=True))
    log.write_text("".join(json.dumps({"input": sorted(x), "output": sorted(y)}) + "\n"
                           for x, y in rows))
    r = check_conformance(_tl(), read_log(_tl(), str(log)))
    # TrafficLight turns green on {timeR, isCar}: the recorded sigR there cannot be.
    assert r.status == "fails"
    assert r.failing_index == 1 and r.failing_line == 2
    assert r.states_before == ("red",)
    assert r.reaction == (frozenset({"timeR", "isCar"}), frozenset({"sigR"}))


def test_nondeterministic_spec_tracks_a_set(tmp_path: Path) -> None:
    log = [(frozenset(x), frozenset(y)) for x, y in
           [(set(), {"sigR"}), (set(), {"sigG"}), (set(), {"sigR"})]]
    r = check_conformance(_lo(), log)
    assert r.status == "fails" and r.failing_index == 2 and r.states_before == ("green",)


def test_variables_are_tracked(tmp_path: Path) -> None:
    env = load_text("""
machine Env {
    output tick
    var n : 0..2 = 0
    initial run
    run -> run when n == 2 / tick do n := 0
    run -> run else do n := n + 1
}""").machine("Env")
    ok = [(frozenset(), frozenset()), (frozenset(), frozenset()), (frozenset(),
                                                                  frozenset({"tick"}))]
    assert check_conformance(env, ok).holds
    r = check_conformance(env, ok[:1] + ok[2:])
    assert r.status == "fails" and r.states_before == ("run with n=1",)


def test_a_long_log_streams() -> None:
    tl = _tl()

    def endless(n: int) -> Iterator[tuple[Symbol, Symbol]]:
        for _ in range(n):
            yield frozenset(), frozenset({"sigR"})

    r = check_conformance(tl, endless(20_000))
    assert r.holds and r.reactions == 20_000 and r.final_states == ("red",)


@pytest.mark.parametrize(("text", "message"), [
    ("timeR,timeG,timeY,isCar,sigR,sigG\n", "no column for signal 'sigY'"),
    ("timeR,timeG,timeY,isCar,sigR,sigG,sigY,sigQ\n", "column 'sigQ' is not a signal"),
    ("timeR,timeG,timeY,isCar,sigR,sigG,sigY\n0,0,0,0,1,0,2\n", "cell '2' for sigY"),
    ("timeR,timeG,timeY,isCar,sigR,sigG,sigY\n0,0,0\n", "3 cells, but the header has 7"),
    ('{"input": ["timeR"], "output": ["sigX"]}\n', "'sigX' is not an output"),
    ('{"input": ["sigR"], "output": []}\n', "'sigR' is not an input"),
    ('{"input": "timeR"}\n', "'input' must be a list"),
    ("\n\n{not json\n", ":3: not JSON"),
])
def test_bad_logs_get_a_line_and_a_reason(tmp_path: Path, text: str, message: str) -> None:
    log = tmp_path / "bad.log"
    log.write_text(text)
    with pytest.raises(FsmUsageError, match=message.replace("(", r"\(")):
        check_conformance(_tl(), read_log(_tl(), str(log)))


def test_ignored_columns(tmp_path: Path) -> None:
    log = tmp_path / "log.csv"
    log.write_text("time,timeR,timeG,timeY,isCar,sigR,sigG,sigY\n17,0,0,0,0,1,0,0\n")
    assert check_conformance(_tl(), read_log(_tl(), str(log), ["time"])).holds
