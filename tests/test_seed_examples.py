"""The seed's worked examples (section 1.2 of the textbook chapter), exactly as given.

The machines are the project's own specs (``specs/``), so these tests also pin the
specs to the figures they claim to be.
"""

from __future__ import annotations

import pytest

from fsmcheck.analyses.determinacy import check_deterministic, check_receptive
from fsmcheck.analyses.simulate import (
    all_traces,
    behaviors,
    is_trace,
    possible_updates,
    run,
    update,
)
from fsmcheck.lang.loader import load_file, load_text
from fsmcheck.model.machine import Machine, Symbol

from .conftest import SPECS


def sym(*names: str) -> Symbol:
    return frozenset(names)


ABSENT = sym()

# Example 1.10 (and 1.11): {timeR}, {timeR, isCar}, absent, {timeG}, {timeY}, absent
EXAMPLE_INPUTS = [sym("timeR"), sym("timeR", "isCar"), ABSENT, sym("timeG"), sym("timeY"),
                  ABSENT]
EXAMPLE_OUTPUTS = (sym("sigR"), sym("sigG"), sym("sigG"), sym("sigY"), sym("sigR"),
                   sym("sigR"))
OTHER_OUTPUTS = (sym("sigR"), sym("sigR"), sym("sigR"), sym("sigG"), sym("sigG"),
                 sym("sigG"))
EXAMPLE_TRACE = ("({timeR}, red, {sigR}), ({timeR, isCar}, red, {sigG}), "
                 "(absent, green, {sigG}), ({timeG}, green, {sigY}), "
                 "({timeY}, yellow, {sigR}), (absent, red, {sigR})")


@pytest.fixture(scope="module")
def traffic_light() -> Machine:
    return load_file(SPECS / "traffic_light.fsm").machine("TrafficLight")


@pytest.fixture(scope="module")
def cars() -> Machine:
    return load_file(SPECS / "cars.fsm").machine("Cars")


@pytest.fixture(scope="module")
def light_order() -> Machine:
    return load_file(SPECS / "light_order.fsm").machine("LightOrder")


# -- Example 1.8: the formal five-tuple of Figure 1.5 and two sample updates ---------------


def test_example_1_8_five_tuple(traffic_light: Machine) -> None:
    assert set(traffic_light.states) == {"red", "yellow", "green"}
    assert set(traffic_light.inputs) == {"timeR", "timeY", "timeG", "isCar"}
    assert set(traffic_light.outputs) == {"sigR", "sigY", "sigG"}
    assert traffic_light.initial == ("red",)


def test_example_1_8_sample_updates(traffic_light: Machine) -> None:
    assert update(traffic_light, "red", sym("timeR", "isCar")) == ("green", sym("sigG"))
    # "The latter update corresponds to the edge labeled with else out of state red."
    assert update(traffic_light, "red", sym("timeR")) == ("red", sym("sigR"))


# -- Example 1.9: possibleUpdates of Figure 1.6 ----------------------------------------------


def test_example_1_9(cars: Machine) -> None:
    assert cars.inputs == ()  # Inputs = {absent}
    assert set(cars.outputs) == {"isCar"}
    assert set(cars.initial) == {"noCar", "car"}
    both = frozenset({("noCar", ABSENT), ("car", sym("isCar"))})
    assert possible_updates(cars, "noCar", ABSENT) == both
    assert possible_updates(cars, "car", ABSENT) == both


# -- Example 1.10: output sequence and trace of Figure 1.5 -------------------------------------


def test_example_1_10(traffic_light: Machine) -> None:
    trace = run(traffic_light, EXAMPLE_INPUTS)
    assert trace.blocked is None
    assert trace.outputs == EXAMPLE_OUTPUTS
    assert trace.states == ("red", "red", "green", "green", "yellow", "red", "red")
    assert [(s.input, s.state, s.output) for s in trace.steps] == [
        (sym("timeR"), "red", sym("sigR")),
        (sym("timeR", "isCar"), "red", sym("sigG")),
        (ABSENT, "green", sym("sigG")),
        (sym("timeG"), "green", sym("sigY")),
        (sym("timeY"), "yellow", sym("sigR")),
        (ABSENT, "red", sym("sigR")),
    ]
    assert trace.seed_notation(traffic_light.inputs, traffic_light.outputs) == EXAMPLE_TRACE
    assert is_trace(traffic_light, trace) is None


# -- Example 1.11: Figure 1.7 on the same inputs -------------------------------------------------


def test_example_1_11(light_order: Machine) -> None:
    outs = behaviors(light_order, EXAMPLE_INPUTS)
    assert EXAMPLE_OUTPUTS in outs
    assert OTHER_OUTPUTS in outs
    traces, truncated = all_traces(light_order, EXAMPLE_INPUTS)
    assert not truncated
    # Two possible updates in every state on every input: 2^6 traces, all distinct.
    assert len(traces) == 64
    assert len({t.states for t in traces}) == 64
    for t in traces:
        assert t.blocked is None
        assert is_trace(light_order, t) is None


def test_figure_1_8_computation_tree_size(light_order: Machine) -> None:
    """1 + 2 + 4 + 8 = 15 nodes for the first three inputs (a node per trace prefix)."""
    prefixes = {t.steps[:k] for t in all_traces(light_order, EXAMPLE_INPUTS[:3])[0]
                for k in range(4)}
    assert len(prefixes) == 15


# -- Determinacy and receptiveness of Figures 1.5-1.7, with their witnesses --------------------


def test_figure_1_5_deterministic_and_receptive(traffic_light: Machine) -> None:
    assert check_deterministic(traffic_light).holds
    assert check_receptive(traffic_light).holds


def test_figure_1_6_not_deterministic_but_receptive(cars: Machine) -> None:
    result = check_deterministic(cars)
    assert result.status == "fails"
    assert [w.describe() for w in result.witnesses] == [
        "update(noCar, absent) enables lines 7 and 8",
        "update(car, absent) enables lines 9 and 10",
        "several initial states: noCar, car",
    ]
    assert check_receptive(cars).holds


def test_figure_1_7_not_deterministic_but_receptive(light_order: Machine) -> None:
    result = check_deterministic(light_order)
    assert result.status == "fails"
    assert [w.describe(light_order.inputs) for w in result.witnesses] == [
        "update(red, absent) enables lines 10 and 11",
        "update(green, absent) enables lines 12 and 13",
        "update(yellow, absent) enables lines 14 and 15",
    ]
    assert check_receptive(light_order).holds


# -- Stuttering: the default (absent is an ordinary input) and the Lee-Varaiya one ---------------


def _with_stutter(path: str, name: str) -> Machine:
    text = (SPECS / path).read_text(encoding="utf-8")
    head, _, rest = text.partition(f"machine {name} {{\n")
    return load_text(f"{head}machine {name} {{\n    stutter\n{rest}").machine(name)


def test_default_convention_reacts_to_absent(traffic_light: Machine) -> None:
    assert not traffic_light.stutter
    # Example 1.10's third reaction: absent in green gives {sigG} (the else edge).
    assert update(traffic_light, "green", ABSENT) == ("green", sym("sigG"))
    assert update(traffic_light, "red", ABSENT) == ("red", sym("sigR"))


def test_stutter_convention() -> None:
    m = _with_stutter("traffic_light.fsm", "TrafficLight")
    assert m.stutter
    for s in m.states:  # update(s, absent) = (s, absent)
        assert update(m, s, ABSENT) == (s, ABSENT)
        assert possible_updates(m, s, ABSENT) == frozenset({(s, ABSENT)})
    # Present inputs are unaffected.
    assert update(m, "red", sym("timeR", "isCar")) == ("green", sym("sigG"))
    trace = run(m, EXAMPLE_INPUTS)
    assert trace.outputs == (sym("sigR"), sym("sigG"), ABSENT, sym("sigY"), sym("sigR"),
                             ABSENT)
    assert is_trace(m, trace) is None
    assert check_deterministic(m).holds and check_receptive(m).holds


def test_stutter_makes_cars_deterministic_on_absent() -> None:
    """Cars has only the absent input: with stuttering, its guards never get to overlap;
    the two initial states remain."""
    m = _with_stutter("cars.fsm", "Cars")
    result = check_deterministic(m)
    assert [w.describe() for w in result.witnesses] == ["several initial states: noCar, car"]
    assert possible_updates(m, "car", ABSENT) == frozenset({("car", ABSENT)})
    assert check_receptive(m).holds
