"""The configurations a machine can be in along a behavior: a subset simulation.

A configuration is a state of the simulator, a mode with its variables' values. Along a
sequence of reactions (input symbol, output symbol), the set of configurations a
machine can be in starts at its initial ones and, reaction by reaction, becomes the
targets of the reactions (:func:`fsmcheck.engine.component.reactions`, the one
reaction semantics) that produce the recorded output; a reaction whose assignments
leave a variable's range is not one (the behavior blocks there). The set is empty
exactly when the machine cannot produce the behavior so far.

Conformance of a log (:mod:`.conformance`), the evidence of a failed refinement
(:mod:`.refinement`) and the conformance of a running implementation
(:mod:`fsmcheck.strategies`) all track the same sets with :class:`Configurations`.

Examples
--------
>>> from fsmcheck.lang.loader import load_file
>>> tl = load_file("specs/traffic_light.fsm").machine("TrafficLight")
>>> track = Configurations(tl)
>>> moves = track.moves(track.start, frozenset({"timeR"}))
>>> sorted(map(sorted, moves.outputs)), moves.after(frozenset({"sigR"}))
([['sigR']], frozenset({('red', ())}))
>>> [sorted(s for s, _v in c) for c in track.along([(frozenset({"timeR", "isCar"}),
...                                                  frozenset({"sigG"}))])]
[['red'], ['green']]
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass

from ..engine.component import reactions
from ..model.machine import Machine, Symbol
from ..model.trace import Valuation

Configuration = tuple[str, Valuation]  # a state of the simulator: mode and valuation

# The moves of a set of configurations are kept per (set, input); the memo is emptied
# when it reaches this size, so that a long log with many distinct sets and symbols
# stays in bounded memory.
MEMO_SIZE = 4096


@dataclass(frozen=True, slots=True)
class Moves:
    """What a set of configurations can do on one input symbol.

    ``by_output`` maps each output some legal reaction produces to the configurations
    such reactions lead to; ``reacts`` says whether any configuration has a reaction at
    all (an illegal one, whose assignments leave a range, included).
    """

    by_output: Mapping[Symbol, frozenset[Configuration]]
    reacts: bool

    @property
    def outputs(self) -> frozenset[Symbol]:
        """The outputs the machine can produce on this input."""
        return frozenset(self.by_output)

    def after(self, output: Symbol) -> frozenset[Configuration]:
        """The configurations after reacting with ``output`` (empty: it cannot)."""
        return self.by_output.get(output, frozenset())


class Configurations:
    """The configurations of ``machine`` along behaviors, one reaction at a time."""

    def __init__(self, machine: Machine):
        self.machine = machine
        start = tuple((v.name, v.initial) for v in machine.variables)
        self.start: frozenset[Configuration] = frozenset((s, start) for s in machine.initial)
        self._memo: dict[tuple[frozenset[Configuration], Symbol], Moves] = {}

    def moves(self, current: Iterable[Configuration], x: Symbol) -> Moves:
        """The reactions of the configurations ``current`` to input ``x``."""
        key = (frozenset(current), x)
        found = self._memo.get(key)
        if found is not None:
            return found
        groups: dict[Symbol, set[Configuration]] = {}
        reacts = False
        for state, vals in key[0]:
            for r in reactions(self.machine, state, x, vals):
                reacts = True
                if r.violation is None:
                    groups.setdefault(r.output, set()).add((r.target, r.valuation))
        found = Moves({y: frozenset(c) for y, c in groups.items()}, reacts)
        if len(self._memo) >= MEMO_SIZE:
            self._memo.clear()
        self._memo[key] = found
        return found

    def after(self, current: Iterable[Configuration], x: Symbol,
              y: Symbol) -> frozenset[Configuration]:
        """The configurations after the reaction ``x``/``y`` from ``current``."""
        return self.moves(current, x).after(y)

    def along(self, behavior: Sequence[tuple[Symbol, Symbol]]
              ) -> list[frozenset[Configuration]]:
        """The configurations before each reaction of ``behavior`` and after the last
        (once empty, empty to the end)."""
        current = self.start
        out = [current]
        for x, y in behavior:
            current = self.after(current, x, y)
            out.append(current)
        return out


__all__ = ["Configuration", "Configurations", "Moves"]
