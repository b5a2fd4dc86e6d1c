"""LTL against SPIN on the same models (the Promela export, ``pan -a``), where SPIN and a
C compiler are installed (``.ci/run`` installs SPIN, so CI compares).

SPIN sees the model's global state after each atomic reaction (the inputs and outputs of
that reaction) and, first, the initial state with every signal false; fsmcheck's position
``i`` is reaction ``i``. So fsmcheck's verdict on a formula ``f`` over signals is SPIN's on
``X f`` (written without ``X``, which SPIN's LTL lacks). Machines are receptive (an
``else`` from every state) with one initial state, so no run blocks (SPIN would extend a
blocked run by stuttering; fsmcheck ignores it).
"""

from __future__ import annotations

import shutil
import subprocess
import tempfile
from pathlib import Path

import pytest
from hypothesis import given, reject, settings
from hypothesis import strategies as st

from fsmcheck.export.promela import to_promela
from fsmcheck.lang import formula as T
from fsmcheck.model import expr as E
from fsmcheck.model.machine import Machine, Transition, resolve_else
from fsmcheck.temporal.ltl import check_ltl

from ..random_machines import guards
from .formulas import atoms, ltl_formulas

pytestmark = pytest.mark.skipif(shutil.which("spin") is None or shutil.which("gcc") is None,
                                reason="spin or gcc is not installed")


@st.composite
def receptive_machines(draw: st.DrawFn) -> Machine:
    inputs = ("a", "b")
    states = [f"s{k}" for k in range(draw(st.integers(1, 3)))]
    raw: list[Transition] = []
    for s in states:
        for _ in range(draw(st.integers(0, 2))):
            raw.append(Transition(s, draw(st.sampled_from(states)), draw(guards(inputs, 3)),
                                  draw(st.frozensets(st.sampled_from(("x", "y"))))))
        raw.append(Transition(s, draw(st.sampled_from(states)), E.TRUE,
                              draw(st.frozensets(st.sampled_from(("x", "y")))), is_else=True))
    lines = [Transition(t.source, t.target, t.guard, t.outputs, t.is_else, line=10 + i)
             for i, t in enumerate(raw)]
    return Machine("R", inputs, ("x", "y"), tuple(states), ("s0",),
                   resolve_else(lines))


def to_spin(f: T.Formula) -> str:
    """``f`` in SPIN's LTL syntax."""
    if isinstance(f, T.Atom):
        e = f.expr
        if isinstance(e, E.Const):
            return "true" if e.value else "false"
        assert isinstance(e, E.Signal)
        return e.name
    if isinstance(f, T.Not):
        return f"!({to_spin(f.arg)})"
    if isinstance(f, (T.Always, T.Eventually, T.Next)):
        assert not isinstance(f, T.Next), "SPIN's LTL has no X"
        op = {T.Always: "[]", T.Eventually: "<>"}[type(f)]
        return f"{op} ({to_spin(f.arg)})"
    if isinstance(f, T.WeakUntil):
        a, b = to_spin(f.left), to_spin(f.right)
        return f"((({a}) U ({b})) || [] ({a}))"
    assert not isinstance(f, T.Quantified)
    op = {T.And: "&&", T.Or: "||", T.Implies: "->", T.Iff: "<->", T.Until: "U",
          T.Release: "V"}[type(f)]
    return f"(({to_spin(f.left)}) {op} ({to_spin(f.right)}))"


def spin_holds(m: Machine, f: T.Formula, work: Path) -> bool:
    # SPIN's LTL has no X (without -DNXT); `started` marks the states after a reaction,
    # so `!started U (started && f)` says `X f`.
    model = to_promela(m).replace(":: atomic {", ":: atomic {\n        started = true;")
    model = "bool started;\n" + model + f"ltl p {{ !started U (started && ({to_spin(f)})) }}\n"
    (work / "model.pml").write_text(model)
    try:
        subprocess.run(["spin", "-a", "model.pml"], cwd=work, check=True,
                       capture_output=True, timeout=20)
    except subprocess.TimeoutExpired:
        # SPIN's own LTL-to-never-claim translation can blow up (e.g. on `<->` over a
        # weak until): the oracle has no answer for this formula, so it is no example.
        reject()
    subprocess.run(["gcc", "-O0", "-DNOREDUCE", "-o", "pan", "pan.c"], cwd=work,
                   check=True, capture_output=True, timeout=60)
    out = subprocess.run(["./pan", "-a", "-n"], cwd=work, capture_output=True, text=True,
                         timeout=60).stdout
    assert "errors:" in out, out
    return "errors: 0" in out


SIGNALS = atoms(signals=("a", "b", "x", "y"), states=())


@settings(max_examples=12, deadline=None)
@given(receptive_machines(), ltl_formulas(SIGNALS, max_leaves=5, with_next=False))
def test_ltl_agrees_with_spin(m: Machine, f: T.Formula) -> None:
    ours = check_ltl(m, f).status
    assert ours in ("holds", "fails")
    with tempfile.TemporaryDirectory() as work:
        assert (ours == "holds") == spin_holds(m, f, Path(work)), T.to_string(f)
