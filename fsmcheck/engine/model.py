"""Machines and systems as state spaces: packed global states and their reactions.

A global state is one integer: the members' local codes packed in mixed radix (member 0
most significant). A reaction (an :class:`Edge`) is labelled by an *input cube* over the
system inputs (care and value bits; signals outside ``care`` do not matter) and records
which local reaction every member took, so a trace can be written out from it.
"""

from __future__ import annotations

import itertools
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass

from ..model.machine import Machine, ProductState
from ..model.signals import Exclusion
from ..model.system import System
from ..model.trace import Valuation
from .component import VIOLATION, Component, LocalReaction
from .limits import Budget, LimitReached

PULSE = 4096  # reactions of one state built between two looks at the limits


@dataclass(frozen=True, slots=True)
class Edge:
    """One reaction from a global state.

    ``target`` is the packed successor, or ``None`` when some member's assignment left
    its range (``violation`` then says which). ``choice`` holds one local reaction per
    member (``None`` for members that did not react, in an async system).
    """

    target: int | None
    care: int
    value: int
    outputs: int  # every signal emitted, hidden ones included
    choice: tuple[LocalReaction | None, ...]

    @property
    def violation(self) -> str | None:
        for r in self.choice:
            if r is not None and r.violation is not None:
                return r.violation
        return None


@dataclass(frozen=True, slots=True)
class Stuck:
    """A member with no reaction (``reactions == 0``) or several (``> 1``) in a state,
    for the input cube ``care``/``value`` (what the members before it emitted included)."""

    member: int
    care: int
    value: int
    reactions: tuple[LocalReaction, ...]


class NotConstructive(Exception):
    """A reaction of a system with a feedback loop that no constructive fixed point
    decides: some signal on the loop is neither known to be present nor known to be
    absent (``unknown`` holds the signal names)."""

    def __init__(self, code: int, inputs: frozenset[str], unknown: frozenset[str]):
        self.code, self.inputs, self.unknown = code, inputs, unknown
        super().__init__(f"not constructive on {sorted(inputs)}: {sorted(unknown)}")


class StateSpace:
    """The reactions of a machine or of a system, on integer-encoded states.

    Parameters
    ----------
    subject
        A :class:`~fsmcheck.model.machine.Machine` or a
        :class:`~fsmcheck.model.system.System`.
    observe
        Input signals that every edge must decide (for properties that read inputs the
        guards do not): edges are split on them.

    Examples
    --------
    >>> from fsmcheck.lang.loader import load_file
    >>> space = StateSpace(load_file("specs/traffic_light.fsm").machine("TrafficLight"))
    >>> [space.show(c)[0] for c in space.initial()]
    ['red']
    >>> len(list(space.edges(space.initial()[0])))  # !timeR; timeR && !isCar; timeR && isCar
    3
    """

    def __init__(self, subject: Machine | System, observe: frozenset[str] = frozenset()):
        self.subject = subject
        if isinstance(subject, System):
            self.system: System | None = subject
            machines = [m.machine for m in subject.members]
            self.names = tuple(m.name for m in subject.members)
            self.inputs = subject.inputs
            self.outputs = subject.outputs
            hidden = subject.hidden
            self.order = subject.order
            self.asynchronous = subject.asynchronous
            internal = subject.internal
        else:
            self.system = None
            machines = [subject]
            self.names = (subject.name,)
            self.inputs, self.outputs = subject.inputs, subject.outputs
            hidden = frozenset()
            self.order = (0,)
            self.asynchronous = False
            internal = frozenset()
        signals = list(dict.fromkeys([*self.inputs,
                                      *(o for m in machines for o in m.outputs)]))
        self.bits = {s: i for i, s in enumerate(signals)}
        self.exclusion = Exclusion(self.bits)  # one value per enumerated signal
        self.grouped_mask = sum(self.exclusion.group_masks)  # the enumerated signals' bits
        self.signals = tuple(signals)
        self.components = tuple(Component(m, self.bits) for m in machines)
        self.input_mask = sum(1 << self.bits[s] for s in self.inputs)
        self.visible_mask = sum(1 << self.bits[s] for m in machines for s in m.outputs
                                if s not in hidden)
        self.internal_masks = tuple(
            sum(1 << self.bits[o] for o in m.outputs if o in internal) for m in machines)
        self.observe_mask = sum(1 << self.bits[s] for s in observe if s in self.bits) \
            & self.input_mask
        # Mixed radix: member 0 is the most significant digit.
        mult = []
        m_acc = 1
        for c in reversed(self.components):
            mult.append(m_acc)
            m_acc *= c.size
        self.mult = tuple(reversed(mult))
        self.size = m_acc  # every combination of member modes and valuations
        self.cycles = self.system.cycles if self.system is not None else ()
        self.internal_mask = sum(self.internal_masks)
        # The limits of the search under way (set by the engine's searches): a state of
        # a system of many members with free inputs has a reaction per combination of
        # their input cubes (2^100 for 100 free toggles), so the limits are looked at
        # while one state's reactions are built, not only between states.
        self.budget: Budget | None = None
        self._states: Callable[[], int] | None = None

    @contextmanager
    def limited(self, budget: Budget, states: Callable[[], int] | None = None
                ) -> Iterator[None]:
        """Within the block, :meth:`pulse` looks at ``budget``'s limits (every search
        that builds reactions runs inside one). ``states()``, the count of states the
        search holds, is held to the state limit too, with an overshoot of
        :data:`PULSE` (the search itself stops exactly at the limit between states)."""
        previous = self.budget, self._states
        self.budget, self._states = budget, states
        try:
            yield
        finally:
            self.budget, self._states = previous

    def pulse(self, pending: int = 0) -> None:
        """Look at the limits of :attr:`budget` (the builders of reactions call this
        every :data:`PULSE` reactions of one state). ``pending``: the reactions of the
        state being expanded so far; when they alone exceed the state limit by
        :data:`PULSE` (they are listed before their targets are numbered), the state
        limit is reached too.

        Raises
        ------
        LimitReached
            When a limit was reached: the state being expanded is not.
        """
        b, states = self.budget, self._states
        if b is None:
            return
        cap = b.limits.max_states
        held = states() if states is not None else 0
        if cap is not None and max(held, pending) >= cap + PULSE:
            raise b.stop("max-states", held)
        if b.tick(held) is not None:
            raise LimitReached(str(b.reached), b, held, 0)

    # -- encoding ------------------------------------------------------------------------

    def pack(self, codes: tuple[int, ...] | list[int]) -> int:
        out = 0
        for c, m in zip(codes, self.mult, strict=True):
            out += c * m
        return out

    def unpack(self, code: int) -> tuple[int, ...]:
        out = []
        for m in self.mult:
            d, code = divmod(code, m)
            out.append(d)
        return tuple(out)

    def initial(self) -> list[int]:
        """The initial global states, in the order of the members' ``initial`` lines."""
        out = [0]
        for c, m in zip(self.components, self.mult, strict=True):
            out = [base + code * m for base in out for code in c.initial_codes()]
        return out

    def show(self, code: int) -> tuple[str, Valuation]:
        """The state as the simulator writes it (a :class:`ProductState` for a system)
        and its variables (``Member.name`` in a system)."""
        parts = [c.decode(x) for c, x in zip(self.components, self.unpack(code), strict=True)]
        if self.system is None:
            return parts[0]
        state = ProductState(tuple((n, mode) for n, (mode, _v) in
                                   zip(self.names, parts, strict=True)))
        vals = tuple((f"{n}.{k}", v) for n, (_m, vs) in zip(self.names, parts, strict=True)
                     for k, v in vs)
        return state, vals

    def symbol(self, bits: int) -> frozenset[str]:
        return frozenset(s for s, i in self.bits.items() if bits >> i & 1)

    def symbol_count(self, care: int, value: int) -> int:
        """How many input symbols the input cube ``care``/``value`` holds: 2 for each
        pure input it leaves free, and for an enumerated signal with no value present,
        one more than its free values (absent, or one of them)."""
        free = self.input_mask & ~care
        out = 1 << (free & ~self.grouped_mask).bit_count()
        for g in self.exclusion.group_masks:
            if g & self.input_mask and not value & care & g:
                out *= (g & free).bit_count() + 1
        return out

    # -- reactions -----------------------------------------------------------------------

    def successors(self, code: int) -> list[int | None]:
        """The targets of :meth:`edges` (None for a range violation), in the same order:
        the search's fast path when no goal looks at the reactions themselves."""
        if self.asynchronous or self.cycles or self.observe_mask:
            return [e.target for e in self.edges(code)]
        codes = self.unpack(code)
        comps, imasks, mult = self.components, self.internal_masks, self.mult
        partial: list[tuple[int, int, int, bool]] = [(0, 0, 0, False)]
        for i in self.order:
            imask, m = imasks[i], mult[i]
            rows = comps[i].cubes(codes[i])
            grown: list[tuple[int, int, int, bool]] = []
            for care, value, packed, broken in partial:
                for c, v, reactions in rows:
                    if (v ^ value) & c & care:
                        continue
                    ncare, nvalue = care | c | imask, value | v
                    for r in reactions:
                        t = r.target
                        if t == VIOLATION:
                            grown.append((ncare, nvalue | (r.outputs & imask), packed, True))
                        else:
                            grown.append((ncare, nvalue | (r.outputs & imask),
                                          packed + t * m, broken))
            partial = grown
            if len(partial) >= PULSE:
                self.pulse(len(partial))
        return [None if broken else packed for _c, _v, packed, broken in partial]

    def edges(self, code: int, stuck: list[Stuck] | None = None) -> Iterator[Edge]:
        """Every reaction from global state ``code``.

        With ``stuck``, members that have no reaction or several for some input cube are
        appended to it (for determinacy and receptiveness on the reachable part).
        """
        codes = self.unpack(code)
        if self.asynchronous:
            yield from self._async_edges(codes, stuck)
            return
        if self.cycles:
            yield from self._constructive_edges(code, codes, stuck)
            return
        comps, order, n = self.components, self.order, len(self.components)
        imasks, mult = self.internal_masks, self.mult
        choice: list[LocalReaction | None] = [None] * n
        made = 0  # reactions of this state so far

        def go(k: int, care: int, value: int, outs: int, packed: int,
               broken: bool) -> Iterator[Edge]:
            nonlocal made
            if k == n:
                made += 1
                if made % PULSE == 0:
                    self.pulse(made)
                yield from self._split(Edge(None if broken else packed, care, value, outs,
                                            tuple(choice)))
                return
            i = order[k]
            imask = imasks[i]
            for c, v, reactions in comps[i].cubes(codes[i]):
                if (v ^ value) & c & care:
                    continue  # this cube disagrees with what is already decided
                if stuck is not None and len(reactions) != 1:
                    stuck.append(Stuck(i, care | c, value | v, reactions))
                ncare, nvalue = care | c | imask, value | v
                for r in reactions:
                    choice[i] = r
                    bad = broken or r.target == VIOLATION
                    yield from go(k + 1, ncare, nvalue | (r.outputs & imask),
                                  outs | r.outputs,
                                  packed if bad else packed + r.target * mult[i], bad)
            choice[i] = None

        yield from go(0, 0, 0, 0, 0, False)

    def _constructive_edges(self, code: int, codes: tuple[int, ...],
                            stuck: list[Stuck] | None) -> Iterator[Edge]:
        """Reactions of a system with feedback: for each input symbol, the signals on the
        loops are resolved by a constructive (must/may) fixed point, then every member
        reacts to its now known inputs.

        Raises
        ------
        NotConstructive
            When the fixed point leaves a signal that some member reads undecided.
        """
        comps = self.components
        rows = [c.cubes(x) for c, x in zip(comps, codes, strict=True)]
        read = self.observe_mask
        for cubes in rows:
            for c, _v, _r in cubes:
                read |= c & self.input_mask
        bits = [1 << i for i in range(read.bit_length()) if read >> i & 1]
        for pattern in range(1 << len(bits)):
            if pattern % 64 == 63:  # each symbol costs a fixed point: look more often
                self.pulse(pattern)
            care = read
            value = sum(b for j, b in enumerate(bits) if pattern >> j & 1)
            if not self.exclusion.valid_pos(value):
                continue  # two values of one enumerated signal: not an input symbol
            changed = True
            while changed:  # must/may: decide a loop signal once every candidate agrees
                changed = False
                for i, cubes in enumerate(rows):
                    undecided = self.internal_masks[i] & ~care
                    if not undecided:
                        continue
                    possible = [r for c, v, rs in cubes if not (v ^ value) & c & care
                                for r in rs]
                    for b in (1 << k for k in range(undecided.bit_length())
                              if undecided >> k & 1):
                        emitted = [bool(r.outputs & b) for r in possible]
                        if not any(emitted):
                            care, changed = care | b, True
                        elif all(emitted):
                            care, value, changed = care | b, value | b, True
            chosen: list[tuple[LocalReaction, ...]] = []
            for i, cubes in enumerate(rows):
                match = [(c, v, rs) for c, v, rs in cubes if not (v ^ value) & c & care]
                if len(match) != 1:  # it reads a loop signal the fixed point left open
                    raise NotConstructive(code, self.symbol(value & self.input_mask),
                                          self.symbol(self.internal_mask & ~care))
                _c, _v, rs = match[0]
                if stuck is not None and len(rs) != 1:
                    stuck.append(Stuck(i, care, value, rs))
                chosen.append(rs)
            for combo in itertools.product(*chosen):
                outs = 0
                for r in combo:
                    outs |= r.outputs
                if (outs ^ value) & self.internal_mask & care:
                    continue  # these reactions would emit other loop signals than decided
                broken = any(r.target == VIOLATION for r in combo)
                target = None if broken else self.pack([r.target for r in combo])
                yield from self._split(Edge(target, care, value, outs, tuple(combo)))

    def _async_edges(self, codes: tuple[int, ...], stuck: list[Stuck] | None) -> Iterator[Edge]:
        base = self.pack(codes)
        n = len(self.components)
        for i, comp in enumerate(self.components):
            for c, v, reactions in comp.cubes(codes[i]):
                if stuck is not None and len(reactions) > 1:
                    stuck.append(Stuck(i, c, v, reactions))
                for r in reactions:
                    choice: list[LocalReaction | None] = [None] * n
                    choice[i] = r
                    target = (None if r.target == VIOLATION
                              else base + (r.target - codes[i]) * self.mult[i])
                    yield from self._split(Edge(target, c, v, r.outputs, tuple(choice)))
        if stuck is not None:
            # Interleaving is blocked only when no member can react at all, and it is
            # non-deterministic wherever two members can both react to one input.
            stuck.extend(self._async_blocked(codes))
            stuck.extend(self._async_choices(codes))

    def _async_choices(self, codes: tuple[int, ...]) -> Iterator[Stuck]:
        live = [[(c, v, rs) for c, v, rs in comp.cubes(codes[i]) if rs]
                for i, comp in enumerate(self.components)]
        for i, j in itertools.combinations(range(len(live)), 2):
            for ci, vi, ri in live[i]:
                for cj, vj, rj in live[j]:
                    if not (vi ^ vj) & ci & cj:
                        yield Stuck(-1, ci | cj, vi | vj, ri + rj)
                        return  # one witness per state is enough

    def _async_blocked(self, codes: tuple[int, ...]) -> Iterator[Stuck]:
        # An input cube no member reacts to: intersect every member's empty cubes.
        partial = [(0, 0)]
        for i, comp in enumerate(self.components):
            empty = [(c, v) for c, v, rs in comp.cubes(codes[i]) if not rs]
            partial = [(pc | c, pv | v) for pc, pv in partial for c, v in empty
                       if not (pv ^ v) & pc & c]
            if not partial:
                return
        for c, v in partial:
            yield Stuck(-1, c, v, ())

    def _split(self, e: Edge) -> Iterator[Edge]:
        """``e`` once per assignment of the observed inputs it leaves undecided."""
        free = self.observe_mask & ~e.care
        if not free:
            yield e
            return
        bits = [1 << i for i in range(free.bit_length()) if free >> i & 1]
        for pattern in range(1 << len(bits)):
            extra = sum(b for j, b in enumerate(bits) if pattern >> j & 1)
            if not self.exclusion.valid_pos(e.value | extra):
                continue
            yield Edge(e.target, e.care | free, e.value | extra, e.outputs, e.choice)
