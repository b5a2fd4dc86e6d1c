"""How large are fsmcheck's complete test suites, beside AALpy's W-method oracle?

For each machine (seed specifications and KISS2 benchmarks that are deterministic and
receptive) and each number of extra states K, the suites of ``fsmcheck testgen`` by the
W, Wp and HSI methods (tests that are prefixes of others dropped), the bound of the
construction (n·(n−1)·Σ_{i≤K+1} p^i tests), and AALpy's ``WMethodEqOracle`` with
``max_number_of_states = n + K`` run on the minimal machine against itself (a perfect
system under learning, so that it runs its whole suite): the tests it executes and
their total length. Sizes are counted, not timed (the time to generate is printed for
fsmcheck). Every suite is checked to be within the bound.

Run: ``python benchmarks/bench_testgen.py [--extra 0,1] [--machines NAME,...]``.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

from fsmcheck.analyses.testgen import METHODS, Mealy, generate_suite
from fsmcheck.lang.loader import load_file

ROOT = Path(__file__).resolve().parents[1]
KISS2 = ROOT.parent / "shared" / "corpora" / "kiss2"
if not KISS2.is_dir():
    KISS2 = Path("/work/shared/corpora/kiss2")
SEED = [("traffic_light.fsm", "TrafficLight"), ("pedestrian_light.fsm", "PedestrianLight"),
        ("signal_head.fsm", "SignalHead")]
CORPUS = ["bbtas", "dk15", "dk17", "dk27", "dk512", "dk14", "bbara", "s27"]


def aalpy_w_method(m: Mealy, extra: int) -> tuple[int, int]:
    """Tests and total length AALpy's W-method oracle runs on ``m`` against itself."""
    from aalpy.automata import MealyMachine, MealyState
    from aalpy.oracles import WMethodEqOracle
    from aalpy.SULs import AutomatonSUL

    def build() -> MealyMachine:
        states = [MealyState(f"s{i}") for i in range(m.size)]
        for i, st in enumerate(states):
            for x in range(len(m.alphabet)):
                st.transitions[x] = states[m.delta[i][x]]
                st.output_fun[x] = m.output[i][x]
        return MealyMachine(states[0], states)

    hypothesis = build()
    hypothesis.compute_prefixes()
    oracle = WMethodEqOracle(list(range(len(m.alphabet))), AutomatonSUL(build()),
                             max_number_of_states=m.size + extra)
    assert oracle.find_cex(hypothesis) is None
    return oracle.num_queries, oracle.num_steps


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--extra", default="0,1", help="numbers of extra states (default 0,1)")
    ap.add_argument("--machines", default=None, help="names to run (default all)")
    args = ap.parse_args()
    extras = [int(k) for k in args.extra.split(",")]
    machines = [(name, ROOT / "specs" / f) for f, name in SEED]
    machines += [(k, KISS2 / f"{k}.kiss2") for k in CORPUS]
    if args.machines:
        wanted = set(args.machines.split(","))
        machines = [m for m in machines if m[0] in wanted]
    header = (f"{'machine':16} {'n':>3} {'p':>3} {'K':>2}  " + "  ".join(
        f"{meth.upper() + ' tests/length':>18}" for meth in METHODS)
        + f"  {'bound tests':>12}  {'AALpy W tests/length':>21}  {'gen s':>6}")
    print(header)
    for name, path in machines:
        machine = load_file(path).machine(name)
        for k in extras:
            cells, bound, seconds, mealy = [], (0, 0), 0.0, None
            for meth in METHODS:
                start = time.perf_counter()
                suite = generate_suite(machine, meth, k)
                seconds += time.perf_counter() - start
                assert suite.size[0] <= suite.bound[0] and suite.size[1] <= suite.bound[1]
                cells.append(f"{suite.size[0]:>8,}/{suite.size[1]:<9,}")
                bound, mealy = suite.bound, suite.mealy
            assert mealy is not None
            tests, length = aalpy_w_method(mealy, k)
            print(f"{name:16} {mealy.size:>3} {len(mealy.alphabet):>3} {k:>2}  "
                  + "  ".join(cells) + f"  {bound[0]:>12,}  {tests:>10,}/{length:<10,}"
                  f"  {seconds:>6.2f}", flush=True)


if __name__ == "__main__":
    main()
