"""Plain-text tables that line up in a terminal and in a README."""

from __future__ import annotations

import itertools
from collections.abc import Sequence


def format_table(header: Sequence[str], rows: Sequence[Sequence[str]], indent: str = "") -> str:
    """Columns padded to their widest cell; the last column is not padded.

    >>> print(format_table(["a", "bb"], [["1", "2"], ["333", "4"]]))
    a    bb
    1    2
    333  4
    """
    widths = [len(h) for h in header]
    for row in rows:
        for i, cell in enumerate(row):
            widths[i] = max(widths[i], len(cell))
    lines = []
    for row in [list(header), *[list(r) for r in rows]]:
        cells = [c.ljust(widths[i]) if i < len(row) - 1 else c for i, c in enumerate(row)]
        lines.append((indent + "  ".join(cells)).rstrip())
    return "\n".join(lines)


SAME = "·"  # an unchanged cell, in the "only changes" display


def only_changes(rows: Sequence[Sequence[str]], state: int, variables: int | None
                 ) -> list[list[str]]:
    """Trace rows with what did not change since the row above written ``·``: the state
    column (a system's ``(a, b)`` member by member) and, in the variables column, only
    the variables whose value changed. The first row is kept whole.

    >>> only_changes([["0", "(a, x)", "n=0, m=1"], ["1", "(a, y)", "n=0, m=2"],
    ...               ["2", "(a, y)", "n=0, m=2"]], 1, 2)
    [['0', '(a, x)', 'n=0, m=1'], ['1', '(·, y)', 'm=2'], ['2', '·', '·']]
    """
    out = [list(rows[0])] if rows else []
    for before, row in itertools.pairwise(rows):
        new = list(row)
        new[state] = _changed_state(before[state], row[state])
        if variables is not None:
            old = set(before[variables].split(", "))
            changed = [v for v in row[variables].split(", ") if v not in old]
            new[variables] = ", ".join(changed) or SAME
        out.append(new)
    return out


def _changed_state(before: str, now: str) -> str:
    if before == now:
        return SAME
    if before.startswith("(") and now.startswith("(") and before.endswith(")") \
            and now.endswith(")"):
        old, new = before[1:-1].split(", "), now[1:-1].split(", ")
        if len(old) == len(new):
            return "(" + ", ".join(SAME if a == b else b for a, b in zip(old, new,
                                                                       strict=True)) + ")"
    return now
