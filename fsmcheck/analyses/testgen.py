"""Complete test suites for deterministic machines: the W, Wp and HSI methods.

A test is an input sequence applied from the initial state (after a reset); the
implementation passes it when it reacts with the specification's outputs. A suite is
*m-complete* when every implementation with at most m states that passes every test is
equivalent to the specification. With n the number of states of the minimal
specification and ``extra`` = m - n, the three methods build such suites from

- a *state cover* P: a shortest input sequence reaching each state (ε included);
- *separating sequences*: for each pair of states, a shortest input sequence on which
  their outputs differ (Moore's refinement, on the minimal machine);
- a *characterisation set* W: sequences that separate every pair of states.

W-method (Vasilevskii 1973, Chow 1978): P · X[extra+1] · W, where X[k] is every input
sequence of length at most k. Wp-method (Fujiwara et al. 1991): P · X[extra] · W, and
P · X^(extra+1) each followed by the *identification set* W_s ⊆ W of the state s it
reaches (sequences of W that separate s from every other state). HSI-method (Petrenko,
Yevtushenko et al. 1991): P · X[extra+1] each followed by the *harmonised identifier*
H_s of its state (for states s ≠ t, H_s and H_t share a sequence that separates them).

Tests that are prefixes of other tests are dropped (the longer one observes the same
outputs). The bound beside a suite is the construction's worst case: at most
n · (n - 1) · Σ_{i ≤ extra+1} p^i tests of length at most 2n + extra - 1 for p input
symbols, the O(m² · n · p^(m-n+1)) of the papers.

The specification is read through the engine (:class:`~.refinement.CubeTable`): its
reachable states (modes with valuations) over every valid input symbol, minimised by the
project's partition refinement (:func:`~.partition.coarsest_bisimulation`).

Examples
--------
>>> from fsmcheck.lang.loader import load_file
>>> tl = load_file("specs/traffic_light.fsm").machine("TrafficLight")
>>> suite = generate_suite(tl, "w", extra_states=0)
>>> suite.mealy.size, len(suite.mealy.alphabet), suite.size
(3, 16, (46, 139))
>>> suite.size <= suite.bound
True
"""

from __future__ import annotations

import itertools
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from typing import Literal

from ..engine.core import search
from ..engine.limits import Budget, Limits, as_budget
from ..errors import Diagnostic, FsmUsageError
from ..model.machine import Machine, Symbol
from ..model.signals import count_symbols, symbols
from ..model.trace import Trace, format_symbol
from .partition import coarsest_bisimulation
from .refinement import CubeTable
from .simulate import run

Method = Literal["w", "wp", "hsi"]
METHODS: tuple[Method, ...] = ("w", "wp", "hsi")
Word = tuple[int, ...]  # an input sequence, as indices into the alphabet

# More input symbols than this make suites of millions of tests (p^2 for one extra
# state): refuse rather than run for hours.
MAX_ALPHABET = 1024

METHOD_NAMES = {"w": "W-method (Vasilevskii 1973, Chow 1978)",
                "wp": "Wp-method (Fujiwara et al. 1991)",
                "hsi": "HSI-method (Petrenko, Yevtushenko et al. 1991)"}


class NotTestable(FsmUsageError):
    """A specification the methods do not take: not deterministic, not receptive, or
    too many input symbols."""


@dataclass(frozen=True, slots=True)
class Mealy:
    """A deterministic, complete machine over an explicit alphabet.

    States are ``0 .. size-1`` with ``0`` initial; ``delta[s][x]`` and ``output[s][x]``
    are the next state and the output symbol on ``alphabet[x]``; ``names`` shows each
    state as the specification names it (the mode, with its valuation).
    """

    name: str
    alphabet: tuple[Symbol, ...]
    names: tuple[str, ...]
    delta: tuple[tuple[int, ...], ...]
    output: tuple[tuple[Symbol, ...], ...]

    @property
    def size(self) -> int:
        return len(self.names)

    def state_after(self, word: Iterable[int], start: int = 0) -> int:
        s = start
        for x in word:
            s = self.delta[s][x]
        return s

    def outputs(self, word: Iterable[int], start: int = 0) -> tuple[Symbol, ...]:
        out = []
        s = start
        for x in word:
            out.append(self.output[s][x])
            s = self.delta[s][x]
        return tuple(out)

    def symbols(self, word: Iterable[int]) -> tuple[Symbol, ...]:
        return tuple(self.alphabet[x] for x in word)


def _refuse(machine: Machine, message: str, hint: str) -> NotTestable:
    return NotTestable(Diagnostic(f"{machine.name} {message}", machine.span, hint))


def alphabet_of(machine: Machine) -> tuple[Symbol, ...]:
    """Every valid input symbol of ``machine``, absent first.

    Raises
    ------
    NotTestable
        When there are more than :data:`MAX_ALPHABET`.
    """
    count = count_symbols(machine.inputs)
    if count > MAX_ALPHABET:
        raise _refuse(machine, f"has {count:,} input symbols, more than the "
                      f"{MAX_ALPHABET:,} a complete test suite can cover",
                      "complete suites grow with the square of the number of input "
                      "symbols; test a machine with fewer inputs")
    return tuple(symbols(machine.inputs))


def to_mealy(machine: Machine, limits: Limits | Budget | None = None) -> Mealy:
    """The reachable part of a deterministic, receptive machine as a :class:`Mealy`,
    states in breadth-first order from the initial one.

    Raises
    ------
    NotTestable
        When ``machine`` has several initial states, or a reachable state reacts to an
        input symbol in more than one way or in none.
    LimitReached
        When a limit stops the search of the reachable part.
    """
    if len(machine.initial) != 1:
        raise _refuse(machine, f"has {len(machine.initial)} initial states",
                      "test suites are built for deterministic machines")
    budget = as_budget(limits)
    alphabet = alphabet_of(machine)
    table = CubeTable(machine, machine.inputs)
    bit = {s: 1 << i for i, s in enumerate(table.signals)}
    masks = [sum(bit[s] for s in x) for x in alphabet]
    codes = table.reachable(budget)  # breadth first: the initial state first
    number = {c: i for i, c in enumerate(codes)}
    delta: list[tuple[int, ...]] = []
    output: list[tuple[Symbol, ...]] = []
    for c in codes:
        budget.require()
        pieces = table.pieces(c)
        row_d: list[int] = []
        row_o: list[Symbol] = []
        for x, mask in zip(alphabet, masks, strict=True):
            moves = next((pc.moves for pc in pieces
                          if pc.pos & ~mask == 0 and pc.neg & mask == 0), ())
            targets = {(m.output, m.target) for m in moves}
            if len(targets) != 1:
                shown = f"update({table.name(c)}, {format_symbol(x, machine.inputs)})"
                if not targets:
                    raise _refuse(machine, f"is not receptive: {shown} enables no "
                                  "transition", "a complete test suite needs an output "
                                  "for every input symbol in every reachable state")
                raise _refuse(machine, f"is not deterministic: {shown} has "
                              f"{len(targets)} reactions", "test suites are built for "
                              "deterministic machines")
            (y, target), = targets
            row_d.append(number[target])
            row_o.append(y)
        delta.append(tuple(row_d))
        output.append(tuple(row_o))
    return Mealy(machine.name, alphabet, tuple(table.name(c) for c in codes),
                 tuple(delta), tuple(output))


def minimal(m: Mealy, limits: Limits | Budget | None = None) -> Mealy:
    """The quotient of ``m`` by equivalence (for a deterministic machine, bisimilarity:
    the project's Paige–Tarjan refinement), each class named after its first state."""
    labels: dict[tuple[int, Symbol], int] = {}
    edges = [(s, labels.setdefault((x, m.output[s][x]), len(labels)), m.delta[s][x])
             for s in range(m.size) for x in range(len(m.alphabet))]
    block = coarsest_bisimulation(m.size, edges, limits)
    # Blocks are numbered in order of their first state, and state 0 is initial.
    first: dict[int, int] = {}
    for s, b in enumerate(block):
        first.setdefault(b, s)
    reps = [first[b] for b in range(len(first))]
    return Mealy(m.name, m.alphabet, tuple(m.names[r] for r in reps),
                 tuple(tuple(block[t] for t in m.delta[r]) for r in reps),
                 tuple(m.output[r] for r in reps))


# -- the building blocks ----------------------------------------------------------------------


@dataclass(frozen=True)
class _Letters:
    """A Mealy machine as the engine's successor provider: from state 0, each input
    symbol (its index) to the state it leads to, earlier symbols first."""

    m: Mealy

    def initial(self) -> list[int]:
        return [0]

    def successors(self, state: int) -> Iterable[tuple[int, int]]:
        return enumerate(self.m.delta[state])


def state_cover(m: Mealy) -> list[Word]:
    """A shortest input sequence to each state (the engine's breadth-first search,
    earlier symbols first); ``cover[s]`` reaches ``s``, ``cover[0]`` is the empty
    sequence."""
    walk = search(_Letters(m), Limits())
    if walk.count < m.size:
        raise ValueError("every state of a Mealy machine here is reachable")
    cover: list[Word] = [()] * m.size
    for k, s in enumerate(walk.states):
        cover[s] = tuple(walk.labels_to(k))
    return cover


def separating_sequences(m: Mealy, budget: Budget | None = None) -> dict[tuple[int, int], Word]:
    """For each pair of states ``s < t`` of a minimal machine, a shortest input sequence
    on which their outputs differ (Moore's rounds: a pair is separated in k + 1 steps
    when some symbol separates it at once or leads to a pair separated in k).

    Raises
    ------
    ValueError
        When two states are equivalent (``m`` is not minimal).
    """
    budget = budget or Budget()
    sep: dict[tuple[int, int], Word] = {}
    pairs = [(s, t) for s in range(m.size) for t in range(s + 1, m.size)]
    for s, t in pairs:
        x = next((x for x in range(len(m.alphabet)) if m.output[s][x] != m.output[t][x]), None)
        if x is not None:
            sep[(s, t)] = (x,)
    while len(sep) < len(pairs):
        found: dict[tuple[int, int], Word] = {}
        for s, t in pairs:
            if (s, t) in sep:
                continue
            budget.require()
            for x in range(len(m.alphabet)):
                a, b = m.delta[s][x], m.delta[t][x]
                w = sep.get((min(a, b), max(a, b))) if a != b else None
                if w is not None:
                    found[(s, t)] = (x, *w)
                    break
        if not found:
            raise ValueError(f"{m.name}: states are not all distinguishable")
        sep.update(found)
    return sep


def _separates(m: Mealy, word: Word, s: int, t: int) -> bool:
    return m.outputs(word, s) != m.outputs(word, t)


def characterisation_set(m: Mealy, sep: dict[tuple[int, int], Word]) -> list[Word]:
    """A set W of input sequences that separates every pair of states: a pair's own
    separating sequence is added only when no sequence already in W separates it."""
    out: list[Word] = []
    for (s, t), w in sorted(sep.items()):
        if not any(_separates(m, v, s, t) for v in out):
            out.append(w)
    return out or [()]


def identification_sets(m: Mealy, w_set: Sequence[Word]) -> list[list[Word]]:
    """For each state s, the sequences of W (in order) that are enough to separate s
    from every other state: Wp's identification sets W_s ⊆ W."""
    out: list[list[Word]] = []
    for s in range(m.size):
        chosen: list[Word] = []
        for t in range(m.size):
            if t != s and not any(_separates(m, v, s, t) for v in chosen):
                chosen.append(next(v for v in w_set if _separates(m, v, s, t)))
        out.append(chosen or [()])
    return out


def harmonised_identifiers(m: Mealy, sep: dict[tuple[int, int], Word]) -> list[list[Word]]:
    """For each state s, H_s: for every pair that contains s, one sequence that separates
    the pair (a sequence already chosen for another pair when one does, else the pair's
    own), without sequences that are prefixes of others. Since a pair's sequence is in
    both of its states' sets, H_s and H_t share a sequence that separates s and t."""
    pool: list[Word] = []
    mine: list[list[Word]] = [[] for _ in range(m.size)]
    for (a, b), w in sorted(sep.items()):
        chosen = next((v for v in pool if _separates(m, v, a, b)), None)
        if chosen is None:
            chosen = w
            pool.append(w)
        mine[a].append(chosen)
        mine[b].append(chosen)
    return [_maximal(ws) or [()] for ws in mine]


def _words(length: int, p: int) -> Iterable[Word]:
    return itertools.product(range(p), repeat=length)


def _up_to(length: int, p: int) -> Iterable[Word]:
    for k in range(length + 1):
        yield from _words(k, p)


def _maximal(words: Iterable[Word]) -> list[Word]:
    """The words that are not proper prefixes of others (nor repeats), in first order."""
    unique = list(dict.fromkeys(words))
    prefixes: set[Word] = set()
    for w in unique:
        for k in range(len(w)):
            prefixes.add(w[:k])
    return [w for w in unique if w not in prefixes]


# -- the suites -------------------------------------------------------------------------------


@dataclass(frozen=True, slots=True)
class Suite:
    """A test suite for ``machine`` (minimal form ``mealy``) by ``method``.

    ``tests`` are the input sequences (indices into ``mealy.alphabet``); ``size`` is
    (number of tests, total length without resets) and ``bound`` the construction's
    worst case for the same (see the module's docstring).
    """

    machine: Machine
    mealy: Mealy
    method: Method
    extra_states: int
    tests: tuple[Word, ...]
    reachable_states: int

    @property
    def size(self) -> tuple[int, int]:
        return len(self.tests), sum(map(len, self.tests))

    @property
    def bound(self) -> tuple[int, int]:
        n, p, k = self.mealy.size, len(self.mealy.alphabet), self.extra_states
        tests = n * max(n - 1, 1) * sum(p ** i for i in range(k + 2))
        return tests, tests * (2 * n + k - 1)

    def inputs(self, test: Word) -> tuple[Symbol, ...]:
        return self.mealy.symbols(test)

    def expected(self, test: Word) -> tuple[Symbol, ...]:
        return self.mealy.outputs(test)

    def traces(self) -> list[Trace]:
        """Each test as the specification's trace, by the plain simulator (which is the
        replay: its outputs must be the minimal machine's)."""
        out = []
        for test in self.tests:
            trace = run(self.machine, self.inputs(test))
            if trace.blocked is not None or trace.outputs != self.expected(test):
                raise AssertionError(f"test {test} does not replay on {self.machine.name}")
            out.append(trace)
        return out


def generate_suite(machine: Machine, method: Method = "w", extra_states: int = 0,
                   limits: Limits | Budget | None = None) -> Suite:
    """An m-complete test suite for ``machine`` with m = (minimal states) +
    ``extra_states``, by the W, Wp or HSI method.

    Raises
    ------
    NotTestable
        For a machine that is not deterministic and receptive on its reachable part.
    ValueError
        For an unknown method or a negative number of extra states.
    """
    if method not in METHODS:
        raise ValueError(f"expected one of {METHODS} for method but got {method!r}")
    if extra_states < 0:
        raise ValueError(f"expected extra_states >= 0 but got {extra_states!r}")
    budget = as_budget(limits)
    full = to_mealy(machine, budget)
    m = minimal(full, budget)
    return Suite(machine, m, method, extra_states, tuple(suite_words(m, method, extra_states,
                                                                budget)), full.size)


def suite_words(m: Mealy, method: Method, k: int, budget: Budget | None = None) -> list[Word]:
    """The tests of ``method`` for the minimal machine ``m`` with ``k`` extra states."""
    budget = budget or Budget()
    p = len(m.alphabet)
    cover = state_cover(m)
    sep = separating_sequences(m, budget)
    out: list[Word] = []
    if method == "w":
        w_set = characterisation_set(m, sep)
        for prefix in cover:
            for middle in _up_to(k + 1, p):
                budget.require()
                out.extend((*prefix, *middle, *w) for w in w_set)
    elif method == "wp":
        w_set = characterisation_set(m, sep)
        ident = identification_sets(m, w_set)
        for prefix in cover:
            for middle in _up_to(k, p):
                budget.require()
                out.extend((*prefix, *middle, *w) for w in w_set)
            for middle in _words(k + 1, p):
                reached = m.state_after((*prefix, *middle))
                out.extend((*prefix, *middle, *w) for w in ident[reached])
    else:
        h = harmonised_identifiers(m, sep)
        for prefix in cover:
            for middle in _up_to(k + 1, p):
                budget.require()
                reached = m.state_after((*prefix, *middle))
                out.extend((*prefix, *middle, *w) for w in h[reached])
    return _maximal(out)


__all__ = [
    "MAX_ALPHABET",
    "METHODS",
    "METHOD_NAMES",
    "Mealy",
    "Method",
    "NotTestable",
    "Suite",
    "alphabet_of",
    "characterisation_set",
    "generate_suite",
    "harmonised_identifiers",
    "identification_sets",
    "minimal",
    "separating_sequences",
    "state_cover",
    "suite_words",
    "to_mealy",
]
