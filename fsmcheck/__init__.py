"""fsmcheck: a model checker and trace explorer for finite-state machines.

The public API, thin on purpose (the internals live in sub-packages):

>>> import fsmcheck
>>> spec = fsmcheck.load_text('''machine Blink {
...   output on
...   initial off
...   off -> lit / on
...   lit -> off
... }''')
>>> m = spec.machine("Blink")
>>> fsmcheck.run(m, [frozenset(), frozenset()]).seed_notation()
'(absent, off, {on}), (absent, lit, absent)'
>>> fsmcheck.check_deterministic(m).holds
True
"""

__version__ = "0.1.0"

import sys
from typing import TYPE_CHECKING

from .analyses.determinacy import check_deterministic, check_receptive
from .analyses.simulate import (
    all_traces,
    behaviors,
    is_trace,
    possible_updates,
    random_trace,
    run,
    update,
)
from .errors import FsmError
from .lang.loader import Spec, load_file, load_text
from .model.machine import ABSENT, Machine, Transition
from .model.trace import Step, Trace
from .results import CheckResult, Witness

if TYPE_CHECKING:
    from .checks import CheckOutcome, run_check, run_checks

_CHECKS = ("CheckOutcome", "run_check", "run_checks")


def __getattr__(name: str) -> object:
    """``run_checks``, ``run_check`` and ``CheckOutcome`` load the analyses of every kind
    of check line only when asked for (``import fsmcheck`` stays quick)."""
    if name in _CHECKS:
        from . import checks

        return getattr(checks, name)
    raise AttributeError(f"module 'fsmcheck' has no attribute {name!r}")


def load_ipython_extension(shell: object) -> None:
    """``%load_ext fsmcheck``: machines show as their state diagrams."""
    from .render.notebook import register

    register(shell)


def _in_ipython() -> object | None:
    """The running IPython shell, if this import happens inside one (never imports it)."""
    ipython = sys.modules.get("IPython")
    return ipython.get_ipython() if ipython is not None else None


if (_shell := _in_ipython()) is not None:
    load_ipython_extension(_shell)

__all__ = [
    "ABSENT",
    "CheckOutcome",
    "CheckResult",
    "FsmError",
    "Machine",
    "Spec",
    "Step",
    "Trace",
    "Transition",
    "Witness",
    "__version__",
    "all_traces",
    "behaviors",
    "check_deterministic",
    "check_receptive",
    "is_trace",
    "load_file",
    "load_text",
    "possible_updates",
    "random_trace",
    "run",
    "run_check",
    "run_checks",
    "update",
]
