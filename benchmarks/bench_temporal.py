"""Benchmark: explicit LTL on "lights N K" beside SPIN's ``pan -a`` on the same model.

The model is the workload of ``bench_lights.py`` (N traffic lights with timers 0..K-1,
composed synchronously). fsmcheck checks each property with its Büchi product and SCC
search (:mod:`fsmcheck.temporal.ltl`); SPIN gets the flattened system as Promela
(:mod:`fsmcheck.export.promela`) with the property as an ``ltl`` block, compiled with
``gcc -O2 -DNOREDUCE`` and run as ``./pan -a`` (acceptance cycles). Both must agree on
the verdict. SPIN's first global state is the one before any reaction, so a property
``f`` of fsmcheck's is written ``!started U (started && f)`` for SPIN (its LTL has no X).

Run: ``python benchmarks/bench_temporal.py [N K ...]`` (default: 2 4, 3 4, 3 6).

``python benchmarks/bench_temporal.py symbolic [N ...]`` (default 8 and 32; at most 120 s
per check) runs the symbolic part: N traffic lights, each with a timer 0..19, sharing a
token (a scheduler gives each light in turn a green and a yellow phase of 20 reactions),
far too many combinations of modes and values to enumerate blindly (about 10^16 for
N = 8, 10^60 for N = 32; only about 41 N of them are reachable, which is why a sampled
explicit search helps PDR). ``never`` two lights green at once is not inductive as
stated (it needs "a light is green only in its turn"). PDR (IC3 over z3 with
localization abstraction and a Houdini strengthening, :mod:`fsmcheck.compile.z3ic3`)
proves it for N = 8, 16 and 32 (N = 32 in well under a minute on two cores); a mutant
whose scheduler starts two lights at once fails fast with a replayed trace (``auto``:
BMC first). The first spurious abstract path is refuted by the scheduler's ``turn``
alone and by its ``phase`` alone; the refinement keeps what a greedy pass needs in
either order of constant sizes (so both, never the counter ``c``), and a Houdini pass
over pairwise value exclusions on the modes, ``turn`` and ``phase`` then gives IC3 the
invariant "a light is not red only in its turn and phase" at once.
"""

from __future__ import annotations

import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

from bench_lights import lights_text

from fsmcheck.compose.flatten import flatten
from fsmcheck.engine.search import Limits
from fsmcheck.export.promela import to_promela
from fsmcheck.lang.formula import parse
from fsmcheck.lang.loader import load_text
from fsmcheck.temporal.fairness import Fairness
from fsmcheck.temporal.ltl import check_ltl

# (fsmcheck formula, SPIN formula, expected verdict)
PROPERTIES = [
    ("G !(sigG1 && sigY1)", "[] !(sigG1 && sigY1)", "holds"),
    ("G F sigG1", "[] <> sigG1", "fails"),
    ("G F isCar1 -> G F sigG1", "([] <> isCar1) -> ([] <> sigG1)", "holds"),
]


def spin(machine_text: str, formula: str, work: Path) -> tuple[str, float]:
    model = machine_text.replace(":: atomic {", ":: atomic {\n        started = true;")
    model = "bool started;\n" + model + f"ltl p {{ !started U (started && ({formula})) }}\n"
    (work / "model.pml").write_text(model)
    start = time.perf_counter()
    subprocess.run(["spin", "-a", "model.pml"], cwd=work, check=True, capture_output=True)
    subprocess.run(["gcc", "-O2", "-DNOREDUCE", "-DVECTORSZ=4096", "-o", "pan", "pan.c"],
                   cwd=work, check=True, capture_output=True)
    compiled = time.perf_counter()
    out = subprocess.run(["./pan", "-a", "-n", "-m1000000"], cwd=work, capture_output=True,
                         text=True).stdout
    seconds = time.perf_counter() - compiled
    del start
    return ("holds" if "errors: 0" in out else "fails"), seconds


def bench(n: int, k: int) -> None:
    spec = load_text(lights_text(n, k), f"<lights {n} {k}>")
    system = spec.systems["Lights"]
    promela = to_promela(flatten(system)) if shutil.which("spin") else ""
    for ours_text, spin_text, expected in PROPERTIES:
        start = time.perf_counter()
        r = check_ltl(system, parse(ours_text))
        ours = time.perf_counter() - start
        line = f"lights {n} {k}: {ours_text:<26} fsmcheck {r.status:<5} {ours:7.2f} s"
        if promela:
            with tempfile.TemporaryDirectory() as work:
                verdict, theirs = spin(promela, spin_text, Path(work))
            line += f"   spin pan -a {verdict:<5} {theirs:7.2f} s"
            if verdict != r.status:
                line += "   DISAGREE"
        print(line + ("" if r.status == expected else "   UNEXPECTED"), flush=True)
    start = time.perf_counter()
    r = check_ltl(system, parse("G F sigG1"), Fairness((parse("isCar1").expr,)))  # type: ignore[union-attr]
    print(f"lights {n} {k}: {'G F sigG1, fair isCar1':<26} fsmcheck {r.status:<5} "
          f"{time.perf_counter() - start:7.2f} s")


def token_lights_text(n: int, k: int = 20, mutant: bool = False) -> str:
    """N lights with timers 0..k-1 and a token scheduler, as ``.fsm`` text."""
    top = k - 1
    light = f"""machine Light {{
    input  start, stop, done
    output sigR, sigG, sigY
    var t : 0..{top} = 0
    initial red

    red    -> green  when start                / sigG do t := 0
    red    -> red    when !start && t < {top}  / sigR do t := t + 1
    red    -> red    when !start && t == {top} / sigR
    green  -> yellow when stop                 / sigY do t := 0
    green  -> green  when !stop && t < {top}   / sigG do t := t + 1
    green  -> green  when !stop && t == {top}  / sigG
    yellow -> red    when done                 / sigR do t := 0
    yellow -> yellow when !done && t < {top}   / sigY do t := t + 1
    yellow -> yellow when !done && t == {top}  / sigY
}}
"""
    outs = ", ".join(f"start{i}, stop{i}, done{i}" for i in range(n))
    token = ["machine Token {", f"    output {outs}", f"    var turn : 0..{n - 1} = 0",
             "    var phase : 0..2 = 0", f"    var c : 0..{top} = 0", "    initial run"]
    for i in range(n):
        nxt = (i + 1) % n
        extra = f", start{nxt}" if mutant and i == 0 else ""  # the mutant: two tokens
        token += [
            f"    run -> run when turn == {i} && phase == 0 / start{i}{extra} "
            "do phase := 1, c := 0",
            f"    run -> run when turn == {i} && phase == 1 && c == {top} / stop{i} "
            "do phase := 2, c := 0",
            f"    run -> run when turn == {i} && phase == 2 && c == {top} / done{i} "
            f"do phase := 0, c := 0, turn := {nxt}"]
    token += [f"    run -> run when phase != 0 && c < {top} do c := c + 1", "}"]
    members = ", ".join(f"l{i} = Light(start -> start{i}, stop -> stop{i}, done -> done{i}, "
                        f"sigR -> sigR{i}, sigG -> sigG{i}, sigY -> sigY{i})"
                        for i in range(n))
    return (light + "\n".join(token) +
            f"\nsystem Lights {{\n    compose Token, {members}\n}}\n")


LIMIT = 120.0  # seconds per symbolic check


def bench_symbolic(n: int) -> None:
    from fsmcheck.model import expr as E
    from fsmcheck.symbolic.engines import check_never_symbolic

    two_green = E.disj(*(E.And((E.InState("green", f"l{i}"), E.InState("green", f"l{j}")))
                         for i in range(n) for j in range(i + 1, n)))
    for mutant, engine in ((True, "auto"), (False, "pdr")):
        system = load_text(token_lights_text(n, 20, mutant), "<token lights>").systems["Lights"]
        start = time.perf_counter()
        r = check_never_symbolic(system, two_green, engine,  # type: ignore[arg-type]
                                 Limits(timeout=LIMIT))
        seconds = time.perf_counter() - start
        steps = "" if r.counterexample is None else \
            f", trace of {len(r.counterexample.steps)} reactions (replayed)"
        print(f"token lights {n}{' (mutant)' if mutant else ''}: never two green, "
              f"--engine {engine}: {r.status} in {seconds:.2f} s{steps}"
              f"{'' if r.status != 'unknown' else ' (' + r.message + ')'}", flush=True)


def main(argv: list[str]) -> None:
    if argv[:1] == ["symbolic"]:
        for n in [int(a) for a in argv[1:]] or [8, 32]:
            bench_symbolic(n)
        return
    pairs = [(int(a), int(b)) for a, b in zip(argv[::2], argv[1::2], strict=True)] or \
        [(2, 4), (3, 4), (3, 6)]
    for n, k in pairs:
        bench(n, k)


if __name__ == "__main__":
    main(sys.argv[1:])
