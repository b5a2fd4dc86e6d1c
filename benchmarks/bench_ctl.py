"""Benchmark CTL on "lights N K" (bench_lights.py's workload): the array fixpoints of
``fsmcheck/temporal/ctl.py`` beside the explicit implementation it replaced.

The baseline is ``fsmcheck/temporal/ctl.py`` as of commit 0bcb8a5 (before this change):
the same positions (reachable reactions), but built as Python lists of edges, atoms
evaluated one reaction at a time, ``E[f U g]`` by a Python breadth-first search, fair
``EG`` by a hand-written Tarjan over the reaction graph, and the exploration state by
state when the formula reads an input. The script loads it from git into a temporary
module (its imports adjusted to the modules' current places) and runs both on the same
formulas; their verdicts must agree (every formula here is universal at the top, where
the two semantics coincide).

What each side counts: the wall time of one ``check_ctl`` call, from the model to the
verdict: the exploration of the reachable states, the reaction graph, the labels, and
the evidence (replayed through the simulator). "positions" are the reactions that are
the Kripke structure's nodes (the baseline's "reachable reactions"): more than the
reactions of the exploration when a fairness guard reads an input no guard of that state
reads (the reaction is split on it). numpy and scipy are imported before timing.

Run: ``python benchmarks/bench_ctl.py [N K ...]`` (default: 3 16, about 10^5 states, and
4 11, about 10^6). The baseline runs only below ``--baseline-up-to`` states (default
200,000: at 10^6 it needs minutes per formula); above it the figures it gave on
2026-12-18, running these four ``check_ctl`` calls on lights 4 11 (2 cores shared with
other work; the fair formula was stopped unfinished after 636 s), are shown, marked
"rec.":

    lights 4 11  AG EF l1.green                       holds  58.11 s
    lights 4 11  AG (sigY1 -> AX (sigY1 || sigR1))    holds  76.66 s
    lights 4 11  AG AF l1.green                       fails 129.53 s
    lights 4 11  AG AF l1.green, fair isCar1          (not finished after 636 s)
"""

from __future__ import annotations

import importlib
import importlib.util
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from types import ModuleType

from bench_lights import lights_text

from fsmcheck.lang.formula import parse
from fsmcheck.lang.loader import load_text
from fsmcheck.model import expr as E
from fsmcheck.model.system import System
from fsmcheck.temporal.ctl import check_ctl
from fsmcheck.temporal.fairness import Fairness

BASELINE_COMMIT = "0bcb8a5"
FORMULAS: list[tuple[str, tuple[str, ...]]] = [
    ("AG EF l1.green", ()),  # E[true U g] under AG: backward search, nested
    ("AG (sigY1 -> AX (sigY1 || sigR1))", ()),  # AX
    ("AG AF l1.green", ()),  # EG by strong components; fails, with a lasso
    ("AG AF l1.green", ("isCar1",)),  # fair EG; reactions split on isCar1
]
# (N, K, formula, fairness) -> (verdict, seconds) printed by the baseline (docstring)
RECORDED: dict[tuple[int, int, str, tuple[str, ...]], tuple[str, float | None]] = {
    (4, 11, "AG EF l1.green", ()): ("holds", 58.11),
    (4, 11, "AG (sigY1 -> AX (sigY1 || sigR1))", ()): ("holds", 76.66),
    (4, 11, "AG AF l1.green", ()): ("fails", 129.53),
    (4, 11, "AG AF l1.green", ("isCar1",)): ("?", None),  # not finished after 636 s
}
# Where the baseline's imports are now (the layering moved them).
MOVED = {"from .ltl_syntax import": "from ..lang.formula import"}


def baseline() -> ModuleType | None:
    """The CTL checker of commit 0bcb8a5 as module ``fsmcheck.temporal._ctl_baseline``,
    or None when git cannot show it (not a clone, shallow history)."""
    root = Path(__file__).resolve().parent.parent
    shown = subprocess.run(["git", "show", f"{BASELINE_COMMIT}:fsmcheck/temporal/ctl.py"],
                           cwd=root, capture_output=True, text=True, check=False)
    if shown.returncode != 0:
        return None
    text = shown.stdout
    for old, new in MOVED.items():
        text = text.replace(old, new)
    path = Path(tempfile.mkdtemp()) / "ctl_baseline.py"
    path.write_text(text)
    name = "fsmcheck.temporal._ctl_baseline"
    spec = importlib.util.spec_from_file_location(name, path)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    sys.modules[name] = module
    spec.loader.exec_module(module)
    return module


def timed(check: object, system: System, text: str, fair: tuple[str, ...]) -> tuple[str, float,
                                                                                    str]:
    formula = parse(text, "ctl")
    fairness = Fairness(tuple(E.Signal(s) for s in fair))
    start = time.perf_counter()
    r = check(system, formula, fairness)  # type: ignore[operator]
    return r.status, time.perf_counter() - start, r.message


def positions(message: str) -> str:
    """The count of positions in a result's message (both sides say it)."""
    for word in ("positions", "reachable reactions"):
        if word in message:
            return message.split(f" {word}")[0].rsplit(" ", 1)[-1].lstrip("(")
    return "?"


def main(argv: list[str]) -> None:
    up_to = 200_000
    if "--baseline-up-to" in argv:
        at = argv.index("--baseline-up-to")
        up_to = int(argv[at + 1])
        argv = argv[:at] + argv[at + 2:]
    sizes = [int(a) for a in argv] or [3, 16, 4, 11]
    for module in ("numpy", "scipy.sparse.csgraph"):
        importlib.import_module(module)  # start-up, not checking
    old = baseline()
    print(f"{'system':12} {'states':>10} {'positions':>10}  {'formula':42} "
          f"{'fsmcheck':>14} {'baseline ' + BASELINE_COMMIT:>22} {'speed-up':>9}")
    for n, k in zip(sizes[::2], sizes[1::2], strict=True):
        system = load_text(lights_text(n, k), f"<lights {n} {k}>").systems["Lights"]
        states = (3 * k) ** n
        for text, fair in FORMULAS:
            status, seconds, message = timed(check_ctl, system, text, fair)
            shown = text + (f", fair {', '.join(fair)}" if fair else "")
            if old is not None and states <= up_to:
                b_status, b_seconds, _m = timed(old.check_ctl, system, text, fair)
                if b_status != status:
                    raise SystemExit(f"{shown}: fsmcheck {status}, baseline {b_status}")
                base, bound = f"{b_status} {b_seconds:7.2f} s", ""
            elif (n, k, text, fair) in RECORDED:
                b_status, recorded = RECORDED[(n, k, text, fair)]
                if recorded is None:  # stopped unfinished: the ratio is a lower bound
                    base, bound, b_seconds = "> 636 s rec.", ">", 636.0
                else:
                    base, bound, b_seconds = f"{b_status} {recorded:7.2f} s rec.", "", recorded
            else:
                base, bound, b_seconds = "-", "", float("nan")
            print(f"lights {n} {k:<3} {states:>10,} {positions(message):>10}  {shown:42} "
                  f"{status} {seconds:6.2f} s {base:>22} {bound:>2}{b_seconds / seconds:6.1f}x",
                  flush=True)


if __name__ == "__main__":
    main(sys.argv[1:])
