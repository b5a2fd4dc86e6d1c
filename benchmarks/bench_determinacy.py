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
import random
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


def time_in_process(path: Path, repeat: int) -> tuple[list[float], list[float]]:
    """(load seconds, check seconds) per repetition, in this process (z3 already loaded)."""
    from fsmcheck.analyses.checks import run_checks
    from fsmcheck.analyses.determinacy import find_nondeterminism  # noqa: F401  (loads z3)
    from fsmcheck.lang.loader import load_file

    loads, checks = [], []
    for _ in range(repeat):
        t0 = time.perf_counter()
        spec = load_file(path)
        t1 = time.perf_counter()
        outcomes = list(run_checks(spec))
        t2 = time.perf_counter()
        assert all(getattr(o, "status", None) == "holds" for o in outcomes), outcomes
        loads.append(t1 - t0)
        checks.append(t2 - t1)
    return loads, checks


def time_end_to_end(path: Path, repeat: int) -> list[float]:
    """Wall-clock seconds of ``fsmcheck check FILE`` as a user runs it (start-up included)."""
    out = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        proc = subprocess.run(["fsmcheck", "check", str(path)], capture_output=True, text=True)
        out.append(time.perf_counter() - t0)
        assert proc.returncode == 0, proc.stdout + proc.stderr
    return out


def time_startup(repeat: int) -> list[float]:
    out = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        subprocess.run(["fsmcheck", "--version"], capture_output=True, check=True)
        out.append(time.perf_counter() - t0)
    return out


def _fmt(xs: list[float]) -> str:
    return (f"median {statistics.median(xs) * 1000:7.1f} ms   "
            f"min {min(xs) * 1000:7.1f} ms   max {max(xs) * 1000:7.1f} ms")


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=5)
    args = ap.parse_args(argv)
    with tempfile.TemporaryDirectory() as tmp:
        print(f"machines: {N_INPUTS} input signals, {N_STATES} states, "
              f"{GUARDS_PER_STATE + 1} transitions per state "
              f"({N_STATES * (GUARDS_PER_STATE + 1)} transitions)")
        print(f"fsmcheck --version (start-up):     {_fmt(time_startup(args.repeat))}")
        for name, overlap in (("Wide", False), ("WideOverlap", True)):
            path = Path(tmp) / f"{name.lower()}.fsm"
            path.write_text(machine_text(name, overlap), encoding="utf-8")
            loads, checks = time_in_process(path, args.repeat)
            e2e = time_end_to_end(path, args.repeat)
            print(f"{name}:")
            print(f"  load (parse + lower), in-process: {_fmt(loads)}")
            print(f"  both checks, in-process:          {_fmt(checks)}")
            print(f"  fsmcheck check FILE, end to end:  {_fmt(e2e)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
