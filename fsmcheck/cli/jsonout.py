"""JSON that people can read too: small objects and lists of scalars on one line."""

from __future__ import annotations

import json
from typing import Any, TextIO

_WIDTH = 100


def dumps(value: Any, indent: int = 0) -> str:
    """``value`` as JSON, nested structures indented, short ones kept on one line.

    >>> print(dumps({"steps": [{"state": "red", "input": ["timeR"]}], "final": "red"}))
    {
      "steps": [
        {"state": "red", "input": ["timeR"]}
      ],
      "final": "red"
    }
    """
    flat = json.dumps(value, ensure_ascii=False)
    if len(flat) + indent <= _WIDTH and not _has_nested_containers(value):
        return flat
    pad = " " * (indent + 2)
    if isinstance(value, dict):
        if not value:
            return "{}"
        items = [f"{pad}{json.dumps(k, ensure_ascii=False)}: {dumps(v, indent + 2)}"
                 for k, v in value.items()]
        return "{\n" + ",\n".join(items) + "\n" + " " * indent + "}"
    if isinstance(value, list):
        if not value:
            return "[]"
        items = [pad + dumps(v, indent + 2) for v in value]
        return "[\n" + ",\n".join(items) + "\n" + " " * indent + "]"
    return flat


def _has_nested_containers(value: Any) -> bool:
    """True for a list of objects or an object holding a list of objects: such values
    read better one element per line, however short."""
    if isinstance(value, list):
        return any(isinstance(v, dict) for v in value)
    if isinstance(value, dict):
        return any(_has_nested_containers(v) or
                   (isinstance(v, dict) and any(isinstance(w, (dict, list)) and w
                                                for w in v.values()))
                   for v in value.values())
    return False


def dump(value: Any, out: TextIO) -> None:
    out.write(dumps(value) + "\n")
