"""Benchmark "lights N K": N independent traffic-light controllers composed synchronously.

Each light has a mode (red, green, yellow) and a timer 0..K-1 that increments,
saturating at K-1, and resets to 0 on a mode change; it has its own isCar input.
red -> green when the timer is at K-1 and isCar; green -> yellow and yellow -> red when
the timer is at K-1. All start red with timer 0. The reachable state count must be
exactly (3K)^N: a cheap correctness check of the engine.

Run: ``python benchmarks/bench_lights.py [N K ...]`` (default: 3 8 and 4 12).
"""

from __future__ import annotations

import sys
import time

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


def bench(n: int, k: int) -> None:
    spec = load_text(lights_text(n, k), f"<lights {n} {k}>")
    space = StateSpace(spec.systems["Lights"])
    start = time.perf_counter()
    search = explore(space)
    seconds = time.perf_counter() - start
    expected = (3 * k) ** n
    status = "ok" if search.count == expected and search.complete else "WRONG"
    print(f"lights {n} {k}: {search.count:,} reachable states (expected {expected:,}: "
          f"{status}), {search.transitions:,} transitions, depth {search.depth}, "
          f"{seconds:.2f} s, {search.count / seconds:,.0f} states/s, "
          f"{search.transitions / seconds:,.0f} transitions/s")
    if status != "ok":
        raise SystemExit(1)


def main(argv: list[str]) -> None:
    pairs = [(int(a), int(b)) for a, b in zip(argv[::2], argv[1::2], strict=True)] or \
        [(3, 8), (4, 12)]
    for n, k in pairs:
        bench(n, k)


if __name__ == "__main__":
    main(sys.argv[1:])
