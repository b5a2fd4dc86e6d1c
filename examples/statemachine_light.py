"""Traffic lights written with python-statemachine, in the style of its documentation.

``fsmcheck check examples.statemachine_light:TrafficLightMachine`` reads a class as a
machine (its events are input signals, its states output signals);
``examples/statemachine_light.fsm`` checks it against the seed's light order
(``specs/light_order.fsm``, Figure 1.7). See docs/implementations.md.
"""

from __future__ import annotations

from statemachine import State, StateMachine


class TrafficLightMachine(StateMachine):
    "A traffic light machine"

    red = State(initial=True)
    green = State()
    yellow = State()

    cycle = red.to(green) | green.to(yellow) | yellow.to(red)

    def on_enter_green(self) -> None:
        print("Go!")


class CarAwareLight(StateMachine):
    "A light that turns green only when a car waits (Figure 1.5's guard, in code)"

    red = State(initial=True)
    green = State()
    yellow = State()

    cycle = (red.to(green, cond="car_waiting") | red.to.itself(unless="car_waiting")
             | green.to(yellow) | yellow.to(red))

    def __init__(self, sensor: object = None) -> None:
        self.sensor = sensor
        super().__init__()

    def car_waiting(self) -> bool:
        return bool(getattr(self.sensor, "present", False))
