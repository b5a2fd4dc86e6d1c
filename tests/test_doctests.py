"""The Examples sections of the foundation's docstrings run, and say what they show."""

from __future__ import annotations

import doctest
import importlib

import pytest

MODULES = [
    "fsmcheck",
    "fsmcheck.errors",
    "fsmcheck.model.expr",
    "fsmcheck.model.machine",
    "fsmcheck.model.trace",
    "fsmcheck.analyses.simulate",
    "fsmcheck.engine.component",
    "fsmcheck.analyses.configurations",
    "fsmcheck.analyses.determinacy",
    "fsmcheck.compile.z3guards",
    "fsmcheck.lang.parser",
    "fsmcheck.lang.loader",
    "fsmcheck.cli.inputs",
    "fsmcheck.cli.table",
    "fsmcheck.analyses.testgen",
    "fsmcheck.testing",
    "fsmcheck.model.hybrid",
    "fsmcheck.hybrid.timeset",
    "fsmcheck.symbolic.hybrid_bmc",
]


@pytest.mark.parametrize("name", MODULES)
def test_doctests(name: str) -> None:
    module = importlib.import_module(name)
    result = doctest.testmod(module, optionflags=doctest.ELLIPSIS)
    assert result.failed == 0
