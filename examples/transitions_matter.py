"""The matter example of the transitions documentation, as fsmcheck reads it.

``fsmcheck check examples.transitions_matter:matter`` (docs/implementations.md).
"""

from __future__ import annotations

from transitions import Machine


class Matter:
    """The model: transitions adds the triggers (melt(), ...) and the state to it."""

    temperature = 20

    def is_hot(self) -> bool:
        return self.temperature > 100


states = ["solid", "liquid", "gas", "plasma"]
transitions = [
    {"trigger": "melt", "source": "solid", "dest": "liquid"},
    {"trigger": "evaporate", "source": "liquid", "dest": "gas", "conditions": "is_hot"},
    {"trigger": "sublimate", "source": "solid", "dest": "gas"},
    {"trigger": "ionize", "source": "gas", "dest": "plasma"},
]

matter = Machine(Matter(), states=states, transitions=transitions, initial="solid")

# The same machine, ignoring the triggers a state has no transition for.
lenient = Machine(Matter(), states=states, transitions=transitions, initial="solid",
                  ignore_invalid_triggers=True)
