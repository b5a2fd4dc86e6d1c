"""How fast is language containment (``fsmcheck refines``) beside automata-lib?

Instances: random non-deterministic specifications of 1,000 to 10,000 states over 2 to
4 input signals (4 to 16 input symbols) and 2 output signals. Every state tests one or
two random signals (2 or 4 cubes of input symbols); each cube has one reaction, or two
(30%) with random outputs and targets, so the specification is non-deterministic both
in its outputs and, when two reactions share an output, in its states. The output
symbol {o0, o1} is never used by the specification.

- holds: the implementation keeps the first reaction of every cube (deterministic, a
  sub-machine of the specification: containment holds, and every reachable pair is
  explored before the answer).
- fails: the same implementation, with the reaction of one cube of a state a few
  reactions away from the initial state changed to emit {o0, o1}: containment fails,
  and the breadth-first search stops at the shortest counterexample.

automata-lib gets the same instances as NFAs over letters ``input|output`` (every state
accepting: behaviors are prefix-closed) and decides ``DFA.from_nfa(impl) <=
DFA.from_nfa(spec)``; building its NFAs is not timed, only the containment. fsmcheck is
timed from the two ``Machine`` objects (cube tables included). Verdicts are asserted to
agree; a benchmark of a wrong answer is worthless. No time limit is asserted.

Run: ``python benchmarks/bench_refinement.py [--sizes 1000,3000,10000] [--signals 2,4]``
(``--quick``: 1,000 states only; ``--timeout S``: automata-lib is stopped after S seconds
and its time shown as a lower bound ``>S``). Also generates a 10^6-line log and checks its
conformance, printing the peak memory of the streaming pass (``--log-lines N``).
"""

from __future__ import annotations

import argparse
import itertools
import json
import random
import sys
import tempfile
import time
import tracemalloc
from collections import deque
from dataclasses import replace
from pathlib import Path

from fsmcheck.analyses.conformance import check_conformance, read_log
from fsmcheck.analyses.refinement import check_containment
from fsmcheck.analyses.simulate import reactions
from fsmcheck.model.expr import Expr, Signal, conj, negate
from fsmcheck.model.machine import Machine, Symbol, Transition

OUTPUTS = ("o0", "o1")
USED_OUTPUTS: list[frozenset[str]] = [frozenset(), frozenset({"o0"}), frozenset({"o1"})]
UNUSED = frozenset(OUTPUTS)


def random_spec(n: int, k: int, seed: int) -> Machine:
    rng = random.Random(seed)
    inputs = [f"i{j}" for j in range(k)]
    states = [f"s{j}" for j in range(n)]
    transitions: list[Transition] = []
    for s in states:
        tested = rng.sample(inputs, rng.choice((1, 2)))
        for values in itertools.product((True, False), repeat=len(tested)):
            lits: list[Expr] = [Signal(t) if v else negate(Signal(t))
                                for t, v in zip(tested, values, strict=True)]
            guard = conj(*lits)
            for _ in range(2 if rng.random() < 0.3 else 1):
                transitions.append(Transition(s, rng.choice(states), guard,
                                              rng.choice(USED_OUTPUTS)))
    return Machine("Spec", tuple(inputs), OUTPUTS, tuple(states), (states[0],),
                   tuple(transitions))


def holding_impl(spec: Machine) -> Machine:
    """The first reaction of every (state, guard): a deterministic sub-machine."""
    seen: set[tuple[str, Expr]] = set()
    kept = []
    for t in spec.transitions:
        if (t.source, t.guard) not in seen:
            seen.add((t.source, t.guard))
            kept.append(t)
    return replace(spec, name="Impl", transitions=tuple(kept))


def failing_impl(impl: Machine, depth: int, seed: int) -> Machine:
    """``impl`` with one reaction, at a state ``depth`` reactions away, emitting {o0, o1}."""
    succ: dict[str, list[str]] = {}
    for t in impl.transitions:
        succ.setdefault(t.source, []).append(t.target)
    dist = {impl.initial[0]: 0}
    queue = deque(impl.initial)
    while queue:
        s = queue.popleft()
        for u in succ.get(s, []):
            if u not in dist:
                dist[u] = dist[s] + 1
                queue.append(u)
    rng = random.Random(seed)
    far = [s for s, d in dist.items() if d == depth] or [max(dist, key=dist.__getitem__)]
    victim = rng.choice(sorted(far))
    ts = list(impl.transitions)
    i = next(j for j, t in enumerate(ts) if t.source == victim)
    ts[i] = replace(ts[i], outputs=UNUSED)
    return replace(impl, name="Mutant", transitions=tuple(ts))


def symbols(names: tuple[str, ...]) -> list[Symbol]:
    return [frozenset(c) for r in range(len(names) + 1)
            for c in itertools.combinations(names, r)]


def letter(x: Symbol, y: Symbol) -> str:
    return ",".join(sorted(x)) + "|" + ",".join(sorted(y))


def to_nfa(m: Machine) -> object:
    from automata.fa.nfa import NFA

    letters = {letter(x, y) for x in symbols(m.inputs) for y in symbols(m.outputs)}
    start = "__start__"
    trans: dict[str, dict[str, set[str]]] = {s: {} for s in (*m.states, start)}
    for s in m.states:
        for x in symbols(m.inputs):
            for r in reactions(m, s, x):
                trans[s].setdefault(letter(x, r.output), set()).add(r.target)
    for s0 in m.initial:
        for lt, targets in trans[s0].items():
            trans[start].setdefault(lt, set()).update(targets)
    return NFA(states=set(trans), input_symbols=letters, transitions=trans,
               initial_state=start, final_states=set(trans))


def automata_contains(impl_nfa: object, spec_nfa: object) -> bool:
    from automata.fa.dfa import DFA

    a = DFA.from_nfa(impl_nfa, minify=False)
    b = DFA.from_nfa(spec_nfa, minify=False)
    return bool(a.issubset(b))


def _automata_child(impl: Machine, spec: Machine, queue: object) -> None:
    a, b = to_nfa(impl), to_nfa(spec)  # the encoding is not timed
    verdict, seconds = timed(automata_contains, a, b)
    queue.put((verdict, seconds))  # type: ignore[attr-defined]


def automata_timed(impl: Machine, spec: Machine, timeout: float) -> tuple[bool | None, float]:
    """automata-lib's verdict and time, in a child process stopped after ``timeout``
    seconds (then the verdict is None and the time a lower bound)."""
    import multiprocessing as mp

    ctx = mp.get_context("fork")
    queue = ctx.Queue()
    proc = ctx.Process(target=_automata_child, args=(impl, spec, queue))
    proc.start()
    try:
        verdict, seconds = queue.get(timeout=timeout + 120)  # + the untimed encoding
    except Exception:
        verdict, seconds = None, timeout
    proc.join(1)
    if proc.is_alive():
        proc.kill()
        proc.join()
    return verdict, seconds


def timed(f, *args):  # type: ignore[no-untyped-def]
    t0 = time.perf_counter()
    out = f(*args)
    return out, time.perf_counter() - t0


def bench(n: int, k: int, seed: int, timeout: float) -> list[dict[str, object]]:
    spec = random_spec(n, k, seed)
    impl = holding_impl(spec)
    mutant = failing_impl(impl, depth=3, seed=seed)
    rows = []
    for case, m in (("holds", impl), ("fails", mutant)):
        ours, t_ours = timed(check_containment, m, spec)
        assert ours.holds == (case == "holds"), (case, ours.status)
        theirs, t_theirs = automata_timed(m, spec, timeout)
        assert theirs is None or theirs == ours.holds, (case, ours.status, theirs)
        steps = len(ours.counterexample.steps) if ours.counterexample else None
        bound = ">" if theirs is None else ""
        rows.append({"states": n, "symbols": 2 ** k, "case": case,
                     "transitions": len(spec.transitions), "pairs": ours.pairs,
                     "cex_len": steps, "fsmcheck_s": round(t_ours, 4),
                     "automata_lib_s": f"{bound}{t_theirs:.2f}",
                     "ratio": f"{bound}{t_theirs / t_ours:.0f}"})
    return rows


def bench_log(lines: int) -> dict[str, object]:
    """A generated log of ``lines`` reactions of a small spec, checked while streaming."""
    from fsmcheck.lang.loader import load_text

    spec = load_text("""machine LightOrder {
    input  timeR, timeG, timeY, isCar
    output sigR, sigG, sigY
    states red, green, yellow
    initial red
    red    -> red    / sigR
    red    -> green  / sigG
    green  -> green  / sigG
    green  -> yellow / sigY
    yellow -> yellow / sigY
    yellow -> red    / sigR
}""").machine("LightOrder")
    rng = random.Random(7)
    order = ["red", "green", "yellow"]
    out = {"red": "sigR", "green": "sigG", "yellow": "sigY"}
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / "log.jsonl"
        state = 0
        with path.open("w") as f:
            for _ in range(lines):
                x = sorted(s for s in spec.inputs if rng.random() < 0.3)
                if rng.random() < 0.2:
                    state = (state + 1) % 3
                f.write(json.dumps({"input": x, "output": [out[order[state]]]}) + "\n")
        size = path.stat().st_size
        tracemalloc.start()
        r, t = timed(check_conformance, spec, read_log(spec, str(path)))
        peak = tracemalloc.get_traced_memory()[1]
        tracemalloc.stop()
    assert r.holds and r.reactions == lines, r.message
    return {"lines": lines, "log_bytes": size, "seconds": round(t, 2),
            "peak_python_bytes": peak}


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--sizes", default="1000,3000,10000")
    p.add_argument("--signals", default="2,4", help="input signals (2: 4 symbols, 4: 16)")
    p.add_argument("--seed", type=int, default=1)
    p.add_argument("--quick", action="store_true", help="1,000 states only")
    p.add_argument("--log-lines", type=int, default=1_000_000)
    p.add_argument("--timeout", type=float, default=120,
                   help="stop automata-lib after this many seconds (a lower bound)")
    args = p.parse_args()
    sizes = [1000] if args.quick else [int(s) for s in args.sizes.split(",")]
    print(f"{'states':>7} {'symbols':>7} {'case':>5} {'trans':>7} {'pairs':>7} "
          f"{'cex':>4} {'fsmcheck s':>11} {'automata s':>11} {'ratio':>7}")
    for n in sizes:
        for k in (int(s) for s in args.signals.split(",")):
            for row in bench(n, k, args.seed, args.timeout):
                print(f"{row['states']:>7} {row['symbols']:>7} {row['case']:>5} "
                      f"{row['transitions']:>7} {row['pairs']:>7} "
                      f"{row['cex_len'] if row['cex_len'] is not None else '-':>4} "
                      f"{row['fsmcheck_s']:>11} {row['automata_lib_s']:>11} "
                      f"{row['ratio']:>6}x", flush=True)
    if args.log_lines:
        lg = bench_log(args.log_lines)
        print(f"conform: {lg['lines']} reactions ({lg['log_bytes']} bytes of JSON lines) in "
              f"{lg['seconds']} s, peak Python memory {lg['peak_python_bytes'] / 1e6:.2f} MB",
              file=sys.stdout)


if __name__ == "__main__":
    main()
