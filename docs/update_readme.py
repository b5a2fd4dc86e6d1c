"""Re-run every console session of README.md and write its real output in.

``tests/test_readme.py`` checks that the README is current; run this after a change in
output, then read the diff.
"""

from __future__ import annotations

import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from tests.readme_tour import refreshed  # noqa: E402


def main() -> None:
    readme = ROOT / "README.md"
    readme.write_text(refreshed(readme.read_text("utf-8")), "utf-8")


if __name__ == "__main__":
    main()
