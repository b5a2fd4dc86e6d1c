"""Benchmark "lights N K": N independent traffic-light controllers composed synchronously.

Each light has a mode (red, green, yellow) and a timer 0..K-1 that increments,
saturating at K-1, and resets to 0 on a mode change; it has its own isCar input.
red -> green when the timer is at K-1 and isCar; green -> yellow and yellow -> red when
the timer is at K-1. All start red with timer 0. The reachable state count must be
exactly (3K)^N: a cheap correctness check of the engine.

What is counted: fsmcheck's *transitions* are its reactions, one per reachable state,
input cube and reaction, where a cube is a partial assignment of the inputs (a light that
does not read its isCar this step leaves it free): (3K+1)^N in all, about 1.07 per state
at N=4, K=20. A tool that enumerates input symbols (SPIN on a Promela environment that
chooses every isCar on every step) counts one transition per state and input *symbol*:
2^N per state. So the script also prints fsmcheck's *symbol-transitions*, the input
symbols its reactions cover (a reaction on a cube with k inputs free covers 2^k), counted
in a second, untimed search of the same space (the same states and reactions), and
divided by the timed search's seconds: the like-for-like figure beside SPIN's
transitions/s. For lights it must be exactly (3K)^N * 2^N.

Run: ``python benchmarks/bench_lights.py [N K ...]`` (default: 3 8 and 4 12);
``--profile`` also profiles the timed search with pyinstrument (when installed) and
prints where the time goes.
"""

from __future__ import annotations

import importlib
import sys
import time
from typing import Any

from fsmcheck.engine.model import StateSpace
from fsmcheck.engine.search import explore
from fsmcheck.lang.loader import load_text


def lights_text(n: int, k: int) -> str:
    """The workload as ``.fsm`` text: machine ``Light`` and system ``Lights``."""
    top = k - 1
    light = f"""machine Light {{
    input  isCar
    output sigR, sigG, sigY
    var t : 0..{top} = 0
    initial red

    red    -> green  when t == {top} && isCar  / sigG do t := 0
    red    -> red    when t == {top} && !isCar / sigR
    red    -> red    when t < {top}            / sigR do t := t + 1
    green  -> yellow when t == {top}           / sigY do t := 0
    green  -> green  when t < {top}            / sigG do t := t + 1
    yellow -> red    when t == {top}           / sigR do t := 0
    yellow -> yellow when t < {top}            / sigY do t := t + 1
}}
"""
    members = ", ".join(
        f"l{i} = Light(isCar -> isCar{i}, sigR -> sigR{i}, sigG -> sigG{i}, sigY -> sigY{i})"
        for i in range(1, n + 1))
    return light + f"\nsystem Lights {{\n    compose {members}\n}}\n"


def symbol_transitions(space: StateSpace, states: int, transitions: int) -> int:
    """The input symbols covered by the reactions of a complete search of ``space``, by
    a second search that counts them (not timed); it must find the same search."""
    counted = explore(space, count_symbols=True)
    if counted.count != states or counted.transitions != transitions \
            or counted.symbol_transitions is None:
        raise SystemExit("the counting search differs from the timed one")
    return counted.symbol_transitions


def bench(n: int, k: int, profile: bool = False) -> None:
    importlib.import_module("numpy")  # its one-time import is start-up, not search
    spec = load_text(lights_text(n, k), f"<lights {n} {k}>")
    space = StateSpace(spec.systems["Lights"])
    profiler = _profiler() if profile else None
    if profiler is not None:
        profiler.start()
    start = time.perf_counter()
    search = explore(space)
    seconds = time.perf_counter() - start
    if profiler is not None:
        profiler.stop()
    expected = (3 * k) ** n
    status = "ok" if search.count == expected and search.complete else "WRONG"
    print(f"lights {n} {k}: {search.count:,} reachable states (expected {expected:,}: "
          f"{status}), {search.transitions:,} transitions, depth {search.depth}, "
          f"{seconds:.2f} s, {search.count / seconds:,.0f} states/s, "
          f"{search.transitions / seconds:,.0f} transitions/s")
    if status != "ok":
        raise SystemExit(1)
    sym = symbol_transitions(space, search.count, search.transitions)
    sym_status = "ok" if sym == expected * 2 ** n else "WRONG"
    print(f"  transitions = reactions on input cubes ({search.transitions / search.count:.2f}"
          f" per state); symbol-transitions = input symbols they cover: {sym:,} (expected "
          f"(3K)^N * 2^N = {expected * 2 ** n:,}: {sym_status}, {sym / search.count:.0f} per "
          f"state), {sym / seconds:,.0f} symbol-transitions/s (the timed search's seconds)")
    if sym_status != "ok":
        raise SystemExit(1)
    if profiler is not None:
        print(profiler.output_text(unicode=False, color=False, show_all=False))


def _profiler() -> Any:
    try:
        from pyinstrument import Profiler
    except ImportError:
        print("  (pyinstrument is not installed: no profile)")
        return None
    return Profiler(interval=0.005)


def main(argv: list[str]) -> None:
    profile = "--profile" in argv
    argv = [a for a in argv if a != "--profile"]
    pairs = [(int(a), int(b)) for a, b in zip(argv[::2], argv[1::2], strict=True)] or \
        [(3, 8), (4, 12)]
    for n, k in pairs:
        bench(n, k, profile)


if __name__ == "__main__":
    main(sys.argv[1:])
