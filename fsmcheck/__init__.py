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

import importlib
import sys
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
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
    from .checks import CheckOutcome, run_check, run_checks
    from .errors import FsmError
    from .lang.loader import Spec, load_file, load_text
    from .model.machine import ABSENT, Machine, Transition
    from .model.trace import Step, Trace
    from .results import CheckResult, Witness

# The public names and the modules they live in, imported when first used (PEP 562):
# `import fsmcheck` (and `fsmcheck --version`) stays cheap, since the loader brings lark
# and the composition brings networkx.
_LAZY = {
    "check_deterministic": "analyses.determinacy", "check_receptive": "analyses.determinacy",
    "all_traces": "analyses.simulate", "behaviors": "analyses.simulate",
    "is_trace": "analyses.simulate", "possible_updates": "analyses.simulate",
    "random_trace": "analyses.simulate", "run": "analyses.simulate",
    "update": "analyses.simulate", "FsmError": "errors", "Spec": "lang.loader",
    "load_file": "lang.loader", "load_text": "lang.loader", "ABSENT": "model.machine",
    "Machine": "model.machine", "Transition": "model.machine", "Step": "model.trace",
    "Trace": "model.trace", "CheckResult": "results", "Witness": "results",
    "CheckOutcome": "checks", "run_check": "checks", "run_checks": "checks",
}


def __getattr__(name: str) -> Any:
    module = _LAZY.get(name)
    if module is None:
        raise AttributeError(f"module 'fsmcheck' has no attribute {name!r}")
    value = getattr(importlib.import_module(f"{__name__}.{module}"), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted([*globals(), *_LAZY])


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
