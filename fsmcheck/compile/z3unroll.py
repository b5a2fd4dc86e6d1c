"""A system unrolled with an automaton over its reactions, for bounded model checking
of LTL safety formulas (:mod:`fsmcheck.symbolic.ltl_bmc`).

The automaton is read as its subset construction along the unrolling: at each position
a Boolean per node says that some run of the automaton on the reactions so far is in
that node, so the encoding has no choice to make. The automaton is any object with the
fields of :class:`Automaton` (the LTL tableau's generalised Büchi automaton is one).
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from typing import Any, Protocol

import z3

from ..model import expr as E
from .z3system import (
    Encoding,
    Frame,
    Reaction,
    distinct_states,
    is_sat,
    is_true_in,
    is_unsat,
    solver,
)


class Automaton(Protocol):
    """What the unrolling reads of an automaton with literals on its nodes: the atoms,
    per node the bit masks of the atoms that must hold (``positive``) and must not
    (``negative``), the successors, the initial nodes and the sinks (nodes after which
    nothing is required)."""

    @property
    def atoms(self) -> Sequence[E.Expr]: ...
    @property
    def positive(self) -> Sequence[int]: ...
    @property
    def negative(self) -> Sequence[int]: ...
    @property
    def successors(self) -> Sequence[Sequence[int]]: ...
    @property
    def initial(self) -> Sequence[int]: ...
    @property
    def sinks(self) -> frozenset[int]: ...
    @property
    def size(self) -> int: ...


class Unrolling:
    """The system unrolled together with the automaton of the negated formula."""

    def __init__(self, enc: Encoding, buchi: Automaton, deadline: float | None):
        self.enc, self.buchi, self.deadline = enc, buchi, deadline
        self.sol = solver()
        self.frames = [enc.frame("s0")]
        self.xs: list[Reaction] = []
        # the automaton as its subset construction: nodes[i][n] says that some run of
        # the automaton on the first i reactions is in node n (no choice to encode)
        self.nodes = [[z3.BoolVal(n in buchi.initial) for n in range(buchi.size)]]
        self.tail: tuple[tuple[Frame, ...], tuple[Reaction, ...]] = ((), ())
        self.sol.add(enc.init(self.frames[0]), enc.valid(self.frames[0]))

    def _enabled(self, s: Frame, x: Reaction) -> list[Any]:
        """For each node, whether the reaction ``x`` from ``s`` satisfies its literals."""
        b, enc = self.buchi, self.enc
        props = [enc.prop(a, s, x) for a in b.atoms]
        out = []
        for n in range(b.size):
            lits = [props[k] for k in range(len(b.atoms)) if b.positive[n] >> k & 1]
            lits += [z3.Not(props[k]) for k in range(len(b.atoms)) if b.negative[n] >> k & 1]
            out.append(z3.And(lits) if lits else z3.BoolVal(True))
        return out

    def _check(self) -> str:
        if self.deadline is not None:
            self.sol.set(timeout=max(1, int((self.deadline - time.monotonic()) * 1000)))
        r = self.sol.check()
        return "sat" if is_sat(r) else "unsat" if is_unsat(r) else "timeout"

    def extend(self) -> None:
        """One more position: reaction ``d`` (satisfying node ``d``), then node ``d+1``."""
        d = len(self.xs)
        s, x, t = self.frames[d], self.enc.reaction(f"x{d}"), self.enc.frame(f"s{d + 1}")
        b, now = self.buchi, self.nodes[d]
        ok = self._enabled(s, x)
        q2 = [z3.Bool(f"q{d + 1}!{n}") for n in range(b.size)]
        into: list[list[Any]] = [[] for _ in range(b.size)]
        for m in range(b.size):
            for n in b.successors[m]:
                into[n].append(z3.And(now[m], ok[m]))
        self.sol.add(self.enc.step(s, x, t),
                     *(q2[n] == z3.Or(into[n]) if into[n] else z3.Not(q2[n])
                       for n in range(b.size)))
        self.frames.append(t)
        self.xs.append(x)
        self.nodes.append(q2)

    def sink_now(self, lasso: int) -> tuple[str, Any, int]:
        """Whether the automaton can be in a sink at the last position, with at most
        ``lasso`` reactions after it that close a cycle (an infinite run through the
        prefix): ("sat", model, where the cycle begins), ("unsat", ...)
        when no prefix reaches a sink here, ("dead", ...) when every such prefix stops,
        ("open", ...) when no lasso closes within the bound, or ("timeout", ...)."""
        d = len(self.xs)
        sol, enc = self.sol, self.enc
        sol.push()
        pushed = 1
        lemmas: list[Any] = []
        try:
            in_sink = z3.Or([self.nodes[d][n] for n in sorted(self.buchi.sinks)])
            sol.add(in_sink)
            r = self._check()
            if r != "sat":
                if r == "unsat":  # a lemma for the deeper searches
                    lemmas.append(z3.Not(in_sink))
                return r, None, 0
            tail, xs = [self.frames[d]], []
            for m in range(1, lasso + 1):
                x, t = enc.reaction(f"after{d}x{m}"), enc.frame(f"after{d}s{m}")
                sol.add(enc.step(tail[-1], x, t))
                tail.append(t)
                xs.append(x)
                sol.push()
                pushed += 1
                # the run closes on a state before it (of the prefix or after it)
                seen = [*self.frames, *tail[1:-1]]
                sol.add(z3.Or([z3.Not(distinct_states(t, v)) for v in seen]))
                r = self._check()
                if r == "sat":
                    model = sol.model()
                    loop = next(i for i, v in enumerate(seen)
                                if not is_true_in(model, distinct_states(t, v)))
                    self.tail = (tuple(tail), tuple(xs))
                    return "sat", model, loop
                sol.pop()
                pushed -= 1
                if r == "timeout":
                    return r, None, 0
                r = self._check()  # can the path go on at all?
                if r != "sat":
                    return ("dead" if r == "unsat" else r), None, 0
            return "open", None, 0
        finally:
            for _ in range(pushed):
                sol.pop()
            # implied by the unrolling (no path of d reactions reaches a sink), but z3
            # finds the deeper searches much faster with it stated
            sol.add(*lemmas)

    def violation_now(self) -> str:
        """Whether a reaction at the last position leaves a variable's range."""
        d = len(self.xs)
        x = self.enc.reaction(f"v{d}")
        leaves = self.enc.violation(self.frames[d], x)
        if z3.is_false(leaves):
            return "unsat"
        self.sol.push()
        try:
            ok = self._enabled(self.frames[d], x)
            self.sol.add(leaves, z3.Or([z3.And(q, e) for q, e in zip(self.nodes[d], ok,
                                                                      strict=True)]))
            return self._check()
        finally:
            self.sol.pop()
