"""Temporal checks in spec files: ``check ltl``, ``check ctl`` and ``fair`` declarations,
end to end through the loader and the check registry; the modules' docstring examples."""

from __future__ import annotations

import doctest
import importlib
from pathlib import Path

import pytest

from fsmcheck.checks import run_checks
from fsmcheck.errors import FsmError
from fsmcheck.lang.loader import load_file
from fsmcheck.model import expr as E


@pytest.mark.parametrize("name", ["fsmcheck.lang.formula", "fsmcheck.temporal.ltl",
                                  "fsmcheck.temporal.ctl", "fsmcheck.temporal.fairness"])
def test_doctests(name: str) -> None:
    result = doctest.testmod(importlib.import_module(name), optionflags=doctest.ELLIPSIS)
    assert result.failed == 0 and result.attempted > 0


def test_the_liveness_spec() -> None:
    spec = load_file("specs/liveness.fsm")
    outcomes = list(run_checks(spec))
    assert all(not isinstance(o, FsmError) and o.status == "holds" for o in outcomes)
    unfair = [o for o in outcomes if not isinstance(o, FsmError) and o.check.negated]
    assert len(unfair) == 2
    for o in unfair:  # the evidence of `check not`: a run that never turns green
        assert not isinstance(o, FsmError)
        t = o.result.counterexample
        assert t is not None and t.loop_start is not None
        assert all(dict(s.state.parts)["TrafficLight"] != "green"  # type: ignore[attr-defined]
                   for s in t.steps[t.loop_start:])


def test_fair_declarations_are_read_like_guards(tmp_path: Path) -> None:
    f = tmp_path / "fair.fsm"
    f.write_text("machine M {\n    input go\n    output on\n    initial idle\n"
                 "    fair go\n    fair idle\n"
                 "    idle -> busy when go / on\n    idle -> idle else\n    busy -> idle\n"
                 "    check ltl G F on\n    check ctl AG AF busy\n}\n")
    spec = load_file(str(f))
    assert spec.checks[0].fairness == (E.Signal("go"), E.InState("idle"))
    assert [o.status for o in run_checks(spec) if not isinstance(o, FsmError)] == \
        ["holds", "holds"]


def test_a_bad_fair_guard_is_an_error_at_its_position(tmp_path: Path) -> None:
    f = tmp_path / "fair.fsm"
    f.write_text("machine M {\n    input go\n    initial idle\n    fair stop\n"
                 "    idle -> idle\n}\n")
    with pytest.raises(FsmError) as err:
        load_file(str(f))
    assert f"{f}:4:10: error: undeclared name 'stop' in M" in err.value.render()
