"""Benchmark the partitioned search (fsmcheck/engine/parallel.py, shared.py): speed-up on worker
processes, the exchange volume per level, and a projection to a cluster.

1. **Speed-up**: lights N K (default 4 20: 12.96 M states, depth 78) searched by the
   single search and by the partitioned search on forked worker processes: 2 sharing
   memory (fsmcheck/engine/shared.py), and 1 and 2 owning states by a hash: each search
   once per round, in turn, for ``--repeat`` rounds (default 5), the fastest of each
   kept, with the load average (``os.getloadavg``) read before each, and what other
   processes used of the cores while each ran (the machine's busy CPU in ``/proc/stat``,
   the hypervisor's steal included, less this process's and its workers'; the load
   average cannot say, as it counts the benchmark's own search before). Each time counts
   the search and the release of the states it stored (the partitioned searches release
   theirs before they return). The speed-up is the fastest against the fastest, and the
   median of each round's own ratio. The machine is shared: measure when the cores are
   free (the script says when other processes used more than a tenth of a core during
   a search).
   Then ``check never`` of a property of reactions on lights N K, and ``check ltl`` of a
   safety property on lights ``--safety`` (default 4 16: 12.4 M product states), both
   holding, on one worker and on 2 worker processes.
2. **Exchange volume**: what the 2-worker run of owners sent between workers, per level (the
   successors sent to their owners, 24 bytes per reaction that crosses: target, key and
   source; the keys and ranks of the ranking, 16 bytes per new state that crosses).
3. **Simulation and projection**: the same search on ``--parts`` (default 16) simulated
   partitions in this process, each partition's steps timed on their own, and the
   exchange counted; from it, the time and memory of a search of ``--states`` (default
   10^10) states on ``--machines`` (default 16) machines, under the assumptions printed
   with the result (cores per machine, network bandwidth, per-level latency, depth).

Run: ``python benchmarks/bench_parallel.py [--lights 4 20] [--repeat 5] [--parts 16]
[--simulate 4 12]``. Figures, not assertions: the tests check the answers.
"""

from __future__ import annotations

import argparse
import importlib
import math
import os
import re
import time
from typing import Any

from bench_lights import lights_text  # type: ignore[import-not-found]

from fsmcheck.engine.model import StateSpace
from fsmcheck.engine.parallel import EXCHANGING, LocalExchange, explore_partitioned
from fsmcheck.engine.search import Search, explore
from fsmcheck.lang.loader import load_text

# The projection's assumptions (printed with it).
CORES = 16  # cores per machine, one partition each
BANDWIDTH = 1.25e9  # bytes/s each machine sends and receives at once (10 Gbit/s)
STEP_LATENCY = 0.005  # seconds per step of a level (4 steps: Dask round trips on a LAN)
STEPS = 4  # steps per level: expand, merge, rank, settle
DEPTH = 1_000  # levels of the projected search
VISITED = 8  # bytes per state of a sorted visited set (a bitmap is impossible at 10^10)
STORED = 16  # bytes per state an owner keeps: its packed code and its parent's
MEMCPY = 5e9  # bytes/s a core copies (the sorted visited set's merge each level)


def load() -> float:
    return os.getloadavg()[0]


def machine_cpu() -> float:
    """Seconds of CPU the machine's cores have been busy since boot, time stolen by the
    hypervisor included (``/proc/stat``; NaN where there is none)."""
    try:
        with open("/proc/stat", encoding="ascii") as f:
            fields = [int(x) for x in f.readline().split()[1:9]]
    except (OSError, ValueError):
        return math.nan
    user, nice, system, _idle, _iowait, irq, softirq, steal = fields
    return (user + nice + system + irq + softirq + steal) / os.sysconf("SC_CLK_TCK")


def own_cpu() -> float:
    """Seconds of CPU this process and its children (the worker processes, once
    stopped) have used."""
    t = os.times()
    return t.user + t.system + t.children_user + t.children_system


class Others:
    """What else used the cores while a search ran: the machine's busy CPU less this
    process's and its workers', as a share of one core. (The load average cannot say:
    it counts the benchmark's own processes of the search before.)"""

    def __init__(self) -> None:
        self.most = 0.0

    def __enter__(self) -> Others:
        self.start = (machine_cpu(), own_cpu(), time.perf_counter())
        return self

    def __exit__(self, *_exc: object) -> None:
        machine, own, wall = self.start
        other = (machine_cpu() - machine) - (own_cpu() - own)
        self.most = max(self.most, other / max(time.perf_counter() - wall, 1e-9))

    def __str__(self) -> str:
        return "unknown" if math.isnan(self.most) else f"{max(self.most, 0.0):.0%} of a core"


def space_of(n: int, k: int) -> StateSpace:
    return StateSpace(load_text(lights_text(n, k), f"<lights {n} {k}>").systems["Lights"])


def speedup(n: int, k: int, rounds: int) -> Search:
    """Each search once per round, in turn (so that a slower spell of the machine falls
    on all of them alike), and the fastest of each."""
    space = space_of(n, k)
    searches: list[tuple[str, Any]] = [
        ("single search", lambda: explore(space)),
        ("2 workers, shared memory",
         lambda: explore_partitioned(space, parts=2, where="processes")),
        ("1 worker process, owner partition",
         lambda: explore_partitioned(space, parts=1, where="processes", shared=False)),
        ("2 worker processes, owner partitions",
         lambda: explore_partitioned(space, parts=2, where="processes", shared=False))]
    times: list[list[float]] = [[] for _ in searches]
    loads: list[float] = []
    others = Others()
    sizes: set[tuple[int, int, int]] = set()  # states, reactions, depth: one for all
    exchanged: Search | None = None
    for _ in range(rounds):
        for k_, (_label, search) in enumerate(searches):
            loads.append(load())
            with others:
                start = time.perf_counter()
                found = search()
                sizes.add((found.count, found.transitions, found.depth))
                if k_ == 3:
                    exchanged = found  # (a partitioned search keeps only its counts)
                # the single search's states are not held while the next one runs;
                # freeing them is timed, as the partitioned searches free theirs in the
                # call
                del found
                times[k_].append(time.perf_counter() - start)
    assert len(sizes) == 1 and exchanged is not None, sizes
    count, transitions, depth = sizes.pop()
    print(f"lights {n} {k}: {count:,} states, {transitions:,} reactions, "
          f"depth {depth}; the fastest of {rounds} rounds (load {min(loads):.2f} to "
          f"{max(loads):.2f}; other processes used at most {others} during a search)")
    base = min(times[0])
    for (label, _s), t in zip(searches, times, strict=True):
        # the fastest against the fastest; and the median of each round's own ratio
        rounds_ = sorted(a / b for a, b in zip(times[0], t, strict=True))
        ratio = "" if t is times[0] else \
            f"  speed-up {base / min(t):.2f}x (round by round: median " \
            f"{rounds_[len(rounds_) // 2]:.2f}x)"
        print(f"  {label + ':':40} {min(t):6.2f} s  (median {sorted(t)[len(t) // 2]:.2f} s)"
              f"{ratio}")
    if others.most > 0.1:
        print("  (other processes were using the cores: these figures are low)")
    return exchanged


SAFETY = "G (sigY1 -> X (sigY1 || sigR1))"  # holds: the whole product is searched
NEVER = "sigG1 && sigG2 && sigG3 && sigG4 && sigY1"  # holds: every reaction is looked at


def checks(n: int, k: int, safety_n: int, safety_k: int, rounds: int) -> None:
    """``check never`` (a property of reactions) on lights N K and ``check ltl`` of a
    safety property on lights ``safety_n`` ``safety_k``, each on one worker and on 2
    worker processes (in turn, round by round, the fastest of each); both hold, so each
    search goes to the end."""
    from fsmcheck.analyses.invariants import check_never
    from fsmcheck.engine.workers import Workers, use_workers
    from fsmcheck.lang import formula as T
    from fsmcheck.model import expr as E
    from fsmcheck.temporal.ltl import check_ltl

    lights = load_text(lights_text(n, k), f"<lights {n} {k}>").systems["Lights"]
    other = load_text(lights_text(safety_n, safety_k),
                      f"<lights {safety_n} {safety_k}>").systems["Lights"]
    guard = E.And(tuple(E.Signal(x.strip()) for x in NEVER.split("&&")))
    f = T.parse(SAFETY)
    runs: list[tuple[str, Any]] = [
        (f"check never {NEVER}, lights {n} {k}", lambda: check_never(lights, guard)),
        (f"check ltl {SAFETY}, lights {safety_n} {safety_k}", lambda: check_ltl(other, f))]
    for title, check in runs:
        times: list[list[float]] = [[], []]
        results: list[Any] = []
        for _ in range(rounds):
            results = []
            for j, count in enumerate((1, 2)):
                workers = Workers(count)
                with use_workers(workers):
                    start = time.perf_counter()
                    results.append(check())
                    times[j].append(time.perf_counter() - start)
                if count == 2:
                    assert workers.used and workers.used[0].startswith("partitioned"), \
                        workers.used
        assert (results[0].status, results[0].message) == \
            (results[1].status, results[1].message)
        sized = re.search(r"\(([\d,]+ (?:product )?states[^)]*)\)", results[0].message)
        print(f"\n{title}: {results[0].status}"
              f"{f' ({sized.group(1)})' if sized else ''}")
        for label, t in zip(("one worker", "2 workers, shared memory"), times,
                            strict=True):
            ratio = f"  speed-up {min(times[0]) / min(t):.2f}x" if t is times[1] else ""
            print(f"  {label + ':':40} {min(t):6.2f} s  (median "
                  f"{sorted(t)[len(t) // 2]:.2f} s){ratio}")


def exchange(parted: Search) -> None:
    p = parted.parallel
    assert p is not None
    levels = p["levels"]
    total = p["bytes_exchanged"]
    print(f"  exchanged by 2 workers: {total / 1e6:,.1f} MB in {len(levels)} levels, "
          f"{total / parted.count:.1f} bytes per state, "
          f"{total / parted.transitions:.1f} per reaction")
    big = max(levels, key=lambda x: x["bytes"])
    print(f"  largest level: depth {big['depth']}, {big['frontier']:,} states expanded, "
          f"{big['new']:,} new, {big['bytes'] / 1e6:.1f} MB exchanged")
    print("  per level (depth: MB):", ", ".join(
        f"{x['depth']}: {x['bytes'] / 1e6:.1f}" for x in levels[::max(1, len(levels) // 12)]))


class TimedExchange(LocalExchange):
    """Simulated partitions, each one's steps timed on their own."""

    def __init__(self, *args: Any) -> None:
        super().__init__(*args)
        self.seconds = [0.0] * self.parts

    def run(self, steps: Any) -> list[list[dict[str, Any]]]:
        out: list[list[dict[str, Any]]] = []
        for method, args in steps:
            done = []
            for p, part in enumerate(self.partitions):
                start = time.process_time()
                done.append(getattr(part, method)(*args))
                self.seconds[p] += time.process_time() - start
            if method in EXCHANGING:
                for q, part in enumerate(self.partitions):
                    part.deliver([parcels[q] for _s, parcels in done])
            out.append([summary for summary, _p in done])
        return out


def simulate(n: int, k: int, parts: int, states: float, machines: int) -> None:
    from fsmcheck.engine import parallel

    space = space_of(n, k)
    timed: list[TimedExchange] = []

    def opened(task: Any, where: Any = None) -> TimedExchange:
        timed.append(TimedExchange(task))
        return timed[-1]

    original = parallel.open_exchange
    parallel.open_exchange = opened  # type: ignore[assignment]
    try:
        s = explore_partitioned(space, parts=parts, where="simulated")
    finally:
        parallel.open_exchange = original
    p = s.parallel
    assert p is not None
    seconds = timed[0].seconds
    cpu = sum(seconds)
    per_state = cpu / s.count  # CPU seconds per state, all partitions together
    crossing = p["bytes_exchanged"] / s.count  # bytes sent between partitions per state
    memory = max(p["worker_memory"])
    print(f"\nsimulated: lights {n} {k} on {parts} partitions in one process: "
          f"{s.count:,} states, depth {s.depth}")
    print(f"  CPU {cpu:.2f} s in all ({per_state * 1e9:.0f} ns per state), the busiest "
          f"partition {max(seconds):.2f} s, the idlest {min(seconds):.2f} s "
          f"(balance {min(seconds) / max(seconds):.2f})")
    print(f"  exchanged {p['bytes_exchanged'] / 1e6:,.1f} MB: {crossing:.1f} bytes per state "
          f"({parts - 1}/{parts} of what is sent crosses)")
    from fsmcheck.engine import vector

    each = space.size if space.size <= vector.BYTEMAP_STATES else space.size / 8
    kind = "a byte" if space.size <= vector.BYTEMAP_STATES else "a bit"
    print(f"  memory per partition {memory / 1e6:.1f} MB (visited sets of {kind} per "
          f"possible state here: {each / 1e6:.1f} MB each)")
    cores = machines * CORES
    sent = p["bytes_exchanged"] / s.count * parts / (parts - 1)  # per state, to anyone
    wire = sent * (machines - 1) / machines  # what leaves a machine (16 partitions each)
    compute = states * per_state / cores
    network = states * wire / (machines * BANDWIDTH)
    latency = DEPTH * STEPS * STEP_LATENCY
    # A sorted visited set takes each level's new codes by a merge that copies it: on
    # average half of a partition's final set, once per level, at MEMCPY bytes/s.
    merges = DEPTH * (states / cores * VISITED / 2) / MEMCPY
    stored = states * (STORED + VISITED) / machines
    level = states / DEPTH  # an average level's new states
    parcels = level * (s.transitions / s.count) * 24 * 2 / machines  # sent and received
    print(f"\nprojection: {states:.0e} states on {machines} machines of {CORES} cores "
          f"({cores} partitions, one per core)")
    print(f"  assumptions: {per_state * 1e9:.0f} ns of CPU per state (measured above: the "
          f"same kind of model, {s.transitions / s.count:.2f} reactions per state); "
          f"{sent:.1f} bytes sent per state, of which {wire:.1f} leave the machine; "
          f"{BANDWIDTH * 8 / 1e9:.0f} Gbit/s per machine; {STEP_LATENCY * 1e3:.0f} ms per "
          f"step x {STEPS} steps x {DEPTH:,} levels; {STORED + VISITED} bytes per state "
          f"stored (code, parent's code, sorted visited set)")
    total = compute + merges + network + latency
    print(f"  time: compute {compute:,.0f} s + visited-set merges {merges:,.0f} s + "
          f"network {network:,.0f} s + latency {latency:,.0f} s = {total:,.0f} s "
          f"({total / 60:,.1f} min) if none overlaps")
    print(f"  memory per machine: {stored / 2**30:,.1f} GiB stored + "
          f"{parcels / 2**30:,.2f} GiB of parcels for an average level "
          f"({level:,.0f} states; in proportion for a larger one)")


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--lights", nargs=2, type=int, default=[4, 20], metavar=("N", "K"))
    p.add_argument("--repeat", type=int, default=5)
    p.add_argument("--parts", type=int, default=16)
    p.add_argument("--simulate", nargs=2, type=int, default=[4, 12], metavar=("N", "K"))
    p.add_argument("--states", type=float, default=1e10)
    p.add_argument("--machines", type=int, default=16)
    p.add_argument("--safety", nargs=2, type=int, default=[4, 16], metavar=("N", "K"))
    p.add_argument("--no-speedup", action="store_true", help="only the simulation")
    args = p.parse_args()
    importlib.import_module("numpy")  # its one-time import is start-up, not search
    print(f"load average at start: {load():.2f} ({os.cpu_count()} cores)")
    if not args.no_speedup:
        exchange(speedup(*args.lights, args.repeat))
        checks(*args.lights, *args.safety, args.repeat)
    simulate(*args.simulate, args.parts, args.states, args.machines)


if __name__ == "__main__":
    main()
