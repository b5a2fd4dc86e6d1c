"""Python state machines (fsmcheck/importers/pyclass.py) against the libraries themselves.

The classes here are written in the style of the libraries' documentation (the
python-statemachine traffic light, transitions' matter). Each imported model is compared
with the real library object on random event sequences: the library's own state after
each event, and its refusal of an event (an exception) where the model blocks.
"""

from __future__ import annotations

import random
from pathlib import Path

import pytest

from fsmcheck.analyses.simulate import update
from fsmcheck.cli.main import main
from fsmcheck.errors import FsmUsageError
from fsmcheck.importers.pyclass import import_python
from fsmcheck.lang.loader import load_file
from fsmcheck.model.machine import Machine

from ..conftest import ROOT

statemachine = pytest.importorskip("statemachine")
transitions = pytest.importorskip("transitions")
from statemachine import State, StateMachine  # noqa: E402
from statemachine.exceptions import TransitionNotAllowed  # noqa: E402
from transitions import Machine as TMachine  # noqa: E402
from transitions import MachineError  # noqa: E402
from transitions.extensions import HierarchicalMachine  # noqa: E402

HERE = "tests.importers.test_pyclass"


class TrafficLightMachine(StateMachine):
    "A traffic light machine"

    green = State(initial=True)
    yellow = State()
    red = State()

    cycle = green.to(yellow) | yellow.to(red) | red.to(green)
    slowdown = green.to(yellow)
    stop = yellow.to(red)
    go = red.to(green)


class GuardedLight(StateMachine):
    "Conditions: a method, an expression of names, a callable, a known predicate"

    red = State(initial=True)
    green = State()
    yellow = State()

    go = (red.to(green, cond="car_waiting and not emergency")
          | red.to(yellow, cond="In('yellow')")  # never: the source is red
          | green.to(yellow, cond=lambda: True) | yellow.to(red))
    hold = red.to.itself(unless="car_waiting") | green.to.itself()

    def __init__(self) -> None:
        self.car, self.alarm, self.code = False, False, True
        super().__init__()

    def car_waiting(self) -> bool:
        return self.car

    def emergency(self) -> bool:
        return self.alarm


class Matter:
    def __init__(self) -> None:
        self.hot = False

    def is_hot(self) -> bool:
        return self.hot


STATES = ["solid", "liquid", "gas", "plasma"]
TRANSITIONS = [
    {"trigger": "melt", "source": "solid", "dest": "liquid"},
    {"trigger": "evaporate", "source": "liquid", "dest": "gas", "conditions": "is_hot"},
    {"trigger": "sublimate", "source": "solid", "dest": "gas"},
    {"trigger": "ionize", "source": "gas", "dest": "plasma"},
    {"trigger": "heat", "source": "*", "dest": None},  # internal: stays
    {"trigger": "cool", "source": "gas", "dest": "liquid", "unless": ["is_solid"]},
]
matter = TMachine(Matter(), states=STATES, transitions=TRANSITIONS, initial="solid")
lenient = TMachine(Matter(), states=STATES, transitions=TRANSITIONS, initial="solid",
                   ignore_invalid_triggers=True, auto_transitions=False)
nested = HierarchicalMachine(states=["idle", {"name": "busy", "children": ["a", "b"]}],
                             transitions=[["start", "idle", "busy_a"]], initial="idle")


class Shop(StateMachine):
    class shopping(State.Compound):
        browsing = State(initial=True)
        paying = State()
        pay = browsing.to(paying)

    done = State(final=True)
    leave = shopping.to(done)


def _model_step(m: Machine, state: str, event: str, conditions: dict[str, bool]
                ) -> tuple[str, frozenset[str]] | None:
    x = frozenset({event} | {c for c, v in conditions.items() if v and c in m.inputs})
    return update(m, state, x)


def test_the_traffic_light_as_the_library_runs_it() -> None:
    m = load_file(f"{HERE}:TrafficLightMachine").machine("TrafficLightMachine")
    assert m.inputs == ("cycle", "slowdown", "stop", "go")
    assert m.states == m.outputs == ("green", "yellow", "red")
    rng = random.Random(1)
    for _ in range(40):
        sm, state = TrafficLightMachine(), m.initial[0]
        for _ in range(12):
            event = rng.choice(m.inputs)
            r = _model_step(m, state, event, {})
            try:
                sm.send(event)
            except TransitionNotAllowed:
                assert r is None  # the library refuses: the model blocks
                break
            assert r == (sm.current_state_value, frozenset({sm.current_state_value}))
            state = r[0]
    # No event (or two at once): the light stays and shows its state.
    assert update(m, "green", frozenset()) == ("green", frozenset({"green"}))
    assert update(m, "green", frozenset({"cycle", "go"})) == ("green", frozenset({"green"}))


def test_conditions_become_guards_or_free_inputs() -> None:
    imported = import_python(f"{HERE}:GuardedLight")
    m = imported.machine
    assert imported.over_approximates
    free = set(m.inputs) - {"go", "hold"}
    assert {"car_waiting", "emergency"} <= free and len(free) == 3  # and the lambda's
    assert any("car_waiting" in n and "over-approximates" in n for n in imported.notes)
    lam = (free - {"car_waiting", "emergency"}).pop()
    rng = random.Random(2)
    for _ in range(60):
        sm, state = GuardedLight(), "red"
        for _ in range(10):
            sm.car, sm.alarm = rng.random() < 0.5, rng.random() < 0.3
            event = rng.choice(["go", "hold"])
            r = _model_step(m, state, event, {"car_waiting": sm.car, "emergency": sm.alarm,
                                              lam: True})
            try:
                sm.send(event)
            except TransitionNotAllowed:
                assert r is None
                break
            assert r is not None and r[0] == sm.current_state_value
            state = r[0]


def test_transitions_matter_as_the_library_runs_it() -> None:
    for name, ignores in (("matter", False), ("lenient", True)):
        imported = import_python(f"{HERE}:{name}")
        m = imported.machine
        assert m.inputs == ("melt", "evaporate", "sublimate", "ionize", "heat", "cool",
                            "is_hot")  # is_solid is known: decided from the source
        assert any("to_<state>" in n for n in imported.notes) == (name == "matter")
        rng = random.Random(3)
        for _ in range(60):
            model = Matter()
            TMachine(model, states=STATES, transitions=TRANSITIONS, initial="solid",
                     ignore_invalid_triggers=ignores)
            state = "solid"
            for _ in range(10):
                model.hot = rng.random() < 0.5
                event = rng.choice(m.inputs[:-1])
                r = _model_step(m, state, event, {"is_hot": model.hot})
                try:
                    model.trigger(event)
                except MachineError:
                    assert r is None and not ignores
                    break
                assert r == (model.state, frozenset({model.state}))
                state = r[0]


def test_compound_states_are_refused() -> None:
    with pytest.raises(FsmUsageError, match="state 'shopping' is compound"):
        import_python(f"{HERE}:Shop")
    with pytest.raises(FsmUsageError, match="state 'busy' is compound"):
        import_python(f"{HERE}:nested")
    with pytest.raises(FsmUsageError, match="neither a python-statemachine"):
        import_python(f"{HERE}:STATES")
    with pytest.raises(FsmUsageError, match="cannot import no_such_module"):
        import_python("no_such_module:X")


FSM = """import "py:tests.importers.test_pyclass:TrafficLightMachine"
machine Other {
    initial a
    a -> a
}
"""


def test_a_py_import_in_a_file_needs_allow_python(tmp_path: Path,
                                                  capsys: pytest.CaptureFixture[str]) -> None:
    spec = tmp_path / "light.fsm"
    spec.write_text(FSM)
    code = main(["check", str(spec)])
    err = capsys.readouterr().err
    assert code == 2
    assert f"{spec}:1:8: error: importing the Python class " in err
    assert "would run the code of its module: refused" in err
    assert "^^^" in err and "--allow-python" in err
    code = main(["info", "--allow-python", str(spec), "TrafficLightMachine"])
    assert code == 0 and "3 declared" in capsys.readouterr().out
    # The command line's own pkg.module:Class is the user's request: no flag needed.
    assert main(["check", f"{HERE}:TrafficLightMachine"]) == 1  # not receptive
    assert "update(red, {stop}) enables no transition" in capsys.readouterr().out


def test_a_refused_py_import_is_one_error_not_two(tmp_path: Path,
                                                  capsys: pytest.CaptureFixture[str]) -> None:
    """The system that composes the machine refused reports no "unknown machine": that
    would be a consequence of the refusal, not another mistake; other errors stay."""
    spec = tmp_path / "light.fsm"
    spec.write_text(FSM + "system S {\n    compose TrafficLightMachine, Missing\n}\n")
    assert main(["check", str(spec)]) == 2
    err = capsys.readouterr().err
    assert err.count(": error: ") == 2, err
    assert "would run the code of its module: refused" in err
    assert "unknown machine 'Missing' in system S" in err
    assert "'TrafficLightMachine'" not in err


def test_the_documented_light_refines_light_order(capsys: pytest.CaptureFixture[str],
                                                  monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.chdir(ROOT)
    assert main(["check", "--allow-python", "examples/statemachine_light.fsm"]) == 0
    out = capsys.readouterr()
    assert "CycledLight: check refines LightOrder ... holds" in out.out
    assert "CarLight: check refines LightOrder ... holds" in out.out
    assert "the free input 'car_waiting', so the model over-approximates" in out.err
