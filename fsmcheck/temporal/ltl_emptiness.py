"""Emptiness of the product (:mod:`.ltl_product`): an accepting strongly connected
component, found on the fly by Couvreur's (1999) algorithm with acceptance on edges, in
time linear in the product explored."""

from __future__ import annotations

import time
from collections.abc import Iterator
from dataclasses import dataclass

from ..engine.model import Edge
from ..engine.search import Limits
from .ltl_product import Product


@dataclass(slots=True)
class Emptiness:
    accepting: list[int] | None = None  # the states of an accepting SCC (found early)
    complete: bool = False
    limit: str | None = None
    states: int = 0
    seconds: float = 0.0


def find_accepting_scc(p: Product, limits: Limits) -> Emptiness:
    """Couvreur's on-the-fly SCC algorithm with acceptance on edges."""
    start = time.monotonic()
    deadline = None if limits.timeout is None else start + limits.timeout
    res = Emptiness()
    number: dict[int, int] = {}  # depth-first number; 0 once its SCC is finished
    roots: list[list[int]] = []  # [number, acceptance seen in the SCC so far]
    arcs: list[int] = []  # acceptance of the edge that entered each root
    live: list[int] = []
    todo: list[tuple[int, Iterator[tuple[int, int, Edge]]]] = []
    count = 0

    def push(key: int, acc: int) -> None:
        nonlocal count
        count += 1
        number[key] = count
        roots.append([count, 0])
        arcs.append(acc)
        live.append(key)
        todo.append((key, iter(p.successors(key))))

    for init in p.initial():
        if init in number:
            continue
        push(init, 0)
        while todo:
            if p.violation is not None:
                res.states, res.seconds = count, time.monotonic() - start
                return res
            s, it = todo[-1]
            step = next(it, None)
            if step is None:
                todo.pop()
                if roots[-1][0] == number[s]:
                    roots.pop()
                    arcs.pop()
                    while True:
                        x = live.pop()
                        number[x] = 0
                        if x == s:
                            break
                continue
            acc, d, _e = step
            n = number.get(d)
            if n is None:
                push(d, acc)
                if limits.max_states is not None and count >= limits.max_states:
                    res.limit = "max-states"
                    break
                if count & 1023 == 0 and deadline is not None and time.monotonic() >= deadline:
                    res.limit = "timeout"
                    break
                continue
            if n == 0:
                continue
            a = acc
            while n < roots[-1][0]:
                r = roots.pop()
                a |= r[1] | arcs.pop()
            roots[-1][1] |= a
            if roots[-1][1] == p.all:
                root = roots[-1][0]
                j = len(live) - 1
                while number[live[j]] != root:
                    j -= 1
                res.accepting = live[j:]
                res.states, res.seconds = count, time.monotonic() - start
                return res
        if res.limit is not None:
            break
    res.complete = res.limit is None
    res.states, res.seconds = count, time.monotonic() - start
    return res
