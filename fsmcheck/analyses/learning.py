"""Black-box learning: a Mealy machine of an implementation, by AALpy's L* or KV.

The learner asks *membership queries* (the outputs of the target on an input word, from
a reset) through a :class:`~.blackbox.QueryCache`, and *equivalence queries* answered by
testing: each hypothesis gets fsmcheck's own complete test suite (:mod:`.testgen`, W, Wp
or HSI with ``extra_states``), then ``random_tests`` seeded random tests (an access
sequence, a random middle of up to ``random_length`` symbols, a sequence of the
hypothesis's characterisation set). The first test on which the target and the
hypothesis differ is the counterexample; a hypothesis that passes every test is the
learned model. The suite makes the model exact for targets of at most (hypothesis
states + ``extra_states``) states; the random tests reach deeper (a fault after the
fifth cycle of a light needs words of some forty reactions).

The input alphabet is the specification's input symbols; outputs are the signals the
target emits. The model is a :class:`~fsmcheck.model.machine.Machine` whose guards are
the symbols of each move, merged into cubes (the largest group of a state is its
``else``).

AALpy is an optional dependency (``pip install 'fsmcheck[learn]'``).
"""

from __future__ import annotations

import random
import time
from collections.abc import Sequence
from dataclasses import dataclass, replace
from typing import Any, Literal

from ..engine.limits import Budget, Limits, as_budget
from ..errors import Diagnostic, FsmUsageError
from ..model import expr as E
from ..model.fsm_text import is_identifier
from ..model.machine import Machine, Symbol, Transition, resolve_else
from .blackbox import QueryCache, TargetError, inputs_text
from .testgen import (
    Mealy,
    Method,
    Word,
    alphabet_of,
    characterisation_set,
    minimal,
    separating_sequences,
    state_cover,
    suite_words,
)

Algorithm = Literal["lstar", "kv"]
ALGORITHMS: tuple[Algorithm, ...] = ("lstar", "kv")
ALGORITHM_NAMES = {"lstar": "L*", "kv": "KV"}


def require_aalpy() -> Any:
    """The ``aalpy`` module, or a usage error that says how to install it."""
    try:
        import aalpy
    except ImportError:
        raise FsmUsageError(Diagnostic("fsmcheck learn needs AALpy, which is not installed",
                                       None, "pip install 'fsmcheck[learn]'")) from None
    return aalpy


@dataclass(frozen=True, slots=True)
class Learned:
    """The learned model and what learning cost.

    ``membership_queries`` counts the learner's queries, ``equivalence_queries`` the
    hypotheses tested, ``tests`` the tests run for them; ``cache`` counts what reached
    the target (runs, reactions, seconds) and the queries answered from the cache.
    """

    machine: Machine
    mealy: Mealy
    algorithm: Algorithm
    membership_queries: int
    equivalence_queries: int
    tests: int
    cache: QueryCache
    seconds: float


def learn(cache: QueryCache, spec: Machine, *, algorithm: Algorithm = "lstar",
          method: Method = "w", extra_states: int = 1, random_tests: int = 1000,
          random_length: int = 64, seed: int = 0, name: str = "Learned",
          limits: Limits | Budget | None = None) -> Learned:
    """Learn a Mealy machine of the target behind ``cache`` over ``spec``'s input symbols.

    Raises
    ------
    TargetError
        When the target raises, crashes, hangs or answers something that is not a symbol.
    LimitReached
        When a limit (checked before every query) stops learning.
    """
    require_aalpy()
    from aalpy.base import SUL, Oracle
    from aalpy.learning_algs import run_KV, run_Lstar

    # Progress reports count states: a learner has none to report (max_states counts
    # membership queries).
    if isinstance(limits, Limits):
        limits = replace(limits, progress=None)
    budget = as_budget(limits)
    alphabet = alphabet_of(spec)
    letters = list(range(len(alphabet)))
    start = time.perf_counter()

    class Sul(SUL):  # type: ignore[misc]
        """The cached target, its letters the indices of the alphabet's symbols."""

        def __init__(self) -> None:
            super().__init__()
            self.word: list[int] = []

        def query(self, word: Sequence[int]) -> list[Symbol]:
            budget.require(self.num_queries)
            self.num_queries += 1
            self.num_steps += len(word)
            return cache.query([alphabet[i] for i in word])

        def pre(self) -> None:
            self.word = []

        def post(self) -> None:
            pass

        def step(self, letter: int | None) -> Symbol:
            if letter is None:
                return frozenset()
            self.word.append(letter)
            return cache.query([alphabet[i] for i in self.word])[-1]

    rng = random.Random(seed)

    class SuiteOracle(Oracle):  # type: ignore[misc]
        """Equivalence by testing: the hypothesis's complete suite, then random tests."""

        def __init__(self, sul: Sul) -> None:
            super().__init__(letters, sul)
            self.rounds = 0
            self.tests = 0

        def find_cex(self, hypothesis: Any) -> tuple[int, ...] | None:
            self.rounds += 1
            m = minimal(_mealy_of(hypothesis, alphabet, spec.name), budget)
            for word in suite_words(m, method, extra_states, budget):
                found = self._differs(m, word)
                if found is not None:
                    return found
            cover = state_cover(m)
            w_set = characterisation_set(m, separating_sequences(m, budget))
            for _ in range(random_tests):
                middle = tuple(rng.randrange(len(letters))
                               for _ in range(rng.randint(1, random_length)))
                word = (*rng.choice(cover), *middle, *rng.choice(w_set))
                found = self._differs(m, word)
                if found is not None:
                    return found
            return None

        def _differs(self, m: Mealy, word: Word) -> tuple[int, ...] | None:
            budget.require(sul.num_queries)
            self.tests += 1
            got = cache.query(m.symbols(word))
            want = m.outputs(word)
            for i, (a, b) in enumerate(zip(got, want, strict=True)):
                if a != b:
                    return tuple(word[:i + 1])
            return None

    sul = Sul()
    oracle = SuiteOracle(sul)
    run = run_Lstar if algorithm == "lstar" else run_KV
    hypothesis = run(letters, sul, oracle, automaton_type="mealy",
                     cache_and_non_det_check=False, print_level=0)
    mealy = minimal(_mealy_of(hypothesis, alphabet, spec.name), budget)
    machine = to_machine(mealy, spec, name)
    return Learned(machine, mealy, algorithm, sul.num_queries, oracle.rounds, oracle.tests,
                   cache, time.perf_counter() - start)


def _mealy_of(hypothesis: Any, alphabet: Sequence[Symbol], name: str) -> Mealy:
    """An AALpy Mealy machine (letters: alphabet indices) as a :class:`Mealy`, states
    numbered breadth first from the initial one."""
    number = {id(hypothesis.initial_state): 0}
    order = [hypothesis.initial_state]
    i = 0
    while i < len(order):
        for x in range(len(alphabet)):
            t = order[i].transitions[x]
            if id(t) not in number:
                number[id(t)] = len(order)
                order.append(t)
        i += 1
    return Mealy(name, tuple(alphabet), tuple(f"s{k}" for k in range(len(order))),
                 tuple(tuple(number[id(s.transitions[x])] for x in range(len(alphabet)))
                       for s in order),
                 tuple(tuple(frozenset(s.output_fun[x]) for x in range(len(alphabet)))
                       for s in order))


# -- the model as a machine -------------------------------------------------------------------


Cube = tuple[tuple[str, bool], ...]  # sorted (signal, present) literals


def _merge(minterms: list[Cube]) -> list[Cube]:
    """Prime cubes covering exactly ``minterms`` (Quine–McCluskey's merging of cubes that
    differ in one literal), then a greedy cover of the minterms."""
    level = set(minterms)
    primes: set[Cube] = set()
    while level:
        merged: set[Cube] = set()
        used: set[Cube] = set()
        items = sorted(level)
        for a in items:
            for b in items:
                if a >= b or len(a) != len(b):
                    continue
                diff = [i for i, (la, lb) in enumerate(zip(a, b, strict=True)) if la != lb]
                if len(diff) == 1 and a[diff[0]][0] == b[diff[0]][0]:
                    merged.add(a[:diff[0]] + a[diff[0] + 1:])
                    used.update((a, b))
        primes |= level - used
        level = merged
    want = set(minterms)
    chosen: list[Cube] = []
    while want:
        best = max(sorted(primes), key=lambda c: sum(_covers(c, m) for m in want))
        chosen.append(best)
        want = {m for m in want if not _covers(best, m)}
    return chosen


def _covers(cube: Cube, minterm: Cube) -> bool:
    return set(cube) <= set(minterm)


def guard_of(group: Sequence[Symbol], inputs: Sequence[str]) -> E.Expr:
    """A guard that holds on exactly the symbols of ``group`` (among valid symbols)."""
    minterms = [tuple(sorted((s, s in x) for s in inputs)) for x in group]
    rank = {s: i for i, s in enumerate(inputs)}
    return E.disj(*(E.conj(*(E.Signal(s) if v else E.negate(E.Signal(s))
                             for s, v in sorted(c, key=lambda lit: rank[lit[0]])))
                    for c in _merge(minterms)))


def to_machine(m: Mealy, spec: Machine, name: str) -> Machine:
    """The learned Mealy machine as a machine over ``spec``'s inputs: per state, one
    transition per (target, output), its guard the symbols that take it, the largest
    group written as ``else``."""
    extra = sorted({o for row in m.output for y in row for o in y} - set(spec.outputs))
    bad = [o for o in extra if not is_identifier(o)]
    if bad:
        raise TargetError(Diagnostic(f"the target emits {bad[0]!r}, which is not a signal "
                                     "name"))
    out: list[Transition] = []
    for s in range(m.size):
        groups: dict[tuple[int, Symbol], list[Symbol]] = {}
        for x, sym in enumerate(m.alphabet):
            groups.setdefault((m.delta[s][x], m.output[s][x]), []).append(sym)
        moves = sorted(groups.items(), key=lambda kv: -len(kv[1]))
        for i, ((t, y), syms) in enumerate(moves):
            if len(moves) == 1:
                guard: E.Expr = E.conj()
            else:
                guard = guard_of(syms, spec.inputs)
            out.append(Transition(m.names[s], m.names[t], guard, y, is_else=i == 0
                                  and len(moves) > 1))
    return Machine(name, spec.inputs, (*spec.outputs, *extra), m.names, (m.names[0],),
                   resolve_else(out))


def replay(cache: QueryCache, inputs: Sequence[Symbol], expected: Sequence[Symbol]
           ) -> list[Symbol]:
    """Run ``inputs`` on the target itself (not from the cache) and check that it reacts
    with ``expected`` (the learned model's outputs); the target's outputs.

    Raises
    ------
    TargetError
        When the target does not: learning missed a difference (more states than the
        oracle assumed, or a non-deterministic target).
    """
    got = cache.run(inputs)
    if list(got) != list(expected):
        raise TargetError(Diagnostic(
            f"target {cache.target.description} does not replay the counterexample: on the "
            f"inputs {inputs_text(inputs)} it answered differently this time",
            None, "the target may be non-deterministic, or have more states than the "
                  "equivalence oracle assumed (--extra-states, --random-tests)"))
    return got


__all__ = ["ALGORITHMS", "ALGORITHM_NAMES", "Algorithm", "Learned", "guard_of", "learn",
           "replay", "require_aalpy", "to_machine"]
