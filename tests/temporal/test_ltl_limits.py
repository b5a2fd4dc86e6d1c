"""LTL under limits: ``--max-states``, ``--timeout`` and ``--max-memory`` end the product
search (per state and a frontier at a time) and the automaton construction with the
verdict unknown, exit code 3 and the size reached; progress is reported."""

from __future__ import annotations

import re
import time
from pathlib import Path

import pytest

from fsmcheck.engine.limits import Limits, resident_memory
from fsmcheck.lang import formula as T
from fsmcheck.temporal.ltl import check_ltl

from ..cli.console import fsmcheck
from ..compose.helpers import lights, lights_text

LIVENESS = T.parse("G (l1.yellow -> (l1.yellow U l1.red))")  # holds: the whole product
SAFETY = T.parse("G (l1.yellow -> (l1.yellow W l1.red))")
SYSTEM = lights(3, 6).systems["Lights"]  # 5,832 states; about 15,000 product states


def product_states(message: str) -> int:
    found = re.search(r"after ([\d,]+) product states", message)
    assert found, message
    return int(found.group(1).replace(",", ""))


@pytest.mark.parametrize("formula", [LIVENESS, SAFETY])
@pytest.mark.parametrize("vector", [False, True])
def test_the_state_limit_stops_the_product_near_it(formula: T.Formula, vector: bool) -> None:
    complete = check_ltl(SYSTEM, formula, vector=vector)
    assert complete.status == "holds"
    r = check_ltl(SYSTEM, formula, limits=Limits(max_states=3000), vector=vector)
    assert r.status == "unknown" and "stopped at the state limit (--max-states)" in r.message
    # it stops after the state whose successors reach the limit: a few more at most
    assert 3000 <= product_states(r.message) <= 3010


def test_the_limit_is_the_same_whichever_expansion_ran() -> None:
    a = check_ltl(SYSTEM, LIVENESS, limits=Limits(max_states=4321), vector=False)
    b = check_ltl(SYSTEM, LIVENESS, limits=Limits(max_states=4321), vector=True)
    assert a.message == b.message


def test_the_time_limit_stops_a_large_product_within_it() -> None:
    """Within a second of the limit (the issue's bound), numpy and scipy loaded."""
    big = lights(4, 8).systems["Lights"]  # 884,736 product states
    check_ltl(SYSTEM, LIVENESS, vector=True)  # loads numpy and scipy
    start = time.monotonic()
    r = check_ltl(big, LIVENESS, limits=Limits(timeout=0.3))
    assert time.monotonic() - start < 1.3
    assert r.status == "unknown" and "stopped at the time limit (--timeout)" in r.message
    # in the product, or before its cycles when they would not fit in the time left
    assert 0 < product_states(r.message) <= 884_736


@pytest.mark.parametrize("vector", [False, True])
def test_the_memory_limit_stops_the_product(vector: bool) -> None:
    """The limit is the process's resident memory: 8 MB more than it holds now is far
    less than the product of lights 4 8 needs."""
    big = lights(4, 8).systems["Lights"]
    limit = resident_memory() + (8 << 20)
    r = check_ltl(big, LIVENESS, limits=Limits(max_memory=limit), vector=vector)
    assert r.status == "unknown" and "stopped at the memory limit (--max-memory)" in r.message
    assert product_states(r.message) < 884_736
    assert r.statistics is not None and r.statistics["limit"] == "max-memory"
    # what one frontier step allocates before the next reading (seen: 18 MB, in a busy
    # pytest-xdist worker)
    assert r.statistics["resident_memory"] < limit + (32 << 20)


def test_progress_is_reported_while_the_product_grows() -> None:
    seen: list[int] = []
    r = check_ltl(SYSTEM, LIVENESS, limits=Limits(progress=lambda n, d, s: seen.append(n),
                                                   progress_every=0.0))
    assert r.status == "holds" and len(seen) >= 2 and seen == sorted(seen)


BLOWUP = T.parse(" || ".join(f"F G p{i}" for i in range(8)))  # its negation: 512 nodes, slow


def test_a_large_automaton_is_stopped_at_the_state_limit() -> None:
    machine = load_word()
    r = check_ltl(machine, BLOWUP, limits=Limits(max_states=50))
    assert r.status == "unknown"
    assert "the automaton of its negation was stopped at the state limit (--max-states) " \
           "after 50 nodes" in r.message


def test_a_large_automaton_is_stopped_at_the_time_limit() -> None:
    start = time.monotonic()
    r = check_ltl(load_word(), BLOWUP, limits=Limits(timeout=0.5))
    assert time.monotonic() - start < 1.5
    assert r.status == "unknown" and "stopped at the time limit (--timeout)" in r.message
    assert re.search(r"after [\d,]+ nodes \([\d,]+ partial nodes still to expand\)",
                     r.message)


def load_word() -> object:
    from fsmcheck.lang.loader import load_text

    names = ", ".join(f"p{i}" for i in range(8))
    return load_text(f"machine W {{\n    output {names}\n    initial s\n    s -> s / p0\n}}\n"
                     ).machine("W")


def test_the_command_line_exits_3_with_the_size_reached(tmp_path: Path) -> None:
    spec = tmp_path / "lights.fsm"
    spec.write_text(lights_text(3, 6).rstrip().rstrip("}")
                    + f"    check ltl {T.to_string(LIVENESS)}\n}}\n")
    proc = fsmcheck("check", str(spec), "--max-states", "2000")
    assert proc.returncode == 3, proc.stdout + proc.stderr
    assert "stopped at the state limit (--max-states) after 2,0" in proc.stdout
    assert re.search(r"product states, depth \d+, automaton of \d+ nodes", proc.stdout)
    proc = fsmcheck("check", str(spec))
    assert proc.returncode == 0 and "holds" in proc.stdout


def test_the_command_line_stops_a_large_automaton(tmp_path: Path) -> None:
    spec = tmp_path / "word.fsm"
    names = ", ".join(f"p{i}" for i in range(8))
    spec.write_text(f"machine W {{\n    output {names}\n    initial s\n    s -> s / p0\n"
                    f"    check ltl {T.to_string(BLOWUP)}\n}}\n")
    proc = fsmcheck("check", str(spec), "--timeout", "1")
    assert proc.returncode == 3, proc.stdout + proc.stderr
    assert "the automaton of its negation was stopped at the time limit" in proc.stdout


@pytest.mark.parametrize("order", ["Wide, Toggle", "Toggle, Wide"])
def test_a_product_too_wide_for_its_keys_numbers_its_states(order: str) -> None:
    """A counter of 2^62 values (it stops at 3) beside a toggle: a packed state times the
    automaton's nodes does not fit the product's int64 keys, so the states are numbered
    as they are met (it was an OverflowError, then 'unknown'; token lights 16, 675
    reachable states, stopped there). The verdicts are those of the model: ``y`` is
    emitted at most three times, ``t`` every other reaction; the lasso replays."""
    from fsmcheck.analyses.statespace import replayed
    from fsmcheck.lang.loader import load_text

    spec = load_text(
        "machine Wide {\n input a\n output y\n var x : 0..4611686018427387904 = 0\n"
        " initial s\n s -> s when a && x < 3 / y do x := x + 1\n s -> s else\n}\n"
        "machine Toggle {\n output t\n initial p\n p -> q / t\n q -> p\n}\n"
        f"system S {{\n compose {order}\n}}\n")
    system = spec.machine("S")
    for vector in (None, True):
        r = check_ltl(system, T.parse("G F y"), vector=vector)
        assert r.status == "fails", r.message
        assert r.counterexample is not None and r.counterexample.loop_start is not None
        replayed(system, r.counterexample)
        for holding in ("F G !y", "G F t"):
            r = check_ltl(system, T.parse(holding), vector=vector)
            assert r.status == "holds", (holding, r.message)
