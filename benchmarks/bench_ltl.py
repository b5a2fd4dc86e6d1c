"""LTL on "lights N K" beside SPIN's ``pan -a`` on a hand-written Promela model, from
10^5 to 10^7 product states.

The workload is the system of ``bench_lights.py``: N traffic lights composed
synchronously, each with a timer 0..K-1 (a light turns green when its timer is at K-1
and a car waits, then yellow, then red). Two properties of light 1, both holding, so
that both tools explore everything:

- safety, ``G (l1.yellow -> (l1.yellow W l1.red))``: once yellow, the light stays
  yellow until it is red (its negation is co-safe: a bad prefix would show a violation);
- liveness, ``G (l1.yellow -> (l1.yellow U l1.red))``: the same, and red does come
  (an accepting cycle would show a violation; the formula of issue 13).

fsmcheck checks a ``check ltl`` line of a ``.fsm`` file in a fresh process
(``python -m fsmcheck check FILE --format json``): the time is the whole run, start-up
included, to the verdict. SPIN gets a Promela model written by hand as a SPIN user
would (:func:`promela`): one proctype per light, each executing one light's step as an
``atomic`` block in its turn (a ``turn`` variable makes the rounds synchronous: after the
N steps of a round every light has reacted once), the property as an ``ltl`` block over
macros (SPIN's own translation of its negation to a never claim), no signal in the state
vector. The formulas have no ``X``, so they are stutter invariant: a run of light 1 seen
after every step of every light (SPIN) satisfies them exactly when the same run seen
once per round (fsmcheck) does. SPIN's time is ``spin -a`` + ``gcc -O2`` + ``./pan -a``
(``-DNOREDUCE``: partial-order reduction finds nothing to reduce here, every step
writing ``turn``; exact storage: no ``-DCOLLAPSE``, ``-DBITSTATE`` or hash compaction;
``-m`` two and a half times fsmcheck's product states, more than pan's depth-first
search reaches here, checked in pan's output; ``-w`` a hash table of at least twice the
states stored).
SPIN stores N times as many system states as fsmcheck (the states between the steps of a
round) with its never claim: its state count is printed beside fsmcheck's.

Memory is the peak resident set of each tool's process (``getrusage`` of the child:
fsmcheck's Python process with numpy and scipy loaded; pan's process), and pan's own
"total actual memory usage" is printed beside it.

At 10^7 product states pan holds about 3.2 GB (21.9 million states, a depth-first stack
of 22 million steps) and takes about 40 s per property; it is compiled with
``-DMEMLIM=3500`` (``--spin-memory MB``), so that on a machine with less memory it stops
(the row then says so, with no verdict) instead of swapping.

Run: ``python benchmarks/bench_ltl.py`` (all sizes, a few minutes), ``--quick`` (up to
10^6), ``--sizes 4x8 4x15`` (N x K), ``--repeat R`` (best of R runs of each tool),
``--no-spin``.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import re
import shutil
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from bench_lights import lights_text  # the workload, beside this

ROOT = Path(__file__).resolve().parent.parent
SIZES = [(4, 5), (4, 8), (4, 15)]  # 135,000; 884,736; 10,935,000 product states

# (name, fsmcheck formula, SPIN formula over the macros of promela())
PROPERTIES = [
    ("safety", "G (l1.yellow -> (l1.yellow W l1.red))", "[] (y1 -> ((y1 U r1) || [] y1))"),
    ("liveness", "G (l1.yellow -> (l1.yellow U l1.red))", "[] (y1 -> (y1 U r1))"),
]


@dataclass
class Run:
    verdict: str
    states: int
    seconds: float
    memory: int  # bytes: the peak resident set of the tool's process
    note: str = ""


def promela(n: int, k: int, formula: str) -> str:
    """lights N K in Promela, one proctype per light (modes 0 red, 1 green, 2 yellow;
    timers saturate at K-1), the lights stepping in turn, ``formula`` as an ltl block."""
    return f"""/* lights {n} {k}, written by benchmarks/bench_ltl.py: one process per light,
   synchronous rounds (each light takes its step in turn, then the next round) */
#define N {n}
#define TOP {k - 1}
byte m[N];  /* mode: 0 red, 1 green, 2 yellow */
byte t[N];  /* timer */
byte turn;  /* whose step it is */

#define y1 (m[0] == 2)
#define r1 (m[0] == 0)

active [N] proctype light() {{
    do
    :: atomic {{
        turn == _pid ->
        if
        :: m[_pid] == 0 && t[_pid] == TOP -> m[_pid] = 1; t[_pid] = 0  /* a car */
        :: m[_pid] == 0 && t[_pid] == TOP -> skip                      /* no car */
        :: m[_pid] == 0 && t[_pid] < TOP -> t[_pid]++
        :: m[_pid] == 1 && t[_pid] == TOP -> m[_pid] = 2; t[_pid] = 0
        :: m[_pid] == 1 && t[_pid] < TOP -> t[_pid]++
        :: m[_pid] == 2 && t[_pid] == TOP -> m[_pid] = 0; t[_pid] = 0
        :: m[_pid] == 2 && t[_pid] < TOP -> t[_pid]++
        fi;
        turn = (turn + 1) % N
    }}
    od
}}

ltl p {{ {formula} }}
"""


def run_fsmcheck(n: int, k: int, formula: str, work: Path) -> Run:
    spec = work / f"lights{n}x{k}.fsm"
    spec.write_text(lights_text(n, k).rstrip().rstrip("}") + f"    check ltl {formula}\n}}\n")
    out, seconds, memory = _isolated([sys.executable, "-m", "fsmcheck", "check", str(spec),
                                      "--format", "json"], work)
    result = json.loads(out)["results"][0]
    found = re.search(r"\(([\d,]+) product states", result["message"])
    if found is None:
        raise SystemExit(f"fsmcheck did not finish: {result['message']}")
    return Run(result["status"], int(found.group(1).replace(",", "")), seconds, memory)


def run_spin(n: int, k: int, formula: str, work: Path, ours: int, memlim: int) -> Run:
    d = work / f"pan{n}x{k}"
    d.mkdir(exist_ok=True)
    (d / "lights.pml").write_text(promela(n, k, formula))
    start = time.perf_counter()
    subprocess.run(["spin", "-a", "lights.pml"], cwd=d, check=True, capture_output=True)
    spin_s = time.perf_counter() - start
    subprocess.run(["gcc", "-O2", "-w", "-DNOREDUCE", f"-DMEMLIM={memlim}", "-o", "pan",
                    "pan.c"], cwd=d, check=True, capture_output=True)
    build = time.perf_counter() - start
    depth = 5 * ours // 2 + 100_000  # pan's stack: it reaches about twice ``ours``
    width = max(18, math.ceil(math.log2(4 * ours)))
    out, pan_s, memory = _isolated(["./pan", "-a", f"-m{depth}", f"-w{width}"], d)
    if "max search depth too small" in out or "errors:" not in out:
        raise SystemExit(f"pan did not finish cleanly:\n{out}")
    if "Search not completed" in out:  # at -DMEMLIM: "errors: 0" is then no verdict
        return Run("incomplete", 0, build + pan_s, memory,
                   f"pan reached its -DMEMLIM bound of {memlim:,} MB")
    states = int(float(_grab(r"([\d.e+]+) states, stored", out)))
    own = _grab(r"([\d.]+)\s+total actual memory usage", out)
    verdict = "holds" if "errors: 0" in out else "fails"
    return Run(verdict, states, build + pan_s, memory,
               f"spin -a {spin_s:.2f} s, gcc {build - spin_s:.2f} s, pan {pan_s:.2f} s; "
               f"pan's own count {own:,.0f} MiB")


def _isolated(argv: list[str], cwd: Path) -> tuple[str, float, int]:
    """Run ``argv`` alone: (stdout, seconds, peak resident bytes of its process)."""
    start = time.perf_counter()
    proc = subprocess.Popen(argv, cwd=cwd, stdout=subprocess.PIPE, stderr=subprocess.DEVNULL,
                            env={**os.environ, "PYTHONPATH": str(ROOT)})
    assert proc.stdout is not None
    out = proc.stdout.read().decode()
    _pid, status, usage = os.wait4(proc.pid, 0)
    seconds = time.perf_counter() - start
    code = os.waitstatus_to_exitcode(status)
    if code not in (0, 1):
        raise SystemExit(f"{argv[0]} failed ({code}):\n{out}")
    return out, seconds, usage.ru_maxrss * 1024


def _grab(pattern: str, text: str) -> float:
    m = re.search(pattern, text)
    if m is None:
        raise SystemExit(f"no match for {pattern!r} in pan's output:\n{text}")
    return float(m.group(1))


def best(runs: list[Run]) -> Run:
    r = min(runs, key=lambda r: r.seconds)
    r.memory = max(x.memory for x in runs)
    return r


def mib(n: int) -> str:
    return f"{n / 2 ** 20:,.0f} MiB"


def main(argv: list[str]) -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--quick", action="store_true", help="up to 10^6 product states")
    ap.add_argument("--sizes", nargs="*", help="N x K, e.g. 4x8")
    ap.add_argument("--repeat", type=int, default=1, help="best of R runs of each tool")
    ap.add_argument("--no-spin", action="store_true")
    ap.add_argument("--spin-memory", type=int, default=3500,
                    help="pan's -DMEMLIM in MB (default 3500: at 10^7 product states pan "
                         "holds about 3.2 GB)")
    args = ap.parse_args(argv)
    sizes = [tuple(int(x) for x in s.split("x")) for s in args.sizes] if args.sizes \
        else SIZES[:2] if args.quick else SIZES
    spin = not args.no_spin and shutil.which("spin") and shutil.which("gcc")
    print(f"python {sys.version.split()[0]}, {os.cpu_count()} cores"
          + ("" if not spin else f", {_spin_version()}, gcc -O2"))
    rows: list[tuple[str, str, Run, Run | None]] = []
    mismatch = False
    with tempfile.TemporaryDirectory() as tmp:
        work = Path(tmp)
        for n, k in sizes:
            for name, ours_text, spin_text in PROPERTIES:
                f = best([run_fsmcheck(n, k, ours_text, work) for _ in range(args.repeat)])
                print(f"lights {n} {k}, {name} {ours_text}")
                print(f"  fsmcheck     {f.verdict:<6} {f.states:>12,} product states "
                      f"{f.seconds:>8.2f} s {mib(f.memory):>10}")
                p: Run | None = None
                if spin:
                    p = best([run_spin(n, k, spin_text, work, f.states, args.spin_memory)
                              for _ in range(args.repeat)])
                    if p.verdict == "incomplete":
                        print(f"  spin+pan -a  no verdict: {p.note} (--spin-memory MB "
                              "raises it)")
                        p = None
                    else:
                        same = p.verdict == f.verdict
                        mismatch |= not same
                        print(f"  spin+pan -a  {p.verdict:<6} {p.states:>12,} states        "
                              f"  {p.seconds:>8.2f} s {mib(p.memory):>10}  ({p.note})")
                        print(f"  fsmcheck {p.seconds / f.seconds:.2f}x faster, memory "
                              f"{f.memory / p.memory:.2f} of pan's; "
                              f"{'same verdict' if same else 'VERDICTS DIFFER'}")
                rows.append((f"{n} {k}", name, f, p))
    print()
    print("| lights N K | property | fsmcheck: verdict, product states, time, memory "
          "| SPIN pan -a: verdict, states, time, memory | time ratio | memory ratio |")
    print("|---|---|---|---|---|---|")
    for size, name, f, p in rows:
        ours = f"{f.verdict}, {f.states:,}, {f.seconds:.2f} s, {mib(f.memory)}"
        theirs = "no verdict (see above)" if p is None else \
            f"{p.verdict}, {p.states:,}, {p.seconds:.2f} s, {mib(p.memory)}"
        ratio = "" if p is None else f"{p.seconds / f.seconds:.2f}x"
        mem = "" if p is None else f"{f.memory / p.memory:.2f}"
        print(f"| {size} | {name} | {ours} | {theirs} | {ratio} | {mem} |")
    if mismatch:
        raise SystemExit("fsmcheck and SPIN disagree on a verdict")


def _spin_version() -> str:
    out = subprocess.run(["spin", "-V"], capture_output=True, text=True).stdout
    return out.split("--")[0].strip()


if __name__ == "__main__":
    main(sys.argv[1:])
