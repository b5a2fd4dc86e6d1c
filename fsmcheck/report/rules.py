"""Stable rule ids for CI tools: one per kind of check line, and one per kind of error.

>>> from fsmcheck.errors import FsmSyntaxError, Diagnostic
>>> error_rule(FsmSyntaxError(Diagnostic("x")))
'fsmcheck/syntax-error'
"""

from __future__ import annotations

from ..errors import FsmError, FsmSemanticError, FsmSyntaxError, FsmUsageError
from ..lang.lower import CheckSpec

_DESCRIPTIONS = {
    "deterministic": "at most one transition is enabled for every state and input symbol, "
                     "and there is one initial state",
    "receptive": "at least one transition is enabled for every state and input symbol",
    "never": "no reachable reaction satisfies the guard",
    "always": "every reachable reaction satisfies the guard",
    "reachable": "some run reaches the state",
    "refines": "every behavior of the machine is a behavior of the other",
    "simulates": "the machine simulates the other",
    "equivalent": "the machines are bisimilar",
    "ltl": "the LTL formula holds on every trace",
    "ctl": "the CTL formula holds in the initial states",
}

ERROR_RULES = {
    "fsmcheck/syntax-error": "the file does not follow the grammar of its language",
    "fsmcheck/semantic-error": "the file parses but names something unknown or duplicated",
    "fsmcheck/usage-error": "the file cannot be read or used as given",
    "fsmcheck/not-implemented": "this version of fsmcheck cannot decide the check",
    "fsmcheck/error": "an error in the input",
}


def check_rule(check: CheckSpec) -> str:
    """``fsmcheck/deterministic`` or, for ``check not deterministic``,
    ``fsmcheck/not-deterministic``."""
    return f"fsmcheck/{'not-' if check.negated else ''}{check.kind}"


def rule_description(rule: str) -> str:
    """One sentence on what the rule expects."""
    if rule in ERROR_RULES:
        return ERROR_RULES[rule]
    kind = rule.removeprefix("fsmcheck/")
    if kind.startswith("not-"):
        base = _DESCRIPTIONS.get(kind[4:], kind[4:])
        return f"expected NOT to hold: {base}"
    return _DESCRIPTIONS.get(kind, f"check {kind}")


def error_rule(err: FsmError) -> str:
    from ..checks import NotImplementedCheck

    if isinstance(err, NotImplementedCheck):
        return "fsmcheck/not-implemented"
    if isinstance(err, FsmSyntaxError):
        return "fsmcheck/syntax-error"
    if isinstance(err, FsmSemanticError):
        return "fsmcheck/semantic-error"
    if isinstance(err, FsmUsageError):
        return "fsmcheck/usage-error"
    return "fsmcheck/error"
