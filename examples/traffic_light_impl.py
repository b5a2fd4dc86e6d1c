"""A traffic-light controller written in plain Python, the way firmware would be.

``examples/test_traffic_light_impl.py`` checks it against the specification machine
``specs/traffic_light.fsm`` (Figure 1.5) with fsmcheck's hypothesis strategies.
"""

from __future__ import annotations

from collections.abc import Iterable


class TrafficLightController:
    """One call of :meth:`react` is one reaction: present inputs in, present outputs out."""

    def __init__(self) -> None:
        self.light = "red"

    def react(self, inputs: Iterable[str]) -> set[str]:
        present = set(inputs)
        if self.light == "red":
            if {"timeR", "isCar"} <= present:
                self.light = "green"
                return {"sigG"}
            return {"sigR"}
        if self.light == "green":
            if "timeG" in present:
                self.light = "yellow"
                return {"sigY"}
            return {"sigG"}
        if "timeY" in present:
            self.light = "red"
            return {"sigR"}
        return {"sigY"}


class HastyController(TrafficLightController):
    """A controller with a bug: it skips yellow when a car is still waiting."""

    def react(self, inputs: Iterable[str]) -> set[str]:
        present = set(inputs)
        if self.light == "green" and {"timeG", "isCar"} <= present:
            self.light = "red"
            return {"sigR"}
        return super().react(present)
