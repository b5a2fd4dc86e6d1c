"""The state-space engine beside SPIN, on "lights N K", from 10^4 to 10^7 states.

For every size, fsmcheck explores the system (in this process, timing the search only),
then, when ``spin`` and ``gcc`` are on PATH, the same model in Promela is verified by SPIN
in the same run: ``spin -a``, ``gcc -O2 -DSAFETY -DNOREDUCE``, ``./pan -m<depth>`` with a
depth bound of the state count (a depth-first search is never deeper), so the search is
exhaustive. Both tools print states, transitions, time and memory, and the ratios.

Two Promela models, both one proctype doing one synchronous step per atomic block, with
no signal stored in the state vector:

- ``cubes``: each light picks among the transitions its guards enable, so an isCar that
  no guard reads is not chosen: the same transitions as fsmcheck's (one per input cube
  and reaction).
- ``symbols``: every isCar is chosen on every step, as a plain Promela environment would
  do (2^N transitions per state; the figures quoted in issue 8 are of this model).

What each tool counts as a transition: fsmcheck, one per reachable state, input *cube*
and reaction (a cube leaves the inputs no guard reads free: about 1.07 per state at
N=4, K=20); pan, one per state and enabled statement, so on ``cubes`` the same as
fsmcheck (+1 for its initial step) and on ``symbols`` one per state and input *symbol*
(2^N per state). fsmcheck's *symbol-transitions* are the input symbols its reactions
cover (2^k for a cube with k inputs free), counted in a second, untimed search of the
same space, over the timed search's seconds: the ``like for like`` ratio compares them
with pan's transitions/s on ``symbols``, and must count exactly pan's transitions.

Then the start-up case: ``fsmcheck check specs/`` and ``fsmcheck info`` on a 10^4-state
and a 10^5-state system, end to end in a fresh process, beside SPIN's spin + gcc + pan.

Memory: fsmcheck reports the bytes of its visited set, state array and parent links per
stored state (``Search.memory``), and its peak resident set for the whole process; pan
reports its own "total actual memory usage".

Run: ``python benchmarks/bench_engine.py`` (all sizes), ``--quick`` (up to 10^6),
``--sizes 4x20 3x16`` (N x K), ``--no-spin``.
"""

from __future__ import annotations

import argparse
import importlib
import os
import re
import resource
import shutil
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

from fsmcheck.engine.model import StateSpace
from fsmcheck.engine.search import explore
from fsmcheck.lang.loader import load_text

sys.path.insert(0, str(Path(__file__).resolve().parent))
from bench_lights import lights_text, symbol_transitions  # the workload, beside this

ROOT = Path(__file__).resolve().parent.parent
SIZES = [(2, 34), (3, 16), (4, 10), (4, 20)]  # 10,404; 110,592; 810,000; 12,960,000
STARTUP = [(2, 34), (3, 16)]  # ~10^4 and ~10^5 states


@dataclass
class Run:
    states: int
    transitions: int
    seconds: float
    memory: int  # bytes
    note: str = ""
    symbols: int | None = None  # fsmcheck: input symbols covered by the transitions


def promela(n: int, k: int, style: str) -> str:
    """lights N K in Promela: modes 0 red, 1 green, 2 yellow; timers saturate at K-1."""
    top = k - 1
    lines = [f"/* lights {n} {k} ({style}), written by benchmarks/bench_engine.py */"]
    for i in range(1, n + 1):
        lines.append(f"byte m{i} = 0; byte t{i} = 0;")
    lines += ["", "active proctype lights() {", "    do", "    :: atomic {"]
    for i in range(1, n + 1):
        m, t = f"m{i}", f"t{i}"
        # The branches that ignore isCar once per cube (cubes), or once for isCar and
        # once for !isCar (symbols): the same statements, so the same search depth.
        twice = 2 if style == "symbols" else 1
        lines += ["        if",
                  f"        :: {m} == 0 && {t} == {top} -> {m} = 1; {t} = 0  /* isCar */",
                  f"        :: {m} == 0 && {t} == {top} -> skip  /* !isCar */"]
        lines += [f"        :: {m} == 0 && {t} < {top} -> {t}++",
                  f"        :: {m} == 1 && {t} == {top} -> {m} = 2; {t} = 0",
                  f"        :: {m} == 1 && {t} < {top} -> {t}++",
                  f"        :: {m} == 2 && {t} == {top} -> {m} = 0; {t} = 0",
                  f"        :: {m} == 2 && {t} < {top} -> {t}++"] * twice
        lines.append("        fi;")
    lines += ["    }", "    od", "}", ""]
    return "\n".join(lines)


def run_fsmcheck(n: int, k: int) -> Run:
    # The search alone: numpy's one-time import (~50 ms) belongs to start-up, below.
    importlib.import_module("numpy")
    spec = load_text(lights_text(n, k), f"<lights {n} {k}>")
    space = StateSpace(spec.systems["Lights"])
    start = time.perf_counter()
    s = explore(space)
    seconds = time.perf_counter() - start
    expected = (3 * k) ** n
    if s.count != expected or not s.complete:
        raise SystemExit(f"lights {n} {k}: fsmcheck found {s.count:,} states, "
                         f"expected {expected:,}")
    symbols = symbol_transitions(space, s.count, s.transitions)  # untimed
    return Run(s.count, s.transitions, seconds, s.memory, s.engine, symbols)


def run_spin(n: int, k: int, style: str, work: Path) -> tuple[Run, float]:
    """(pan's run, seconds of spin -a + gcc)."""
    d = work / f"l{n}x{k}{style}"
    d.mkdir()
    (d / "lights.pml").write_text(promela(n, k, style))
    start = time.perf_counter()
    subprocess.run(["spin", "-a", "lights.pml"], cwd=d, check=True, capture_output=True)
    subprocess.run(["gcc", "-O2", "-DSAFETY", "-DNOREDUCE", "-DMEMLIM=20000", "-o", "pan",
                    "pan.c"], cwd=d, check=True, capture_output=True)
    build = time.perf_counter() - start
    depth = 2 * (3 * k) ** n + 100  # above what a depth-first search reaches
    start = time.perf_counter()
    out = subprocess.run(["./pan", f"-m{depth}"], cwd=d, check=True, capture_output=True,
                         text=True).stdout
    seconds = time.perf_counter() - start
    states = int(_grab(r"([\d.e+]+) states, stored", out))
    transitions = int(_grab(r"([\d.e+]+) transitions", out))
    memory = int(_grab(r"([\d.]+)\s+total actual memory usage", out) * 2 ** 20)
    if "errors: 0" not in out or "max search depth too small" in out:
        raise SystemExit(f"pan did not finish cleanly:\n{out}")
    return Run(states, transitions, seconds, memory, f"pml {style}"), build


def _grab(pattern: str, text: str) -> float:
    m = re.search(pattern, text)
    if m is None:
        raise SystemExit(f"no match for {pattern!r} in pan's output:\n{text}")
    return float(m.group(1))


def show(name: str, r: Run) -> None:
    print(f"  {name:<16} {r.states:>12,} states {r.transitions:>13,} transitions "
          f"{r.seconds:>8.2f} s {r.states / r.seconds:>12,.0f} states/s "
          f"{r.transitions / r.seconds:>12,.0f} tr/s {r.memory / 2 ** 20:>9.1f} MiB "
          f"{r.memory / r.states:>6.1f} B/state  ({r.note})")
    if r.symbols is not None:
        print(f"  {'':<16} {'':>12}        {r.symbols:>13,} symbol-transitions "
              f"{r.symbols / r.seconds:>12,.0f} symbol-tr/s (input symbols its "
              f"{r.transitions / r.states:.2f} transitions per state cover: "
              f"{r.symbols / r.states:.0f} per state)")


def ratios(f: Run, p: Run, label: str) -> None:
    # Like for like: on cubes both count reactions on cubes; on symbols pan counts one
    # per input symbol, so fsmcheck's symbol-transitions are the figure beside it.
    mine = f.symbols if label == "symbols" and f.symbols is not None else f.transitions
    what = "symbol-tr/s" if mine is f.symbols else "transitions/s"
    print(f"  ratio vs {label:<8} time {p.seconds / f.seconds:5.2f}x faster, "
          f"states/s {f.states / f.seconds / (p.states / p.seconds):5.2f}, "
          f"transitions/s {f.transitions / f.seconds / (p.transitions / p.seconds):5.2f} "
          f"(as counted), like for like {what} "
          f"{mine / f.seconds / (p.transitions / p.seconds):5.2f}, "
          f"memory {f.memory / p.memory:5.3f} of pan's")
    if label == "symbols" and f.symbols is not None and abs(f.symbols - p.transitions) > 1:
        print(f"  (pan counted {p.transitions:,} transitions, fsmcheck's reactions cover "
              f"{f.symbols:,} symbols: they should agree)")


def end_to_end(argv: list[str], cwd: Path) -> float:
    start = time.perf_counter()
    r = subprocess.run(argv, cwd=cwd, capture_output=True, text=True, check=False)
    seconds = time.perf_counter() - start
    if r.returncode not in (0, 1):
        raise SystemExit(f"{' '.join(argv)} exited {r.returncode}:\n{r.stderr}")
    return seconds


def startup(work: Path, spin: bool) -> None:
    fsm = [sys.executable, "-m", "fsmcheck"]
    print("end to end (fresh process, start-up included; best of 3):")
    t = min(end_to_end([*fsm, "check", "specs/"], ROOT) for _ in range(3))
    print(f"  fsmcheck check specs/                {t:6.2f} s")
    t = min(end_to_end([*fsm, "--version"], ROOT) for _ in range(3))
    print(f"  fsmcheck --version (start-up only)   {t:6.2f} s")
    for n, k in STARTUP:
        f = work / f"lights{n}x{k}.fsm"
        f.write_text(lights_text(n, k))
        t = min(end_to_end([*fsm, "info", str(f), "Lights"], ROOT) for _ in range(3))
        line = f"  lights {n} {k} ({(3 * k) ** n:>7,} states): fsmcheck info {t:6.2f} s"
        if spin:
            best = None
            for rep in range(3):
                d = work / f"e2e{n}x{k}-{rep}"
                d.mkdir()
                (d / "lights.pml").write_text(promela(n, k, "cubes"))
                start = time.perf_counter()
                subprocess.run(["spin", "-a", "lights.pml"], cwd=d, check=True,
                               capture_output=True)
                subprocess.run(["gcc", "-O2", "-DSAFETY", "-DNOREDUCE", "-o", "pan", "pan.c"],
                               cwd=d, check=True, capture_output=True)
                subprocess.run(["./pan", f"-m{2 * (3 * k) ** n + 100}"], cwd=d, check=True,
                               capture_output=True)
                took = time.perf_counter() - start
                best = took if best is None else min(best, took)
            assert best is not None
            line += f"; spin+gcc+pan {best:6.2f} s; fsmcheck {best / t:4.2f}x faster"
        print(line)


def main(argv: list[str]) -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--sizes", nargs="*", default=None, metavar="NxK")
    ap.add_argument("--quick", action="store_true", help="sizes up to 10^6 states")
    ap.add_argument("--no-spin", action="store_true")
    ap.add_argument("--no-startup", action="store_true")
    args = ap.parse_args(argv)
    sizes = [tuple(int(x) for x in s.split("x")) for s in args.sizes] if args.sizes \
        else SIZES[:-1] if args.quick else SIZES
    spin = not args.no_spin and shutil.which("spin") is not None \
        and shutil.which("gcc") is not None
    if not spin and not args.no_spin:
        print("spin or gcc not found: fsmcheck only")
    print(f"python {sys.version.split()[0]}, {os.cpu_count()} cores")
    with tempfile.TemporaryDirectory() as tmp:
        work = Path(tmp)
        for n, k in sizes:
            print(f"lights {n} {k}: (3K)^N = {(3 * k) ** n:,}")
            f = run_fsmcheck(n, k)
            show("fsmcheck", f)
            if spin:
                for style in ("cubes", "symbols"):
                    p, build = run_spin(n, k, style, work)
                    if p.states != f.states:
                        raise SystemExit(f"pan stored {p.states:,} states, fsmcheck "
                                         f"{f.states:,}")
                    show(f"pan ({style})", p)
                    ratios(f, p, style)
                print(f"  (spin -a + gcc took {build:.2f} s, not counted above)")
        peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024
        print(f"fsmcheck peak resident set of this process: {peak / 2 ** 20:,.0f} MiB")
        if not args.no_startup:
            startup(work, spin)


if __name__ == "__main__":
    main(sys.argv[1:])
