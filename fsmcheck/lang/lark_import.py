"""lark, imported without the optional ``regex`` module.

lark imports ``regex`` when it is installed, only to offer ``Lark(regex=True)``, which
fsmcheck does not use; loading it costs 13 ms of a small check's start-up. While lark
loads, ``regex`` is hidden (an entry of None in :data:`sys.modules` makes its import
fail, and lark falls back on ``re``); afterwards the entry is removed, so a later
``import regex`` by anyone works as usual. When ``regex`` is already loaded nothing is
hidden.
"""

from __future__ import annotations

import sys

_hide = "regex" not in sys.modules
if _hide:
    sys.modules["regex"] = None  # type: ignore[assignment]
try:
    from lark import Lark, Token, Tree
    from lark.exceptions import (
        UnexpectedCharacters,
        UnexpectedEOF,
        UnexpectedInput,
        UnexpectedToken,
    )
finally:
    if _hide:
        del sys.modules["regex"]

__all__ = ["Lark", "Token", "Tree", "UnexpectedCharacters", "UnexpectedEOF",
           "UnexpectedInput", "UnexpectedToken"]
