"""Names made safe for a target language: keywords and clashes get a ``_`` suffix.

>>> NameMap({"if", "do"}).get("if"), NameMap({"if"}).get("red")
('if_', 'red')
"""

from __future__ import annotations

import re
from collections.abc import Iterable


class NameMap:
    """A stable, injective renaming of model names into one target namespace."""

    def __init__(self, reserved: Iterable[str], pattern: str = r"[A-Za-z_][A-Za-z0-9_]*\Z",
                 case_insensitive: bool = False):
        self._reserved = {r.lower() if case_insensitive else r for r in reserved}
        self._pattern = re.compile(pattern)
        self._fold = case_insensitive
        self._map: dict[tuple[str, str], str] = {}
        self._used: set[str] = set()

    def _key(self, name: str) -> str:
        return name.lower() if self._fold else name

    def get(self, name: str, kind: str = "") -> str:
        """The target name for model name ``name`` of ``kind`` (same inputs, same output)."""
        k = (kind, name)
        if k in self._map:
            return self._map[k]
        base = re.sub(r"[^A-Za-z0-9_]", "_", name)
        if not self._pattern.match(base):
            base = "n_" + base
        cand = base
        while self._key(cand) in self._reserved or self._key(cand) in self._used:
            cand += "_"
        self._used.add(self._key(cand))
        self._map[k] = cand
        return cand
