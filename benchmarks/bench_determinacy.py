"""How fast is ``fsmcheck check`` on a machine with 30 input signals and 50 states?

Generates two machines (as ``.fsm`` text, so the parser and lowering are timed too):

- ``Wide``: deterministic and receptive. Each state tests a few of the 30 signals as a
  decision list (``a``, ``!a && b``, ``!a && !b && c``, ...) and ends with ``else``, so
  the guards leaving a state never overlap and always cover every input symbol.
- ``WideOverlap``: the same, with the ``!a &&`` prefixes dropped from some states, so
  those states have overlapping guards (not deterministic; still receptive).

Brute force would enumerate 2^30 input symbols per state; z3 answers over the guard
formulas. Prints the figures; asserts the verdicts (a benchmark of a wrong answer is
worthless) but never a time limit.

Run: ``python benchmarks/bench_determinacy.py [--repeat N]``
"""

from __future__ import annotations

import argparse
import os
import random
import resource
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

N_INPUTS = 30
N_STATES = 50
GUARDS_PER_STATE = 6  # decision-list guards per state, plus one 'else'


def machine_text(name: str, overlap: bool, seed: int = 1) -> str:
    """A machine with ``N_INPUTS`` inputs and ``N_STATES`` states as ``.fsm`` text."""
    rng = random.Random(seed)
    inputs = [f"i{k}" for k in range(N_INPUTS)]
    states = [f"s{k}" for k in range(N_STATES)]
    lines = [f"machine {name} {{",
             f"    input {', '.join(inputs)}",
             "    output o0, o1, o2",
             f"    states {', '.join(states)}",
             "    initial s0",
             ""]
    for k, s in enumerate(states):
        tested = rng.sample(inputs, GUARDS_PER_STATE)
        drop_prefix = overlap and k % 5 == 0  # every fifth state overlaps
        for j, sig in enumerate(tested):
            earlier = [] if drop_prefix else [f"!{p}" for p in tested[:j]]
            # A second signal in each guard keeps z3 honest (no single-literal guards).
            extra = rng.choice([x for x in inputs if x not in tested])
            guard = " && ".join([*earlier, f"({sig} || {extra} && {sig})"])
            target = rng.choice(states)
            out = rng.choice(["o0", "o1", "o2", ""])
            lines.append(f"    {s} -> {target} when {guard}" + (f" / {out}" if out else ""))
        lines.append(f"    {s} -> {rng.choice(states)} else / o0")
    lines += ["", "    check deterministic" if not overlap else "    check not deterministic",
              "    check receptive", "}"]
    return "\n".join(lines) + "\n"


def time_in_process(path: Path, repeat: int) -> tuple[list[float], list[float], list[float]]:
    """(load seconds, check seconds, check CPU seconds) per repetition, in this process
    (z3 already loaded)."""
    from fsmcheck.checks import run_checks
    from fsmcheck.compile import z3guards  # noqa: F401  (z3 loaded before timing)
    from fsmcheck.lang.loader import load_file

    loads, checks, cpu = [], [], []
    for _ in range(repeat):
        t0 = time.perf_counter()
        spec = load_file(path)
        t1 = time.perf_counter()
        c1 = time.process_time()
        outcomes = list(run_checks(spec))
        t2 = time.perf_counter()
        cpu.append(time.process_time() - c1)
        assert all(getattr(o, "status", None) == "holds" for o in outcomes), outcomes
        loads.append(t1 - t0)
        checks.append(t2 - t1)
    return loads, checks, cpu


def _children_cpu() -> float:
    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime


def time_end_to_end(path: Path, repeat: int) -> tuple[list[float], list[float]]:
    """Wall-clock and CPU seconds of ``fsmcheck check FILE`` as a user runs it (start-up
    included). CPU time is the figure to trust on a busy machine."""
    wall, cpu = [], []
    for _ in range(repeat):
        c0 = _children_cpu()
        t0 = time.perf_counter()
        proc = subprocess.run(["fsmcheck", "check", str(path)], capture_output=True, text=True)
        wall.append(time.perf_counter() - t0)
        cpu.append(_children_cpu() - c0)
        assert proc.returncode == 0, proc.stdout + proc.stderr
    return wall, cpu


def time_startup(repeat: int) -> tuple[list[float], list[float]]:
    wall, cpu = [], []
    for _ in range(repeat):
        c0 = _children_cpu()
        t0 = time.perf_counter()
        subprocess.run(["fsmcheck", "--version"], capture_output=True, check=True)
        wall.append(time.perf_counter() - t0)
        cpu.append(_children_cpu() - c0)
    return wall, cpu


def _fmt(xs: list[float]) -> str:
    return (f"median {statistics.median(xs) * 1000:6.0f} ms   "
            f"min {min(xs) * 1000:6.0f} ms   max {max(xs) * 1000:6.0f} ms")


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=5)
    args = ap.parse_args(argv)
    with tempfile.TemporaryDirectory() as tmp:
        print(f"machines: {N_INPUTS} input signals, {N_STATES} states, "
              f"{GUARDS_PER_STATE + 1} transitions per state "
              f"({N_STATES * (GUARDS_PER_STATE + 1)} transitions); "
              f"load average {os.getloadavg()[0]:.1f} on {os.cpu_count()} CPUs")
        wall, cpu = time_startup(args.repeat)
        print(f"fsmcheck --version (start-up):       wall {_fmt(wall)}")
        print(f"                                     CPU  {_fmt(cpu)}")
        for name, overlap in (("Wide", False), ("WideOverlap", True)):
            path = Path(tmp) / f"{name.lower()}.fsm"
            path.write_text(machine_text(name, overlap), encoding="utf-8")
            loads, checks, check_cpu = time_in_process(path, args.repeat)
            e2e, e2e_cpu = time_end_to_end(path, args.repeat)
            print(f"{name}:")
            print(f"  load (parse + lower), in-process:  wall {_fmt(loads)}")
            print(f"  both checks, in-process:           wall {_fmt(checks)}")
            print(f"                                     CPU  {_fmt(check_cpu)}")
            print(f"  fsmcheck check FILE, end to end:   wall {_fmt(e2e)}")
            print(f"                                     CPU  {_fmt(e2e_cpu)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
