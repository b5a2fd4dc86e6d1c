"""Benchmark: ``--engine bdd`` on the two workloads of the other benchmarks, beside the
explicit engine and IC3.

- ``token N``: N traffic lights (timers 0..19) that share a token
  (``bench_temporal.token_lights_text``): about 10^16 combinations of modes and values
  for N = 8, 10^60 for N = 32, of which only 41 N + 3 are reachable, on one cycle of
  that many reactions (the diameter is the whole state space: every BDD fixpoint needs
  that many steps).
- ``lights N K``: N independent lights with timers 0..K-1 and a car sensor each
  (``bench_lights.lights_text``): (3K)^N reachable states, a diameter of about 3K.

Each row is one check with its verdict, time, and the BDD manager's peak of live nodes
(CUDD through ``dd.cudd``; the engine says which backend it ran on):

- ``never two green`` (token) / ``never sigG1 && sigY1`` (lights): BDD reachability, and
  beside it IC3 (``--engine pdr``, :mod:`fsmcheck.compile.z3ic3`) on the token lights;
- ``ctl AG AF l0.green`` (token) / ``ctl AG AF l1.green`` with ``fair isCar1`` (lights);
- ``ltl G F sigG0`` with ``fair sigY1`` (token) / ``ltl G F sigG1`` with
  ``fair isCar1`` (lights): the tableau of Clarke, Grumberg and Hamaguchi with fair EG;
- the explicit engine on the same LTL check, under the same time limit and a memory
  limit of 4 GiB (its limit: where it stops, and how many states it had explored).

Run: ``python benchmarks/bench_bdd.py token 8 16 32 64`` or
``python benchmarks/bench_bdd.py lights 4 4 8 4 11 4`` (pairs N K);
``--timeout S`` bounds each check (default 60 s). Keep runs short on a shared machine.
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

from bench_lights import lights_text
from bench_temporal import token_lights_text

from fsmcheck.analyses.statespace import Subject
from fsmcheck.engine.limits import Limits
from fsmcheck.lang import formula as T
from fsmcheck.lang.loader import load_text
from fsmcheck.model import expr as E
from fsmcheck.results import CheckResult
from fsmcheck.symbolic.bdd_ctl import check_ctl_bdd
from fsmcheck.symbolic.bdd_ltl import check_ltl_bdd
from fsmcheck.symbolic.bdd_reach import check_never_bdd
from fsmcheck.symbolic.engines import check_never_symbolic
from fsmcheck.temporal.fairness import Fairness
from fsmcheck.temporal.ltl import check_ltl

MEMORY = 4 << 30  # the explicit engine's memory limit here


def row(model: str, check: str, engine: str, run: object) -> None:
    start = time.perf_counter()
    try:
        r = run()  # type: ignore[operator]
    except Exception as err:  # an internal error of an engine: a row, not a crash
        r = CheckResult("error", f"stopped at {type(err).__name__}: {err}")  # type: ignore[arg-type]
    assert isinstance(r, CheckResult)
    seconds = time.perf_counter() - start
    stats = dict(r.statistics or {})
    peak = f"{stats['peak_nodes']:>9,}" if "peak_nodes" in stats else " " * 9
    states = stats.get("states")
    size = f"{states:.2e}" if isinstance(states, int) and states else ""
    how = ""
    if r.status == "unknown":
        how = " (" + r.message.split("stopped at ")[-1][:70] + ")"
    print(f"| {model:<14} | {check:<34} | {engine:<8} | {r.status:<7} | {seconds:8.2f} | "
          f"{peak} | {size:>9} |{how}", flush=True)


def always_eventually(atom: E.Expr) -> T.Formula:
    return T.Quantified("A", T.Always(T.Quantified("A", T.Eventually(T.Atom(atom)))))


def bench(model: str, system: Subject, invariant: E.Expr, inv_text: str, green: E.Expr,
          signal: str, fair: Fairness, timeout: float, ic3: bool) -> None:
    limits = Limits(timeout=timeout)
    row(model, inv_text, "bdd", lambda: check_never_bdd(system, invariant, limits))
    if ic3:
        row(model, inv_text, "pdr", lambda: check_never_symbolic(
            system, invariant, "pdr", Limits(timeout=timeout)))
    ctl = always_eventually(green)
    shown = f"ctl {T.to_string(ctl)}, fair {E.to_text(fair.guards[0])}"
    row(model, shown[:34], "bdd", lambda: check_ctl_bdd(system, ctl, fair, limits))
    ltl = T.Always(T.Eventually(T.Atom(E.Signal(signal))))
    shown = f"ltl G F {signal}, fair {E.to_text(fair.guards[0])}"
    row(model, shown[:34], "bdd", lambda: check_ltl_bdd(system, ltl, fair, limits))
    row(model, shown[:34], "explicit", lambda: check_ltl(
        system, ltl, fair, Limits(timeout=timeout, max_memory=MEMORY)))


def main(argv: list[str]) -> None:
    timeout = 60.0
    if "--timeout" in argv:
        i = argv.index("--timeout")
        timeout = float(argv[i + 1])
        argv = argv[:i] + argv[i + 2:]
    kind, numbers = argv[0], [int(a) for a in argv[1:]]
    print("| model          | check                              | engine   | verdict |   time s "
          "| peak nodes |  states  |")
    print("|---|---|---|---|---|---|---|")
    if kind == "token":
        for n in numbers or [8, 16, 32]:
            system = load_text(token_lights_text(n, 20), "<token>").systems["Lights"]
            two = E.disj(*(E.And((E.InState("green", f"l{i}"), E.InState("green", f"l{j}")))
                           for i in range(n) for j in range(i + 1, n)))
            bench(f"token {n}", system, two, "never two green", E.InState("green", "l0"),
                  "sigG0", Fairness((E.Signal("sigY1"),)), timeout, ic3=True)
        return
    pairs = list(zip(numbers[::2], numbers[1::2], strict=True)) or [(4, 4), (8, 4), (11, 4)]
    for n, k in pairs:
        system = load_text(lights_text(n, k), "<lights>").systems["Lights"]
        bench(f"lights {n} {k}", system, E.And((E.Signal("sigG1"), E.Signal("sigY1"))),
              "never sigG1 && sigY1", E.InState("green", "l1"), "sigG1",
              Fairness((E.Signal("isCar1"),)), timeout, ic3=False)


if __name__ == "__main__":
    main(sys.argv[1:])
