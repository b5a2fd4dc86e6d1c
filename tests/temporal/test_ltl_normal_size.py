"""Formulas whose negation normal form explodes: ``a W b`` becomes ``b R (a || b)`` and
``a <-> b`` names each side twice, so ``a W a W ... W a`` doubles with every ``W``. The
size is counted before anything is built, and a check of such a formula is ``unknown``
at once (exit code 3) with the reason, on every engine, instead of running out of time
or memory while translating it."""

from __future__ import annotations

import io
import time
from contextlib import redirect_stderr, redirect_stdout
from pathlib import Path

import pytest
from hypothesis import given, settings

from fsmcheck.cli.main import main
from fsmcheck.lang import formula as T
from fsmcheck.temporal.ltl_normal import (
    MAX_NORMAL_SIZE,
    FormulaTooLarge,
    nnf,
    normal_size,
)

from .formulas import ltl_formulas


def nodes(f: T.Formula) -> int:
    """Operators and atoms of ``f`` as a tree (each occurrence counted)."""
    if isinstance(f, (T.And, T.Or, T.Until, T.Release)):
        return 1 + nodes(f.left) + nodes(f.right)
    if isinstance(f, (T.Not, T.Next)):
        return 1 + nodes(f.arg)
    assert isinstance(f, T.Atom), f"not in negation normal form: {f!r}"
    return 1


@settings(max_examples=300, deadline=None)
@given(ltl_formulas(max_leaves=10))
def test_the_size_is_counted_exactly(f: T.Formula) -> None:
    assert normal_size(f) == nodes(nnf(f))
    assert normal_size(f, True) == nodes(nnf(f, True))


def test_a_chain_of_weak_untils_is_refused_before_it_is_built() -> None:
    a = T.parse("a")
    chain: T.Formula = a
    for _ in range(40):
        chain = T.WeakUntil(a, chain)
    start = time.perf_counter()
    with pytest.raises(FormulaTooLarge) as info:
        nnf(chain)
    assert info.value.size == normal_size(chain) > 2 ** 40
    assert time.perf_counter() - start < 5  # counted, not built (2^40 nodes)
    ok = a
    while normal_size(T.WeakUntil(a, ok)) <= MAX_NORMAL_SIZE:
        ok = T.WeakUntil(a, ok)
    assert nodes(nnf(ok)) == normal_size(ok)  # up to the limit it is translated


@pytest.mark.parametrize("engine", ["explicit", "bdd", "bmc"])
def test_the_check_is_unknown_with_the_reason(tmp_path: Path, engine: str) -> None:
    chain = " W ".join(["a"] * 30)
    iff = " <-> ".join(["a"] * 30)
    spec = tmp_path / "hostile.fsm"
    spec.write_text("machine M {\n  input a\n  initial s\n  s -> s when a\n  s -> s else\n"
                    f"  check ltl {chain}\n  check ltl G ({iff})\n  check ltl G (a || !a)\n}}\n")
    out, err = io.StringIO(), io.StringIO()
    with redirect_stdout(out), redirect_stderr(err):
        code = main(["check", str(spec), "--engine", engine])
    assert code == 3, (err.getvalue(), out.getvalue()[-800:])
    text = out.getvalue()
    assert text.count("not decided: its negation normal form has") == 2, text
    assert "more than the 100,000 fsmcheck translates" in text
    assert "check ltl G (a || !a) ... holds" in text or engine == "bmc"  # bounded: unknown
