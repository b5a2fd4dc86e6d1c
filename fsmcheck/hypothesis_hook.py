"""hypothesis's entry point for fsmcheck: ``st.from_type(Machine)`` draws from
:func:`fsmcheck.strategies.machines`.

hypothesis runs the hook while it is itself being imported, and that import may come
from the first lines of :mod:`fsmcheck.strategies` (which imports hypothesis). So the
hook must not import the strategies: it registers a function that does, when a test
first asks for a :class:`~fsmcheck.model.machine.Machine`.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from hypothesis.strategies import SearchStrategy

    from .model.machine import Machine


def _hypothesis_setup_hook() -> None:
    """Run by hypothesis at start-up (entry point ``hypothesis`` in pyproject.toml)."""
    from hypothesis import strategies as st

    from .model.machine import Machine

    st.register_type_strategy(Machine, _machines)


def _machines(_: type[Machine]) -> SearchStrategy[Machine]:
    from .strategies import machines

    return machines()
