"""Traffic-light controllers to learn with ``fsmcheck learn`` (docs/implementations.md).

``Light`` implements the seed's traffic light (``specs/traffic_light.fsm``, Figure 1.5);
``TiredLight`` has a seeded bug: after its fifth full cycle (red, green, yellow, red) it
skips yellow and goes from green straight to red. Both are Python factories
(``examples.light_impls:Light``); run as a program, this file is a command target that
reads one input symbol per line and writes one output symbol per line (a line
``reset`` starts again from red)::

    fsmcheck learn --command 'python examples/light_impls.py --tired' --reset reset ...
"""

from __future__ import annotations

import sys
from collections.abc import Iterable


class Light:
    """One call of :meth:`react` is one reaction: present inputs in, present outputs out."""

    def __init__(self) -> None:
        self.light = "red"
        self.cycles = 0

    def react(self, inputs: Iterable[str]) -> set[str]:
        present = set(inputs)
        if self.light == "red":
            if {"timeR", "isCar"} <= present:
                self.light = "green"
                return {"sigG"}
            return {"sigR"}
        if self.light == "green":
            if "timeG" in present:
                self.light = self.after_green()
                return {"sigY"} if self.light == "yellow" else {"sigR"}
            return {"sigG"}
        if "timeY" in present:
            self.light = "red"
            self.cycles += 1
            return {"sigR"}
        return {"sigY"}

    def after_green(self) -> str:
        return "yellow"


class TiredLight(Light):
    """The seeded bug: from the sixth cycle on, green is followed by red, not yellow."""

    def after_green(self) -> str:
        if self.cycles >= 5:
            self.cycles += 1
            return "red"
        return "yellow"


def main(argv: list[str]) -> None:
    make = TiredLight if "--tired" in argv else Light
    light = make()
    for line in sys.stdin:
        if line.strip() == "reset":
            light = make()
            continue
        names = [n for n in line.split() if n != "absent"]
        print(" ".join(sorted(light.react(names))) or "absent", flush=True)


if __name__ == "__main__":
    main(sys.argv[1:])
