"""Do the limits hold? Time to answer under ``--timeout``, peak memory under ``--max-memory``.

Each run is a fresh ``fsmcheck check`` process on a model whose search takes longer than
the limit (or about as long), timed from outside (wall clock, process start-up
included) and measured for its peak resident memory (``getrusage(RUSAGE_CHILDREN)``,
taken in a fresh probe process per run so that no other child counts). The issue's
target: ``--timeout T`` answers within max(1.1 T, T + 1 s) of each check line's start
(here: the wall time less the start-up of a run on a one-line spec, per check line),
and ``--max-memory M`` keeps the process below M + 100 MB.

Workloads:

- ``counters``: eight composed ``var x : 0..9`` counters, each with its own input, so 256
  reactions per state (10^8 states): the case where one frontier's expansion once held
  gigabytes of temporaries;
- ``lights``: lights 4 20 (12,960,000 states, one or two reactions per state);
- ``guarded``: determinacy decided on the reachable part of a system, state by state;
- ``grid``: refinement, simulation and bisimulation of machines with 90,000 (mode,
  valuation) pairs.

Run: ``python benchmarks/bench_limits.py [--timeouts 1 5] [--memory 500M]``; ``--memory``
runs the counters to the memory limit (about three minutes at 500M; omit it to skip).
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
from pathlib import Path
from typing import Any

sys.path.insert(0, str(Path(__file__).parent))
from bench_lights import lights_text

ROOT = Path(__file__).resolve().parent.parent

COUNTER = """machine Counter {
    input inc
    output wrap
    var x : 0..9 = 0
    initial s
    s -> s when inc && x < 9 do x := x + 1
    s -> s when inc && x == 9 / wrap do x := 0
    s -> s when !inc
}
"""


def counters_text(n: int = 8) -> str:
    members = ", ".join(f"c{i} = Counter(inc -> inc{i}, wrap -> wrap{i})"
                        for i in range(1, n + 1))
    never = " && ".join(f"c{i}.x == 9" for i in range(1, n + 1))
    return (COUNTER + f"system Counters {{\n    compose {members}\n"
            f"    check never {never} && c1.x == 0\n}}\n")


def guarded_text() -> str:
    """Lights 3 20 and two members that are deterministic and receptive only on the
    reachable part (v stays 0)."""
    members = ", ".join(f"l{i} = Light(isCar -> isCar{i}, sigR -> sigR{i}, sigG -> sigG{i}, "
                        f"sigY -> sigY{i})" for i in range(1, 4))
    light = lights_text(1, 20).split("system")[0]
    return light + f"""
machine Chooser {{
    input go
    var v : 0..1 = 0
    initial s
    s -> s when v == 0
    s -> s when v == 1 && go
    s -> s when v == 1 && go
}}
machine Picky {{
    input go
    var v : 0..1 = 0
    initial s
    s -> s when v == 0
}}
system Guarded {{
    compose {members}, c = Chooser, p = Picky
    check deterministic
    check receptive
}}
"""


def grid_text(top: int = 299) -> str:
    body = f"""    input a
    output o
    var x : 0..{top} = 0
    var y : 0..{top} = 0
    initial s
    s -> s when a && x < {top} / o do x := x + 1
    s -> s when !a && y < {top} do y := y + 1
    s -> s else
"""
    return (f"machine Grid {{\n{body}    check refines Copy\n    check simulates Copy\n"
            f"    check equivalent Copy\n}}\nmachine Copy {{\n{body}}}\n")


PROBE = ("import json, resource, subprocess, sys, time\n"
         "t = time.monotonic()\n"
         "p = subprocess.run(sys.argv[1:], capture_output=True, text=True)\n"
         "t = time.monotonic() - t\n"
         "peak = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss * 1024\n"
         "print(json.dumps([p.returncode, t, peak, p.stdout]))\n")


def measure(*args: str) -> tuple[int, float, int, Any]:
    """Exit code, wall seconds, peak resident bytes and JSON output of ``fsmcheck ARGS``."""
    out = subprocess.run([sys.executable, "-c", PROBE, sys.executable, "-m", "fsmcheck",
                          *args, "--format", "json"], capture_output=True, text=True,
                         check=True, cwd=ROOT).stdout
    code, seconds, peak, stdout = json.loads(out)
    return code, seconds, peak, json.loads(stdout) if stdout.strip() else {}


def startup() -> float:
    """Seconds for ``fsmcheck check`` on a one-line spec: what any run pays first."""
    with tempfile.TemporaryDirectory() as d:
        f = Path(d) / "tiny.fsm"
        f.write_text("machine M {\n    initial s\n    s -> s\n    check never s\n}\n")
        return min(measure("check", str(f))[1] for _ in range(3))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--timeouts", type=float, nargs="*", default=[1.0, 5.0])
    ap.add_argument("--memory", default=None, metavar="SIZE",
                    help="also run the counters to this --max-memory (e.g. 500M)")
    args = ap.parse_args()
    base = startup()
    print(f"start-up (a one-line spec): {base:.2f} s")
    with tempfile.TemporaryDirectory() as d:
        files = {"counters": counters_text(), "lights": lights_text(4, 20).removesuffix("}\n")
                 + "    check never l1.red && l1.green\n}\n", "guarded": guarded_text(),
                 "grid": grid_text()}
        paths = {}
        for name, text in files.items():
            paths[name] = Path(d) / f"{name}.fsm"
            paths[name].write_text(text)
        for limit in args.timeouts:
            allowed = max(1.1 * limit, limit + 1.0)
            for name, path in paths.items():
                code, seconds, peak, data = measure("check", str(path), "--timeout",
                                                    str(limit))
                results = data.get("results", [])
                stopped = [r for r in results if r["status"] == "unknown"]
                # Every check line gets the timeout, counted from when its analysis
                # starts: the command's wall time less its start-up, per check line.
                per_check = (seconds - base) / max(len(results), 1)
                inside = max((r["statistics"]["seconds"] for r in stopped), default=0.0)
                ok = "ok" if per_check <= allowed else "LATE"
                print(f"--timeout {limit:g} {name:9} exit {code}, {len(stopped)}/"
                      f"{len(results)} unknown, {seconds:6.2f} s wall, {per_check:.2f} s "
                      f"per check line after start-up (allowed {allowed:.1f}: {ok}), "
                      f"stopped at {inside:.2f} s, peak {peak / 2**20:,.0f} MB")
        if args.memory:
            from fsmcheck.engine.limits import parse_size

            limit_bytes = parse_size(args.memory)
            code, seconds, peak, data = measure("check", str(paths["counters"]),
                                                "--max-memory", args.memory)
            r = data["results"][0]
            ok = "ok" if peak <= limit_bytes + (100 << 20) else "OVER"
            print(f"--max-memory {args.memory} counters: exit {code}, {seconds:.1f} s, peak "
                  f"{peak / 2**20:,.0f} MB resident ({ok}); {r['message'].split('; ')[-1]}")


if __name__ == "__main__":
    main()
