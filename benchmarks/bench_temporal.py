"""Benchmark: explicit LTL on "lights N K" beside SPIN's ``pan -a`` on the same model.

The model is the workload of ``bench_lights.py`` (N traffic lights with timers 0..K-1,
composed synchronously). fsmcheck checks each property with its Büchi product and SCC
search (:mod:`fsmcheck.temporal.ltl`); SPIN gets the flattened system as Promela
(:mod:`fsmcheck.export.promela`) with the property as an ``ltl`` block, compiled with
``gcc -O2 -DNOREDUCE`` and run as ``./pan -a`` (acceptance cycles). Both must agree on
the verdict. SPIN's first global state is the one before any reaction, so a property
``f`` of fsmcheck's is written ``!started U (started && f)`` for SPIN (its LTL has no X).

Run: ``python benchmarks/bench_temporal.py [N K ...]`` (default: 2 4, 3 4, 3 6).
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
from fsmcheck.export.promela import to_promela
from fsmcheck.lang.loader import load_text
from fsmcheck.temporal.fairness import Fairness
from fsmcheck.temporal.ltl import check_ltl
from fsmcheck.temporal.ltl_syntax import parse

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


def main(argv: list[str]) -> None:
    pairs = [(int(a), int(b)) for a, b in zip(argv[::2], argv[1::2], strict=True)] or \
        [(2, 4), (3, 4), (3, 6)]
    for n, k in pairs:
        bench(n, k)


if __name__ == "__main__":
    main(sys.argv[1:])
