"""Limits that hold, through the command line: ``--max-states``, ``--timeout`` and
``--max-memory`` end every analysis with the verdict unknown, exit code 3 and the
statistics of what was explored (text, and ``statistics`` in JSON); the default memory
guard does too, and ``--max-memory none`` turns it off.

The models are small to write and large to explore: lights 4 20 (12,960,000 states, about
ten seconds to explore completely), a system whose determinacy and receptiveness must be
decided on its reachable part (state by state, minutes), a machine whose z3 determinacy
queries take seconds, machines with 10,000 (mode, valuation) pairs for the relations,
and LTL and CTL on lights 4 20. No test measures time: a ``--timeout`` run must end with
the time limit's statistics, and memory is measured (the peak resident size of the
child process).
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path
from typing import Any

import pytest

from ..compose.helpers import lights_text
from ..conftest import ROOT


def lights_with_checks(n: int, k: int) -> str:
    """lights N K, whose lights have a mode no run reaches, with three checks that hold
    once the whole state space is explored."""
    text = lights_text(n, k).replace("initial red\n",
                                     "initial red\n    red -> broken when isCar && !isCar\n")
    return text.removesuffix("}\n") + (
        "    check never l1.red && l1.green\n"
        "    check always !(l2.yellow && l2.green)\n"
        f"    check not reachable l{n}.broken\n}}\n")


# Chooser has two transitions enabled together and Picky none, but only when v == 1,
# which no run reaches: both are decided on the reachable part of the system.
GUARDED = """
machine Chooser {
    input go
    var v : 0..1 = 0
    initial s
    s -> s when v == 0
    s -> s when v == 1 && go
    s -> s when v == 1 && go
}

machine Picky {
    input go
    var v : 0..1 = 0
    initial s
    s -> s when v == 0
}

system Guarded {
    compose MEMBERS, c = Chooser, p = Picky
    check deterministic
    check receptive
}
""".replace("MEMBERS", ", ".join(f"l{i} = Light(isCar -> isCar{i}, sigR -> sigR{i}, "
                                 f"sigG -> sigG{i}, sigY -> sigY{i})" for i in range(1, 4)))

GRID = """machine Grid {
    input a
    output o
    var x : 0..99 = 0
    var y : 0..99 = 0
    initial s
    s -> s when a && x < 99 / o do x := x + 1
    s -> s when !a && y < 99 do y := y + 1
    s -> s else
    check refines Copy
    check simulates Copy
    check equivalent Copy
}

machine Copy {
    input a
    output o
    var x : 0..99 = 0
    var y : 0..99 = 0
    initial s
    s -> s when a && x < 99 / o do x := x + 1
    s -> s when !a && y < 99 do y := y + 1
    s -> s else
}
"""


def wide_text() -> str:
    """40 states with 14 transitions each, guarded by pairs of 20 signals that overlap
    often: z3 answers about a thousand determinacy queries (seconds)."""
    signals = [f"i{k}" for k in range(20)]
    lines = ["machine Wide {", "    input " + ", ".join(signals), "    initial s0"]
    for s in range(40):
        for t in range(14):
            a, b = signals[(s + t) % 20], signals[(s * 3 + t * 7) % 20]
            guard = a if a == b else f"{a} && !{b}"
            lines.append(f"    s{s} -> s{(s + t + 1) % 40} when {guard}")
    return "\n".join([*lines, "    check deterministic", "}"]) + "\n"


def toggles_text(n: int = 40) -> str:
    """``n`` toggles, each with an input of its own: every state has 2^n reactions, so
    the limits must hold while one state's reactions are built."""
    members = ", ".join(f"t{k} = T(x -> x{k}, y -> y{k})" for k in range(n))
    return (
        "machine T {\n  input x\n  output y\n  initial a\n  a -> b when x / y\n"
        "  a -> a else\n  b -> a when x\n  b -> b else\n}\n"
        f"system Toggles {{\n  compose {members}\n"
        f"  check never {' && '.join(f'y{k}' for k in range(n))} && !x0\n"
        "  check ltl G !(t0.a && t0.b)\n  check ctl AG !(t0.a && t0.b)\n}\n")


@pytest.fixture(scope="module")
def models(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Path]:
    d = tmp_path_factory.mktemp("limits")
    temporal = lights_text(4, 20).removesuffix("}\n") + (
        "    check ltl G !(l1.red && l1.green)\n"
        "    check ctl AG !(l1.red && l1.green)\n"
        "    check ltl G (l1.yellow -> F l1.red)\n}\n")
    files = {"lights": lights_with_checks(4, 20) + GUARDED, "wide": wide_text(),
             "grid": GRID, "small": lights_with_checks(3, 8), "temporal": temporal,
             "toggles": toggles_text()}
    out = {}
    for name, text in files.items():
        out[name] = d / f"{name}.fsm"
        out[name].write_text(text)
    return out


def run(*args: str | Path, env: dict[str, str] | None = None) -> subprocess.CompletedProcess[str]:
    full = dict(os.environ, PYTHONPATH=str(ROOT), **(env or {}))
    full.pop("FSMCHECK_DEBUG", None)
    proc = subprocess.run([sys.executable, "-m", "fsmcheck", *map(str, args)],
                          capture_output=True, text=True, env=full, timeout=300, check=False)
    assert "Traceback" not in proc.stderr and "internal error" not in proc.stderr, proc.stderr
    return proc


# One argument list per limit, and how the message names it.
LIMITS = {
    "max-states": (["--max-states", "1000"], "the state limit (--max-states)"),
    "timeout": (["--timeout", "1"], "the time limit (--timeout)"),
    "max-memory": (["--max-memory", "10M"], "the memory limit (--max-memory)"),
}
KINDS = {"lights": ["never", "always", "reachable", "deterministic", "receptive"],
         "wide": ["deterministic"], "grid": ["refines", "simulates", "equivalent"],
         "temporal": ["ltl", "ctl", "ltl"], "toggles": ["never", "ltl", "ctl"]}


def assert_stopped(result: dict[str, Any], limit: str, text: str,
                   bound: int | None = 1000) -> None:
    assert result["status"] == "unknown", result
    assert text in result["message"], result["message"]
    stats = result["statistics"]
    assert stats["limit"] == limit, stats
    assert stats["states"] >= 0 and stats["seconds"] >= 0 and stats["resident_memory"] > 0
    if limit == "max-states" and bound is not None:
        # The engine stops after the state at which it holds the limit (with that
        # state's successors), the other searches before storing one more.
        assert bound <= stats["states"] <= bound + 256
    if limit == "max-memory":
        assert stats["resident_memory"] > 10 << 20


@pytest.mark.parametrize("limit", LIMITS)
@pytest.mark.parametrize("model", KINDS)
def test_every_check_line_stops_at_every_limit(models: dict[str, Path], model: str,
                                               limit: str) -> None:
    args, text = LIMITS[limit]
    bound: int | None = 1000
    if model == "wide" and limit == "max-states":
        args, bound = ["--max-states", "5"], 5  # z3 counts the 40 states it examines
    if model == "toggles" and limit == "max-states":
        bound = None  # the first state's 2^40 reactions alone exceed it: any count
    proc = run("check", models[model], *args, "--format", "json")
    assert proc.returncode == 3, proc.stdout + proc.stderr
    results = json.loads(proc.stdout)["results"]
    assert [r["check"].removeprefix("not ").split()[0] for r in results] == KINDS[model]
    for r in results:
        assert_stopped(r, limit, text, bound)
    # The text report says the same, with what was explored.
    if limit == "max-states":
        proc = run("check", models[model], *args)
        assert proc.returncode == 3
        assert proc.stdout.count(f"stopped at {text} after ") == len(KINDS[model])


@pytest.mark.parametrize("limit", LIMITS)
@pytest.mark.parametrize("relation", ["trace", "simulation", "bisimulation"])
def test_refines_stops_at_every_limit(models: dict[str, Path], relation: str,
                                      limit: str) -> None:
    args, text = LIMITS[limit]
    proc = run("refines", models["grid"], "Grid", "Copy", "--relation", relation, *args,
               "--format", "json")
    assert proc.returncode == 3, proc.stdout + proc.stderr
    assert_stopped(json.loads(proc.stdout), limit, text)


@pytest.mark.parametrize("limit", LIMITS)
def test_info_stops_at_every_limit(models: dict[str, Path], limit: str) -> None:
    args, _text = LIMITS[limit]
    proc = run("info", models["lights"], "Lights", *args, "--format", "json")
    assert proc.returncode == 3, proc.stdout + proc.stderr
    info = json.loads(proc.stdout)
    assert info["complete"] is False and info["limit"] == limit
    assert 0 < info["reachable"] < 12_960_000
    proc = run("info", models["lights"], "Lights", *args)
    assert proc.returncode == 3 and f"so far (stopped by {limit})" in proc.stdout


@pytest.mark.parametrize("limit", LIMITS)
def test_minimise_and_render_stop_at_every_limit(models: dict[str, Path], limit: str,
                                                 tmp_path: Path) -> None:
    args, text = LIMITS[limit]
    pure = tmp_path / "ring.fsm"  # 3,000 modes in a ring: minimising explores them
    pure.write_text("machine Ring {\n    input t\n    initial s0\n" + "".join(
        f"    s{k} -> s{(k + 1) % 3000} when t\n" for k in range(3000)) + "}\n")
    if limit == "timeout":
        args = ["--timeout", "0.05"]  # the ring takes a few seconds, not more
    proc = run("minimise", pure, "Ring", *args)
    assert proc.returncode == 3, proc.stdout + proc.stderr
    assert proc.stdout == "" and f"stopped at {text} after " in proc.stderr
    # Grid's 10,000 (mode, valuation) pairs take seconds (a successor table each).
    args = LIMITS[limit][0] + (["--max-states", "20000"] if limit != "max-states" else [])
    proc = run("render", models["grid"], "Grid", "--reachable", *args, "-o",
               tmp_path / "grid.dot")
    assert proc.returncode == 3, proc.stdout + proc.stderr
    assert f"by {text}: explored " in proc.stderr


def test_the_default_guard_stops_a_search_and_none_turns_it_off(models: dict[str, Path]
                                                                ) -> None:
    # Pretend that 1 KB is available: the guard is what the process holds already.
    tiny = {"FSMCHECK_MEMORY_AVAILABLE": "1K"}
    proc = run("check", models["small"], "--format", "json", env=tiny)
    assert proc.returncode == 3, proc.stdout + proc.stderr
    for r in json.loads(proc.stdout)["results"]:
        assert_stopped(r, "max-memory", "the memory guard (")
        assert "--max-memory SIZE or none" in r["message"]
    proc = run("check", models["small"], "--max-memory", "none", env=tiny)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert "3 checks: 3 hold" in proc.stdout
    # A guard of about 100 MB on lights 4 20 (which needs more) stops it with its
    # statistics, within the guard.
    code, peak, out = peak_rss("info", models["lights"], "Lights", "--format", "json",
                               env={"FSMCHECK_MEMORY_AVAILABLE": "100M"})
    assert code == 3 and json.loads(out)["limit"] == "max-memory"
    assert peak < 250 << 20


def peak_rss(*args: str | Path, env: dict[str, str] | None = None) -> tuple[int, int, str]:
    """Exit code, peak resident bytes and stdout of ``fsmcheck ARGS``, measured in a
    fresh process (RUSAGE_CHILDREN keeps the largest child of the process that asks, so
    the measuring process must have no other child)."""
    probe = ("import json, resource, subprocess, sys\n"
             "p = subprocess.run(sys.argv[1:], capture_output=True, text=True)\n"
             "peak = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss\n"
             "print(json.dumps([p.returncode, peak * 1024, p.stdout]))\n")
    full = dict(os.environ, PYTHONPATH=str(ROOT), **(env or {}))
    out = subprocess.run([sys.executable, "-c", probe, sys.executable, "-m", "fsmcheck",
                          *map(str, args)], capture_output=True, text=True, env=full,
                         timeout=300, check=True).stdout
    code, peak, stdout = json.loads(out)
    assert sys.platform != "darwin"  # ru_maxrss is in KiB on Linux (bytes on macOS)
    return int(code), int(peak), str(stdout)


COUNTERS = "".join([
    "machine Counter {\n    input inc\n    output wrap\n    var x : 0..9 = 0\n"
    "    initial s\n    s -> s when inc && x < 9 do x := x + 1\n"
    "    s -> s when inc && x == 9 / wrap do x := 0\n    s -> s when !inc\n}\n",
    "system Counters {\n    compose ",
    ", ".join(f"c{i} = Counter(inc -> inc{i}, wrap -> wrap{i})" for i in range(1, 9)),
    "\n    check never c1.x == 9 && c2.x == 9 && c3.x == 9 && c4.x == 9 && c5.x == 9 && "
    "c6.x == 9 && c7.x == 9 && c8.x == 9 && c1.x == 0\n}\n"])


def test_eight_counters_stay_within_the_memory_limit(tmp_path: Path) -> None:
    """Eight ``var x : 0..9`` counters, 256 reactions per state: the frontier's
    expansion once held gigabytes of temporaries past any limit; the chunks are now
    sized by reactions. (benchmarks/bench_limits.py runs it to the limit itself.)"""
    f = tmp_path / "counters.fsm"
    f.write_text(COUNTERS)
    code, peak, out = peak_rss("check", f, "--max-memory", "500M", "--timeout", "5")
    assert code == 3, out
    assert peak < 600 << 20


@pytest.mark.parametrize("engine", ["bmc", "induction", "pdr"])
def test_the_symbolic_engines_stop_at_the_memory_limit(models: dict[str, Path],
                                                       engine: str) -> None:
    proc = run("check", models["small"], "--engine", engine, "--max-memory", "10M",
               "--format", "json")
    assert proc.returncode == 3, proc.stdout + proc.stderr
    never, always, _reachable = json.loads(proc.stdout)["results"]
    for r in (never, always):
        assert_stopped(r, "max-memory", "the memory limit (--max-memory)")
