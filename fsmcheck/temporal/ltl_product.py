"""The product of a state space with a Büchi automaton (:mod:`.ltl_tableau`), explored
on demand: a product state is a system state paired with an automaton node, and its
successors are the reactions that satisfy the node's literals, each followed by every
successor node.
"""

from __future__ import annotations

from ..engine.model import Edge, StateSpace
from ..engine.predicate import compile_guard
from .fairness import Fairness
from .ltl_tableau import Buchi


class Product:
    """The product of a state space with a Büchi automaton, explored on demand.

    A product state ``code * nodes + q`` is at a position where the system is in
    ``code`` and the automaton in node ``q``; its successors are the reactions from
    ``code`` that satisfy ``q``'s literals, each followed by every successor node.
    """

    def __init__(self, space: StateSpace, buchi: Buchi, fairness: Fairness):
        self.space, self.buchi = space, buchi
        self.nq = buchi.size
        self.tests = [compile_guard(a, space) for a in buchi.atoms]
        index = {a: i for i, a in enumerate(buchi.atoms)}
        self.fair_bits = [1 << index[g] for g in fairness.guards]
        self.all = (1 << (buchi.sets + len(self.fair_bits))) - 1
        self.letters: dict[int, list[tuple[int, Edge]]] = {}
        self.succ: dict[int, list[tuple[int, int, Edge]]] = {}
        self.violation: tuple[int, Edge] | None = None
        self.deadlocks = 0

    def letters_of(self, code: int) -> list[tuple[int, Edge]]:
        """Each reaction from ``code`` with the mask of the atoms it satisfies."""
        out = self.letters.get(code)
        if out is not None:
            return out
        space = self.space
        codes = space.unpack(code)
        shown, visible = space.input_mask, space.visible_mask
        out = []
        for e in space.edges(code):
            bits = (e.value & e.care & shown) | (e.outputs & visible)
            mask = 0
            for k, t in enumerate(self.tests):
                if t(codes, bits):
                    mask |= 1 << k
            out.append((mask, e))
        if not out:
            self.deadlocks += 1
        self.letters[code] = out
        return out

    def initial(self) -> list[int]:
        return [c * self.nq + q for c in self.space.initial() for q in self.buchi.initial]

    def successors(self, key: int) -> list[tuple[int, int, Edge]]:
        """(acceptance mask, successor, reaction) from product state ``key``."""
        out = self.succ.get(key)
        if out is not None:
            return out
        code, q = divmod(key, self.nq)
        b = self.buchi
        pos, neg, nexts = b.positive[q], b.negative[q], b.successors[q]
        base = b.accepting[q]
        shift = b.sets
        out = []
        for mask, e in self.letters_of(code):
            if mask & pos != pos or mask & neg:
                continue
            if e.target is None:
                if self.violation is None:
                    self.violation = (key, e)
                continue
            acc = base
            for k, bit in enumerate(self.fair_bits):
                if mask & bit:
                    acc |= 1 << (shift + k)
            t = e.target * self.nq
            for q2 in nexts:
                out.append((acc, t + q2, e))
        self.succ[key] = out
        return out
