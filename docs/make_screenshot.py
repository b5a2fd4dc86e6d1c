"""Take the README's screenshot of the explorer on the Exercise 5 system.

    python docs/make_screenshot.py            # writes docs/figures/explorer.png

It writes the explorer page of ``specs/intersection.fsm`` (system ``Intersection``),
opens it in headless Chromium (Debian's ``chromium``, driven by playwright), clicks
through one cycle of operation (nine reactions), goes back to step 5, watches two
guards, turns on "only changed", and saves the whole page as a PNG. Pixels depend on the
browser's version and fonts, so the PNG is not compared by a test; the clicks are the
same ones the end-to-end tests make.
"""

from __future__ import annotations

import argparse
import shutil
import sys
import tempfile
from pathlib import Path

from fsmcheck.explorer import explorer_html
from fsmcheck.lang.loader import load_file

ROOT = Path(__file__).resolve().parent.parent
OUT = ROOT / "docs" / "figures" / "explorer.png"
ARGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
        "--disable-background-networking", "--disable-component-update", "--disable-sync"]


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("-o", "--output", type=Path, default=OUT)
    args = parser.parse_args()
    exe = shutil.which("chromium") or shutil.which("chromium-browser")
    if exe is None:
        print("make_screenshot: no chromium (Debian: apt-get install chromium)",
              file=sys.stderr)
        return 2
    from playwright.sync_api import sync_playwright

    system = load_file(ROOT / "specs" / "intersection.fsm").systems["Intersection"]
    page_file = Path(tempfile.mkdtemp(prefix="explorer-")) / "intersection.html"
    page_file.write_text(explorer_html(system, source="specs/intersection.fsm"),
                         encoding="utf-8")
    with sync_playwright() as p:
        browser = p.chromium.launch(executable_path=exe, args=ARGS)
        page = browser.new_page(viewport={"width": 1500, "height": 900})
        errors: list[str] = []
        page.on("pageerror", lambda e: errors.append(str(e)))
        page.goto(page_file.as_uri())
        page.wait_for_selector("body[data-ready]")
        for _ in range(9):
            page.click('[data-action="react"]')
        page.fill("[data-jump]", "5")
        page.click('[data-action="jump"]')
        for guard in ("sigG && pedG", "PedestrianLight.pedGreen || count >= 6"):
            page.fill("[data-watch-input]", guard)
            page.click('[data-action="watch"]')
        page.check("#only-changed")
        page.screenshot(path=str(args.output), full_page=True)
        browser.close()
    if errors:
        print(f"make_screenshot: the page reported {errors}", file=sys.stderr)
        return 1
    print(f"wrote {args.output}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
