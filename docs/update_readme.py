"""Re-run every console session of README.md and of the docs/*.md pages, and write
their real output in.

``tests/test_docs.py`` checks that they are current; run this after a change in output,
then read the diff. ``python docs/update_readme.py docs/systems.md`` refreshes one page.
"""

from __future__ import annotations

import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from tests.readme_tour import refreshed  # noqa: E402


def main(argv: list[str]) -> None:
    pages = ([Path(a).resolve() for a in argv] if argv
             else [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))])
    for page in pages:
        text = page.read_text("utf-8")
        new = refreshed(text)
        if new != text:
            page.write_text(new, "utf-8")
            print(f"updated {page.relative_to(ROOT)}")


if __name__ == "__main__":
    main(sys.argv[1:])
