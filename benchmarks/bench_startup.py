"""Start-up: what a user waits for before fsmcheck answers, beside ``python -c pass``.

Every figure is the best of 5 runs of a fresh process, measured from outside
(``time.perf_counter`` around ``subprocess.run``), in the same run, and beside it the
processor time the process used (user + system, from ``getrusage`` of the children):
on a busy machine the wall-clock time grows with the other jobs, the processor time much
less, so its ratio is the figure to read there:

- ``python -c pass``: the interpreter alone, the floor every Python tool pays;
- ``fsmcheck --version``: the command line's own start-up (no library is imported);
- ``fsmcheck check specs/traffic_light.fsm``: a small spec's seven checks (lark, z3
  for determinacy, numpy and scipy for LTL and CTL);
- lights 3 8 (13,824 states, ``benchmarks/bench_lights.py``'s workload) end to end:
  ``fsmcheck info`` on the system, beside SPIN's ``spin -a`` + ``gcc -O2`` + ``./pan``
  on the same model in Promela (``bench_engine.py``'s ``cubes`` model), when ``spin``
  and ``gcc`` are on PATH.

The console script is the one installed beside this interpreter, with ``PYTHONPATH``
set to this checkout (so that it runs this tree's code), and without
``PYTHONDONTWRITEBYTECODE`` (bytecode is cached, as in a user's shell). The targets (issue 18, on an
idle machine): ``--version`` within 2.5 times ``python -c pass``, ``check`` within 8
times, lights 3 8 at least twice as fast as SPIN. The load average is printed before
and after: on a shared machine the ratios are the figures to read, not the seconds.

Run: ``python benchmarks/bench_startup.py [--runs N] [--no-spin]``.
"""

from __future__ import annotations

import argparse
import os
import resource
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(Path(__file__).resolve().parent))
from bench_engine import promela  # noqa: E402  (the workload, beside this script)
from bench_lights import lights_text  # noqa: E402

N, K = 3, 8


def console_script() -> list[str]:
    """The ``fsmcheck`` script installed beside this interpreter (not a shim that
    starts a shell first), else ``python -m fsmcheck``."""
    script = Path(sys.executable).parent / "fsmcheck"
    return [str(script)] if script.is_file() else [sys.executable, "-m", "fsmcheck"]


def cpu() -> float:
    """Processor seconds (user + system) used so far by the children waited for."""
    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime


def timed(argv: list[str], cwd: Path, env: dict[str, str], ok: tuple[int, ...] = (0,)
          ) -> tuple[float, float]:
    """The wall-clock and processor seconds of one run of ``argv``."""
    used, start = cpu(), time.perf_counter()
    r = subprocess.run(argv, cwd=cwd, env=env, capture_output=True, text=True, check=False)
    seconds = time.perf_counter() - start
    if r.returncode not in ok:
        raise SystemExit(f"{' '.join(argv)} exited {r.returncode}:\n{r.stderr}")
    return seconds, cpu() - used


def best(runs: int, argv: list[str], cwd: Path, env: dict[str, str]) -> tuple[float, float]:
    """The least wall-clock and the least processor time of ``runs`` runs."""
    times = [timed(argv, cwd, env) for _ in range(runs)]
    return min(w for w, _ in times), min(c for _, c in times)


def ratio(ours: tuple[float, float], floor: tuple[float, float]) -> str:
    return (f"{ours[0]:6.3f} s {ours[0] / floor[0]:5.2f}x python   cpu {ours[1]:6.3f} s "
            f"{ours[1] / floor[1]:5.2f}x")


def spin_once(work: Path, rep: int) -> tuple[float, float]:
    d = work / f"spin{rep}"
    d.mkdir()
    (d / "lights.pml").write_text(promela(N, K, "cubes"))
    used, start = cpu(), time.perf_counter()
    subprocess.run(["spin", "-a", "lights.pml"], cwd=d, check=True, capture_output=True)
    subprocess.run(["gcc", "-O2", "-DSAFETY", "-DNOREDUCE", "-o", "pan", "pan.c"], cwd=d,
                   check=True, capture_output=True)
    out = subprocess.run(["./pan", f"-m{2 * (3 * K) ** N + 100}"], cwd=d, check=True,
                         capture_output=True, text=True).stdout
    seconds = time.perf_counter() - start
    if f"{(3 * K) ** N} states, stored" not in out:
        raise SystemExit(f"pan did not store {(3 * K) ** N} states:\n{out}")
    return seconds, cpu() - used


def load() -> str:
    one, five, _fifteen = os.getloadavg()
    return f"load average {one:.2f} (1 min), {five:.2f} (5 min), {os.cpu_count()} cores"


def main(argv: list[str]) -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--runs", type=int, default=5, help="best of RUNS (default 5)")
    ap.add_argument("--no-spin", action="store_true")
    args = ap.parse_args(argv)
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    env.pop("FSMCHECK_DEBUG", None)
    # as a user's shell runs it: bytecode is written once and read after (with
    # PYTHONDONTWRITEBYTECODE every start compiles fsmcheck's sources again, 0.2 s here)
    env.pop("PYTHONDONTWRITEBYTECODE", None)
    fsm = console_script()
    spin = not args.no_spin and shutil.which("spin") and shutil.which("gcc")
    print(f"python {sys.version.split()[0]}; {load()}; best of {args.runs}")
    floor = best(args.runs, [sys.executable, "-c", "pass"], ROOT, env)
    print(f"  python -c pass                          {floor[0]:6.3f} s"
          f"                 cpu {floor[1]:6.3f} s")
    version = best(args.runs, [*fsm, "--version"], ROOT, env)
    print(f"  fsmcheck --version                      {ratio(version, floor)} "
          "(target 2.5x)")
    timed([*fsm, "check", "specs/traffic_light.fsm"], ROOT, env)  # fills the grammar cache
    check = best(args.runs, [*fsm, "check", "specs/traffic_light.fsm"], ROOT, env)
    print(f"  fsmcheck check specs/traffic_light.fsm  {ratio(check, floor)} (target 8x)")
    with tempfile.TemporaryDirectory() as tmp:
        work = Path(tmp)
        spec = work / "lights.fsm"
        spec.write_text(lights_text(N, K))
        ours = best(args.runs, [*fsm, "info", str(spec), "Lights"], ROOT, env)
        line = (f"  lights {N} {K} ({(3 * K) ** N:,} states): fsmcheck info {ours[0]:6.3f} s "
                f"(cpu {ours[1]:.3f} s)")
        if spin:
            runs = [spin_once(work, rep) for rep in range(args.runs)]
            theirs = min(w for w, _ in runs), min(c for _, c in runs)
            line += (f"; spin+gcc+pan {theirs[0]:6.3f} s (cpu {theirs[1]:.3f} s); fsmcheck "
                     f"{theirs[0] / ours[0]:4.2f}x faster (cpu {theirs[1] / ours[1]:4.2f}x; "
                     "target 2x)")
        else:
            line += " (spin or gcc not found)"
        print(line)
    print(f"after: {load()}")


if __name__ == "__main__":
    main(sys.argv[1:])
