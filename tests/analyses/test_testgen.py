"""Complete test suites (fsmcheck/analyses/testgen.py) against references written here.

The mutation score: for the seed's deterministic machines and five KISS2 benchmarks, the
W, Wp and HSI suites with one extra state kill every mutant (output faults, transfer
faults, one extra state) that is not equivalent to the specification. The machines, the
mutants and the equivalence check are this file's own: the specification is read with
the plain simulator (breadth first over every input symbol), minimised by Moore's
rounds, and a mutant is equivalent when a product breadth-first search finds no
reachable pair of states that reacts differently.
"""

from __future__ import annotations

import itertools
import random
from collections import deque
from pathlib import Path

import pytest

from fsmcheck.analyses.simulate import update
from fsmcheck.analyses.testgen import (
    METHODS,
    NotTestable,
    characterisation_set,
    generate_suite,
    harmonised_identifiers,
    separating_sequences,
    state_cover,
)
from fsmcheck.lang.loader import load_file
from fsmcheck.model.machine import Machine
from fsmcheck.model.signals import symbols

ROOT = Path(__file__).resolve().parents[2]
KISS2 = ROOT.parent.parent / "shared" / "corpora" / "kiss2"
KISS2 = KISS2 if KISS2.is_dir() else Path("/work/shared/corpora/kiss2")
SEED = [("traffic_light.fsm", "TrafficLight"), ("pedestrian_light.fsm", "PedestrianLight"),
        ("refinement.fsm", "SkippedYellow"), ("refinement.fsm", "WrongOutput"),
        ("signal_head.fsm", "SignalHead"), ("intersection.fsm", "CycleMonitor")]
CORPUS = ["bbtas", "dk15", "dk17", "dk27", "dk512"]
MUTANTS_PER_MACHINE = 200

# A machine of this file: (alphabet, next state table, output table), state 0 initial.
Table = tuple[list[frozenset[str]], list[list[int]], list[list[frozenset[str]]]]


def explicit(machine: Machine) -> Table:
    """The reachable part of a deterministic machine, by the simulator's update."""
    alphabet = list(symbols(machine.inputs))
    names = [machine.initial[0]]
    index = {names[0]: 0}
    delta: list[list[int]] = []
    out: list[list[frozenset[str]]] = []
    i = 0
    while i < len(names):
        row_d, row_o = [], []
        for x in alphabet:
            r = update(machine, names[i], x)
            assert r is not None
            target, y = r
            if target not in index:
                index[target] = len(names)
                names.append(target)
            row_d.append(index[target])
            row_o.append(y)
        delta.append(row_d)
        out.append(row_o)
        i += 1
    return alphabet, delta, out


def moore_minimal(t: Table) -> Table:
    """The quotient by Moore's rounds (blocks split by outputs, then by successors)."""
    alphabet, delta, out = t
    n = len(delta)
    block = [hash(tuple(out[s])) for s in range(n)]
    while True:
        sig = [(block[s], tuple(block[delta[s][x]] for x in range(len(alphabet))))
               for s in range(n)]
        ids: dict[object, int] = {}
        new = [ids.setdefault(v, len(ids)) for v in sig]
        if len(set(new)) == len(set(block)):
            break
        block = new
    ids2: dict[int, int] = {}
    canon = [ids2.setdefault(b, len(ids2)) for b in new]  # state 0 gets block 0
    reps = {canon[s]: s for s in reversed(range(n))}
    k = len(reps)
    return (alphabet, [[canon[delta[reps[b]][x]] for x in range(len(alphabet))]
                       for b in range(k)], [list(out[reps[b]]) for b in range(k)])


def equivalent(a: Table, b: Table) -> bool:
    """Product breadth-first search from the two initial states."""
    seen = {(0, 0)}
    queue = deque(seen)
    while queue:
        s, t = queue.popleft()
        for x in range(len(a[0])):
            if a[2][s][x] != b[2][t][x]:
                return False
            nxt = (a[1][s][x], b[1][t][x])
            if nxt not in seen:
                seen.add(nxt)
                queue.append(nxt)
    return True


def outputs(t: Table, word: list[frozenset[str]]) -> list[frozenset[str]]:
    alphabet, delta, out = t
    index = {x: i for i, x in enumerate(alphabet)}
    s, ys = 0, []
    for sym in word:
        x = index[sym]
        ys.append(out[s][x])
        s = delta[s][x]
    return ys


def mutants(t: Table, rng: random.Random, count: int) -> list[Table]:
    """Output faults, transfer faults and one extra state (a copy of a state, entered by
    one redirected transition, with one fault of its own), ``count`` of them, seeded."""
    alphabet, delta, out = t
    n, p = len(delta), len(alphabet)
    used = sorted({y for row in out for y in row}, key=sorted)
    made: list[Table] = []
    for _ in range(count):
        d = [row[:] for row in delta]
        o = [row[:] for row in out]
        kind = rng.choice(["output", "transfer", "extra"])
        if kind == "extra":
            copy = rng.randrange(n)
            d.append(d[copy][:])
            o.append(o[copy][:])
            s, x = rng.randrange(n), rng.randrange(p)
            d[s][x] = n
            n2 = n + 1
            s2, x2 = n, rng.randrange(p)
            if rng.random() < 0.5:
                d[s2][x2] = rng.randrange(n2)
            else:
                o[s2][x2] = _other(o[s2][x2], used, rng)
        else:
            s, x = rng.randrange(n), rng.randrange(p)
            if kind == "output":
                o[s][x] = _other(o[s][x], used, rng)
            else:
                d[s][x] = rng.choice([q for q in range(n) if q != d[s][x]] or [d[s][x]])
        made.append((alphabet, d, o))
    return made


def _other(y: frozenset[str], used: list[frozenset[str]], rng: random.Random
           ) -> frozenset[str]:
    choices = [v for v in used if v != y]
    return rng.choice(choices) if choices else frozenset({"__fault"})


def _machines() -> list[tuple[str, Machine]]:
    out = [(name, load_file(ROOT / "specs" / f).machine(name)) for f, name in SEED]
    if KISS2.is_dir():
        out += [(k, load_file(KISS2 / f"{k}.kiss2").machine(k)) for k in CORPUS]
    return out


MACHINES = _machines()


@pytest.mark.parametrize(("name", "machine"), MACHINES, ids=[n for n, _m in MACHINES])
def test_suites_with_one_extra_state_kill_every_inequivalent_mutant(name: str,
                                                                   machine: Machine) -> None:
    spec = moore_minimal(explicit(machine))
    rng = random.Random(f"mutants of {name}")
    population = mutants(spec, rng, MUTANTS_PER_MACHINE)
    inequivalent = [m for m in population if not equivalent(spec, m)]
    assert inequivalent, "the sample holds faults"
    for method in METHODS:
        suite = generate_suite(machine, method, extra_states=1)
        assert suite.mealy.size == len(spec[1])
        assert suite.size <= suite.bound
        words = [list(suite.inputs(w)) for w in suite.tests]
        expected = [outputs(spec, w) for w in words]
        for mutant in inequivalent:
            assert any(outputs(mutant, w) != e for w, e in zip(words, expected, strict=True)), (
                f"{method} suite misses a mutant of {name}")


def test_without_extra_states_an_extra_state_fault_can_escape() -> None:
    # The guarantee is for m states: a 0-extra suite misses some one-extra-state mutant
    # of dk27 (so the mutation test above does test the extra state).
    machine = load_file(KISS2 / "dk27.kiss2").machine("dk27")
    spec = moore_minimal(explicit(machine))
    rng = random.Random(0)
    escaped = 0
    suite = generate_suite(machine, "w", extra_states=0)
    words = [list(suite.inputs(w)) for w in suite.tests]
    for mutant in mutants(spec, rng, 400):
        if len(mutant[1]) > len(spec[1]) and not equivalent(spec, mutant) and all(
                outputs(mutant, w) == outputs(spec, w) for w in words):
            escaped += 1
    assert escaped > 0


def _shortest_separating(t: Table, s: int, u: int) -> int:
    """Brute force: the length of the shortest word on which s and u differ."""
    p = len(t[0])
    for length in range(1, len(t[1]) + 1):
        for word in itertools.product(range(p), repeat=length):
            a, b = s, u
            for x in word:
                if t[2][a][x] != t[2][b][x]:
                    return length
                a, b = t[1][a][x], t[1][b][x]
    raise AssertionError("equivalent states")


@pytest.mark.parametrize("name", ["bbtas", "dk17", "dk27"])
def test_building_blocks_against_brute_force(name: str) -> None:
    machine = load_file(KISS2 / f"{name}.kiss2").machine(name)
    suite = generate_suite(machine, "w")
    m = suite.mealy
    spec = moore_minimal(explicit(machine))
    n = m.size
    # The state cover: shortest words, one per state, reaching distinct states.
    cover = state_cover(m)
    dist = {0: 0}
    queue = deque([0])
    while queue:
        s = queue.popleft()
        for t in spec[1][s]:
            if t not in dist:
                dist[t] = dist[s] + 1
                queue.append(t)
    reached = {m.state_after(w) for w in cover}
    assert reached == set(range(n))
    assert sorted(map(len, cover)) == sorted(dist.values())
    # Separating sequences: shortest, and separating.
    sep = separating_sequences(m)
    for (s, u), w in sep.items():
        assert m.outputs(w, s) != m.outputs(w, u)
        assert len(w) == _shortest_separating((list(m.alphabet), [list(r) for r in m.delta],
                                               [list(r) for r in m.output]), s, u)
    # W separates every pair; harmonised identifiers share a separating sequence.
    w_set = characterisation_set(m, sep)
    h = harmonised_identifiers(m, sep)
    for s, u in itertools.combinations(range(n), 2):
        assert any(m.outputs(w, s) != m.outputs(w, u) for w in w_set)
        assert any(m.outputs(a[:k], s) != m.outputs(a[:k], u)
                   for a in h[s] for b in h[u] for k in range(len(a) + 1) if a[:k] == b[:k])


def test_traces_replay_and_refusals() -> None:
    tl = load_file(ROOT / "specs" / "traffic_light.fsm").machine("TrafficLight")
    suite = generate_suite(tl, "hsi")
    traces = suite.traces()
    assert [t.inputs for t in traces] == [suite.inputs(w) for w in suite.tests]
    spec = explicit(tl)
    assert all(list(t.outputs) == outputs(spec, list(t.inputs)) for t in traces)
    order = load_file(ROOT / "specs" / "light_order.fsm").machine("LightOrder")
    with pytest.raises(NotTestable, match="not deterministic"):
        generate_suite(order, "w")
    with pytest.raises(ValueError, match="method"):
        generate_suite(tl, "x")  # type: ignore[arg-type]
