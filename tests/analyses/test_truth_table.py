"""The truth-table decision of pure-signal guards against z3's, and what a small spec's
check leaves unloaded.

:class:`~fsmcheck.analyses.determinacy.TruthTable` decides determinacy and
receptiveness of machines whose guards read a few pure signals, so that a small check
does not load z3 (40 ms of its start-up). Its witnesses must be z3's canonical ones
(``GuardSolver.find``: signals in declaration order, each absent when it can be), or
the verdicts and the printed witnesses would depend on which solver ran.
"""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from fsmcheck.analyses import determinacy
from fsmcheck.analyses.determinacy import TruthTable, find_nondeterminism, find_unreceptive
from fsmcheck.compile.z3guards import GuardSolver
from fsmcheck.model import expr as E
from fsmcheck.model.machine import Machine

from ..random_machines import INPUT_POOL, guards, machines

ROOT = Path(__file__).resolve().parents[2]


@settings(max_examples=150, deadline=None)
@given(st.lists(guards(INPUT_POOL), min_size=1, max_size=3))
def test_same_witness_as_z3(constraints: list[E.Expr]) -> None:
    assert TruthTable(INPUT_POOL).find(*constraints) == GuardSolver(INPUT_POOL).find(*constraints)


def test_witness_is_least_in_declaration_order() -> None:
    a, b, c = E.Signal("a"), E.Signal("b"), E.Signal("c")
    # a || b: {b} (a absent first); !a && (b || c): {c}; a || (b && c): {b, c}
    assert TruthTable("abc").find(E.Or((a, b))) == (frozenset("b"), ())
    assert TruthTable("abc").find(E.Not(a), E.Or((b, c))) == (frozenset("c"), ())
    assert TruthTable("abc").find(E.Or((a, E.And((b, c))))) == (frozenset("bc"), ())
    assert TruthTable("abc").find(a, E.Not(a)) is None


@settings(max_examples=60, deadline=None)
@given(machines())
def test_same_verdicts_and_witnesses_as_z3(m: Machine) -> None:
    assert TruthTable.applies(m)
    table = find_nondeterminism(m), find_unreceptive(m)
    with pytest.MonkeyPatch.context() as mp:
        mp.setattr(TruthTable, "applies", classmethod(lambda cls, machine: False))
        assert (find_nondeterminism(m), find_unreceptive(m)) == table
        assert not isinstance(determinacy._solver(m), TruthTable)


def test_not_applied_beyond_its_scope() -> None:
    """Variables, valued inputs, or more than MAX_SIGNALS signals read in one state: z3."""
    from fsmcheck.lang.loader import load_text

    many = ", ".join(f"s{i}" for i in range(TruthTable.MAX_SIGNALS + 1))
    wide_guard = " && ".join(f"s{i}" for i in range(TruthTable.MAX_SIGNALS + 1))
    spec = load_text(f"""
machine Wide {{
    input {many}
    initial p
    p -> p when {wide_guard}
}}
machine Counted {{
    input a
    var n : 0..3 = 0
    initial p
    p -> p when a && n < 3
}}
machine Valued {{
    input i : {{x, y}}
    initial p
    p -> p when i == x
}}
machine Small {{
    input a, b
    initial p
    p -> p when a || !b
}}
""")
    assert [TruthTable.applies(spec.machine(n)) for n in ("Wide", "Counted", "Valued", "Small")
            ] == [False, False, False, True]


def test_small_check_loads_neither_z3_nor_the_extensions() -> None:
    """``check specs/traffic_light.fsm`` (determinacy, LTL and CTL on a machine of three
    states) needs no z3, no hybrid or statechart lowering, no two-machine analyses, no
    Python-class importer, and neither numpy.ma nor the optional ``regex`` of lark."""
    code = (
        "import sys\n"
        "from fsmcheck.cli.main import main\n"
        "sys.argv = ['fsmcheck', 'check', 'specs/traffic_light.fsm']\n"
        "try:\n    main()\nexcept SystemExit as e:\n    assert not e.code, e.code\n"
        "print(' '.join(sorted(m for m in sys.modules)), file=sys.stderr)\n")
    r = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True,
                       text=True, check=True)
    loaded = set(r.stderr.split())
    assert "fsmcheck.checks" in loaded and "fsmcheck.temporal.ctl" in loaded  # it ran
    for unwanted in ("z3", "numpy.ma", "regex", "fsmcheck.model.hybrid",
                     "fsmcheck.lang.lower_hybrid", "fsmcheck.hybrid",
                     "fsmcheck.lang.lower_hierarchy", "fsmcheck.lang.hierarchy",
                     "fsmcheck.analyses.refinement", "fsmcheck.analyses.simulation",
                     "fsmcheck.analyses.bisimulation", "fsmcheck.importers.pyclass"):
        assert unwanted not in loaded, unwanted
