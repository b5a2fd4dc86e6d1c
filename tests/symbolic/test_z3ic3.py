"""IC3's abstraction refinement (:mod:`fsmcheck.compile.z3ic3`) on the token lights of
``benchmarks/bench_temporal.py``, small enough to check exactly."""

from __future__ import annotations

import importlib.util
from pathlib import Path
from types import ModuleType
from typing import Any

import z3

from fsmcheck.analyses.invariants import check_never
from fsmcheck.compile import z3ic3 as ic3
from fsmcheck.compile.z3system import Encoding
from fsmcheck.lang.loader import load_text
from fsmcheck.model import expr as E


def _bench() -> ModuleType:
    path = Path(__file__).resolve().parents[2] / "benchmarks" / "bench_temporal.py"
    spec = importlib.util.spec_from_file_location("bench_temporal", path)
    assert spec is not None and spec.loader is not None
    bench = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(bench)
    return bench


def _two_green(n: int) -> E.Expr:
    return E.disj(*(E.And((E.InState("green", f"l{i}"), E.InState("green", f"l{j}")))
                    for i in range(n) for j in range(i + 1, n)))


def _bad_of(enc: Encoding, g: E.Expr) -> Any:
    return lambda s, x, t: enc.prop(g, s, None)


def _refutes(enc: Encoding, bad: Any, depth: int, kept: set[int]) -> bool:
    """Whether no path of ``depth`` reactions reaches ``bad`` when only the constants
    ``kept`` follow the system (the others are free at every step)."""
    frames = [enc.frame(f"r!s{d}") for d in range(depth + 1)]
    sol = z3.Solver()
    sol.add(enc.valid(frames[0]))
    sol.add(*(part for i, part in enumerate(enc.init_parts(frames[0])) if i in kept))
    for d in range(depth):
        sol.add(ic3._abstract_step(enc, frames[d], enc.reaction(f"r!x{d}"), frames[d + 1],
                                   kept))
    sol.add(bad(frames[depth], enc.reaction("r!bx"), enc.frame("r!bt")))
    return bool(sol.check() == z3.unsat)


def test_refinement_keeps_what_either_order_of_sizes_needs() -> None:
    # 4 lights, timers and counter 0..2: the scheduler's turn (4 values) and its phase
    # (3 values) each refute the first spurious path on their own; a greedy pass that
    # drops the most-valued constants first keeps only the phase, one that drops the
    # fewest-valued first keeps only the turn; the refinement keeps both
    n = 4
    system = load_text(_bench().token_lights_text(n, 3), "<token lights>").systems["Lights"]
    enc = Encoding(system)
    g = _two_green(n)
    bad = _bad_of(enc, g)
    names = [str(v).split("!")[-1] for v in enc.frame("n").flat()]
    clock = ic3._Clock(None)
    s, x, t = enc.frame("q!s"), enc.reaction("q!x"), enc.frame("q!t")
    index = {str(v): i for i, v in enumerate(s.flat())}
    visible = frozenset(index[c] for c in ic3._constants(bad(s, x, t)) if c in index)
    depth = ic3._short_violation(enc, bad, clock, visible, ic3.SHORT_DEPTH)
    assert depth is not None and not _refutes(enc, bad, depth, set(visible))
    needed = ic3._concretise(enc, bad, depth, clock, visible)
    assert needed is not None and visible <= needed
    assert _refutes(enc, bad, depth, needed)
    kept = {names[i] for i in needed - visible}
    assert {"turn", "phase"} <= kept, kept
    for one in ("turn", "phase"):
        assert _refutes(enc, bad, depth, set(visible) | {names.index(one)})
    assert "c" not in kept  # the counter refutes nothing the two do not


def test_token_lights_proved_and_mutant_found() -> None:
    bench = _bench()
    n = 4
    for mutant, expected in ((False, "unreachable"), (True, "reachable")):
        system = load_text(bench.token_lights_text(n, 3, mutant),
                           "<token lights>").systems["Lights"]
        enc = Encoding(system)
        g = _two_green(n)
        verdict, how = ic3.prove(enc, _bad_of(enc, g), None)
        assert verdict == expected, how
        assert check_never(system, g).status == ("holds" if not mutant else "fails")
        if not mutant:
            assert "verified" in how
