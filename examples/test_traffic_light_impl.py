"""Conformance of a Python traffic-light controller to the specification machines.

Run with ``python -m pytest examples/``. Hypothesis drives the controller with input
sequences the specification can react to, follows the states the specification could
be in, and fails at the first output the specification cannot produce; a failure
shrinks to a minimal input sequence.
"""

from __future__ import annotations

from pathlib import Path

import pytest
from hypothesis import Phase, settings
from hypothesis.stateful import run_state_machine_as_test
from traffic_light_impl import HastyController, TrafficLightController

from fsmcheck import load_file
from fsmcheck.strategies import ConformanceFailure, conformance_machine

SPECS = Path(__file__).resolve().parent.parent / "specs"
TRAFFIC_LIGHT = load_file(SPECS / "traffic_light.fsm").machine("TrafficLight")
LIGHT_ORDER = load_file(SPECS / "light_order.fsm").machine("LightOrder")

# The "explain" phase (which steps matter) replays a failure hundreds of times: skipped.
FAST = settings(max_examples=60, stateful_step_count=15, deadline=None,
                phases=[Phase.explicit, Phase.reuse, Phase.generate, Phase.shrink])

# The controller behaves exactly as the deterministic specification (Figure 1.5)...
TestControllerIsTrafficLight = conformance_machine(TRAFFIC_LIGHT,
                                                   TrafficLightController).TestCase
TestControllerIsTrafficLight.settings = FAST

# ...and so within the light order that the non-deterministic LightOrder allows (1.7).
TestControllerKeepsLightOrder = conformance_machine(LIGHT_ORDER,
                                                    TrafficLightController).TestCase
TestControllerKeepsLightOrder.settings = FAST


def test_a_buggy_controller_is_caught_with_a_minimal_input_sequence() -> None:
    conform = conformance_machine(TRAFFIC_LIGHT, HastyController)
    with pytest.raises(ConformanceFailure) as exc:
        run_state_machine_as_test(conform, settings=settings(FAST, max_examples=100,
                                                             database=None))
    message = str(exc.value)
    # The shortest failing behavior has two reactions: a car makes the light green, then
    # timeG with the car still there skips yellow.
    steps = message.split("behavior so far (step, input, output):\n")[1].splitlines()
    assert len(steps) == 2, message
    assert steps == ["  0  {timeR, isCar}  {sigG}", "  1  {timeG, isCar}  {sigR}"], message
    assert "from green the specification outputs {sigY}" in message
