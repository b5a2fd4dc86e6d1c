"""fsmcheck.testing: assert_refines and assert_conforms, and what their failures say.

The expected failing steps are computed here with the plain simulator on the
specification (a reference independent of the suites, the learner and the tracker).
"""

from __future__ import annotations

import re
from pathlib import Path

import pytest

from examples.light_impls import Light, TiredLight
from examples.traffic_light_impl import HastyController, TrafficLightController
from fsmcheck.analyses.simulate import update
from fsmcheck.lang.loader import load_file
from fsmcheck.model.machine import Symbol
from fsmcheck.testing import assert_conforms, assert_refines

from .conftest import ROOT

TL = f"{ROOT / 'specs' / 'traffic_light.fsm'}:TrafficLight"
ORDER = f"{ROOT / 'specs' / 'light_order.fsm'}:LightOrder"


def _table(message: str) -> list[tuple[Symbol, Symbol]]:
    """The (input, output) columns of a failure's table."""
    rows = []
    for line in message.splitlines():
        m = re.match(r"\s+\d+\s+(\{[^}]*\}|absent)\s+(\{[^}]*\}|absent)\s", line)
        if m:
            rows.append(tuple(frozenset() if c == "absent" else
                              frozenset(c.strip("{}").split(", ")) for c in m.groups()))
    return rows  # type: ignore[return-value]


def _first_divergence(behavior: list[tuple[Symbol, Symbol]]) -> int | None:
    tl = load_file(ROOT / "specs" / "traffic_light.fsm").machine("TrafficLight")
    state = "red"
    for i, (x, y) in enumerate(behavior):
        r = update(tl, state, x)
        assert r is not None
        if r[1] != y:
            return i
        state = r[0]
    return None


def test_correct_controllers_refine() -> None:
    assert_refines(TrafficLightController, TL)
    assert_refines(Light, TL)
    assert_refines("examples.light_impls:Light", ORDER)  # non-deterministic: learned


def test_a_hasty_controller_fails_with_the_table() -> None:
    with pytest.raises(AssertionError) as info:
        assert_refines(HastyController, TL)
    message = str(info.value)
    assert message.startswith(
        "examples.traffic_light_impl:HastyController does not refine TrafficLight:")
    behavior = _table(message)
    # The behavior is the implementation's, and its last step is the first the
    # specification cannot produce.
    impl = HastyController()
    assert [frozenset(impl.react(x)) for x, _y in behavior] == [y for _x, y in behavior]
    assert _first_divergence(behavior) == len(behavior) - 1
    assert f"at step {len(behavior) - 1} no state of TrafficLight can react so" in message


def test_a_tired_light_fails_light_order_after_five_cycles() -> None:
    pytest.importorskip("aalpy")
    with pytest.raises(AssertionError) as info:
        assert_refines(TiredLight, ORDER, random_tests=300)
    behavior = _table(str(info.value))
    impl = TiredLight()
    assert [frozenset(impl.react(x)) for x, _y in behavior] == [y for _x, y in behavior]
    assert sum(y == {"sigY"} for _x, y in behavior) == 5
    assert behavior[-1] == (frozenset({"timeG"}), frozenset({"sigR"}))
    assert "LightOrder can be in" in str(info.value)


def test_assert_conforms_on_pairs_and_files(tmp_path: Path) -> None:
    good = [({"timeR"}, {"sigR"}), ({"timeR", "isCar"}, {"sigG"}), (set(), {"sigG"})]
    assert_conforms(good, TL)
    bad = [*good, ({"timeG"}, {"sigR"})]
    with pytest.raises(AssertionError) as info:
        assert_conforms(bad, TL)
    message = str(info.value)
    expected = _first_divergence([(frozenset(x), frozenset(y)) for x, y in bad])
    assert expected == 3
    assert "at step 3 no state of TrafficLight can react so" in message
    assert re.search(r"3\s+\{timeG\}\s+\{sigR\}\s+\{green\}", message)
    log = tmp_path / "log.csv"
    log.write_text("timeR,timeG,timeY,isCar,sigR,sigG,sigY\n1,0,0,1,0,1,0\n0,0,0,0,0,0,1\n")
    with pytest.raises(AssertionError, match="at step 1 no state"):
        assert_conforms(log, TL)
    with pytest.raises(ValueError, match=r"FILE\.fsm:NAME"):
        assert_conforms(good, "traffic_light.fsm")
