"""Minimisation of real machines (MCNC/LGSynth91 KISS2 benchmarks) against a naive,
explicit minimisation over every input symbol."""

from __future__ import annotations

import itertools
from pathlib import Path

import pytest

from fsmcheck.analyses.bisimulation import check_bisimulation
from fsmcheck.analyses.minimise import minimise
from fsmcheck.analyses.refinement import check_containment
from fsmcheck.analyses.simulate import reactions
from fsmcheck.model.machine import Machine

CORPUS = Path("/work/shared/corpora/kiss2")
kiss2 = pytest.importorskip("fsmcheck.importers.kiss2")

# Machines with at most 4 input signals, so that the naive oracle can list the symbols.
FILES = ["bbara", "bbtas", "dk14", "dk16", "ex2", "ex7", "lion9", "s27", "s298"]


def naive_classes(m: Machine) -> int:
    """The number of bisimulation classes of the reachable states, by signature
    refinement over explicit input symbols and the plain simulator's reactions."""
    symbols = [frozenset(c) for n in range(len(m.inputs) + 1)
               for c in itertools.combinations(m.inputs, n)]
    reach, todo = set(m.initial), list(m.initial)
    while todo:
        s = todo.pop()
        for x in symbols:
            for r in reactions(m, s, x):
                if r.target not in reach:
                    reach.add(r.target)
                    todo.append(r.target)
    states = sorted(reach)
    block = dict.fromkeys(states, 0)
    while True:
        sig = {s: (block[s], frozenset((x, r.output, block[r.target]) for x in symbols
                                       for r in reactions(m, s, x))) for s in states}
        ids: dict[object, int] = {}
        new = {s: ids.setdefault(sig[s], len(ids)) for s in states}
        if len(set(new.values())) == len(set(block.values())):
            return len(set(new.values()))
        block = new


@pytest.mark.parametrize("name", FILES)
def test_minimise_kiss2(name: str) -> None:
    path = CORPUS / f"{name}.kiss2"
    if not path.exists():
        pytest.skip("the KISS2 corpus is not available here")
    m = kiss2.load_kiss2(path)
    q = minimise(m).machine
    assert len(q.states) == naive_classes(m) <= len(m.states)
    assert check_bisimulation(m, q).holds
    assert check_containment(m, q).holds and check_containment(q, m).holds


# Guard-rich machines (each state tests its own few of 18 to 27 signals): the regions of
# input symbols multiply, and minimisation refines canonical signatures instead.
@pytest.mark.parametrize(("name", "states"), [("s510", 47), ("scf", 94), ("s832", 24)])
def test_minimise_guard_rich_kiss2(name: str, states: int) -> None:
    path = CORPUS / f"{name}.kiss2"
    if not path.exists():
        pytest.skip("the KISS2 corpus is not available here")
    m = kiss2.load_kiss2(path)
    q = minimise(m).machine
    assert len(q.states) == states
    assert check_bisimulation(m, q).holds
    assert check_containment(m, q).holds and check_containment(q, m).holds
