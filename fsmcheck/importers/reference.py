"""The form of a reference to a Python state machine, ``pkg.module:ClassName``.

Kept apart from :mod:`.pyclass` so that telling a reference from a file's path (which
:func:`fsmcheck.lang.loader.load_file` does for every path) loads nothing else.
"""

from __future__ import annotations

import re
from pathlib import Path

REFERENCE = re.compile(r"[A-Za-z_]\w*(\.[A-Za-z_]\w*)*:[A-Za-z_]\w*\Z")


def is_reference(text: str) -> bool:
    """Whether ``text`` has the form ``pkg.module:Name`` (and is not a file)."""
    return bool(REFERENCE.match(text)) and not Path(text).exists()
