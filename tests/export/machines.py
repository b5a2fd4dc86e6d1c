"""Machines the export tests share: the specs, and small ones with the awkward features."""

from __future__ import annotations

import random
from pathlib import Path

from fsmcheck.analyses.simulate import reactions
from fsmcheck.lang.loader import load_file, load_text
from fsmcheck.model.machine import Machine
from fsmcheck.model.signals import count_symbols, is_valid_symbol
from fsmcheck.model.signals import symbols as valid_symbols

ROOT = Path(__file__).resolve().parents[2]
SPEC_FILES = sorted((ROOT / "specs").glob("*.fsm"))

COUNTER = load_text("""
machine Counter {
    input tick, reset
    output full
    var n : 0..3 = 0
    var seen : bool = false
    initial run
    run -> run when reset do n := 0, seen := false
    run -> run when tick && !reset && n < 3 do n := n + 1, seen := true
    run -> run when tick && !reset && n == 3 / full do n := 0
    run -> run else
}
""").machine("Counter")

STUTTERING = load_text("""
machine Sleepy {
    input a, b
    output x
    stutter
    initial s
    s -> t when a || b / x
    t -> s when a && !b
}
""").machine("Sleepy")


def spec_machines() -> list[Machine]:
    """Every machine defined by a file of ``specs/`` (systems and hierarchical machines,
    whose states are configurations such as ``run.{A: a, B: b}``, excluded)."""
    out = []
    for f in SPEC_FILES:
        spec = load_file(f)
        out.extend(spec.machines[n] for n in spec.own
                   if n not in spec.systems and n not in spec.hierarchies
                   and not spec.machines[n].variables)
    return out


def symbols(machine: Machine, limit: int = 1024, seed: int = 0) -> list[frozenset[str]]:
    """Every input symbol when there are few, else ``limit`` random ones (and absent);
    an enumerated signal has at most one value in each."""
    ins = machine.inputs
    if count_symbols(ins) <= limit:
        return sorted(valid_symbols(ins), key=lambda x: (len(x), sorted(x)))
    rng = random.Random(seed)
    return [frozenset()] + [x for x in (frozenset(s for s in ins if rng.random() < 0.5)
                                        for _ in range(limit)) if is_valid_symbol(x)]


def update_relation(machine: Machine, syms: list[frozenset[str]]
                    ) -> dict[tuple[str, frozenset[str]], frozenset[tuple[str, frozenset[str]]]]:
    """(state, symbol) -> the set of (next state, output): the machine's behaviour."""
    return {(s, x): frozenset((r.target, r.output) for r in reactions(machine, s, x))
            for s in machine.states for x in syms}
