"""Benchmark: the explorer on "lights 2 K" systems (exactly (3K)^2 reachable states).

Measures, per size: writing the page (Python: exploring, embedding, laying out the
member diagrams), its size, and in headless Chromium the time from navigation to the page
being ready (``body[data-ready]``), then how long one reaction (click on react) and a jump
across a 2,000-step trace take. The issue asks for 10,000 reachable states to open in
under 2 seconds.

Run: ``python benchmarks/bench_explorer.py [K ...]`` (default: 17 34, i.e. 2,601 and
10,404 states). Needs Chromium (``apt-get install chromium``) and playwright.
"""

from __future__ import annotations

import sys
import tempfile
import time
from pathlib import Path

from bench_lights import lights_text

from fsmcheck.analyses.simulate import random_trace
from fsmcheck.compose.flatten import flatten
from fsmcheck.explorer import TraceInput, explorer_html
from fsmcheck.lang.loader import load_text

ARGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
        "--disable-background-networking", "--disable-component-update", "--disable-sync"]


def main(sizes: list[int]) -> None:
    from playwright.sync_api import sync_playwright

    folder = Path(tempfile.mkdtemp(prefix="bench-explorer-"))
    with sync_playwright() as p:
        browser = p.chromium.launch(executable_path="/usr/bin/chromium", args=ARGS)
        print(f"{'states':>8} {'python s':>9} {'MB':>6} {'open s':>7} {'react ms':>9} "
              f"{'jump ms':>8}")
        for k in sizes:
            system = load_text(lights_text(2, k)).systems["Lights"]
            flat = flatten(system)
            xs = [frozenset({"isCar1"} if i % 3 else {"isCar2"}) for i in range(2000)]
            trace = random_trace(flat, xs, seed=1)
            t0 = time.perf_counter()
            page = explorer_html(system, traces=[TraceInput("2,000 steps", trace.to_json())])
            python = time.perf_counter() - t0
            f = folder / f"lights-2-{k}.html"
            f.write_text(page, encoding="utf-8")
            tab = browser.new_page()
            tab.goto("about:blank")
            t1 = time.perf_counter()
            tab.goto(f.as_uri())
            tab.wait_for_selector("body[data-ready]", timeout=60_000)
            opened = time.perf_counter() - t1
            bound = tab.inner_text("#bound")
            tab.select_option("[data-trace-select]", "")
            t2 = time.perf_counter()
            tab.click('[data-action="react"]')
            tab.wait_for_function("fsmExplorer.length() === 1")
            react = (time.perf_counter() - t2) * 1000
            tab.select_option("[data-trace-select]", "0")
            tab.fill("[data-jump]", "1500")
            t3 = time.perf_counter()
            tab.click('[data-action="jump"]')
            tab.wait_for_selector('tr.cursor[data-step="1500"]', state="attached")
            jump = (time.perf_counter() - t3) * 1000
            count = (3 * k) ** 2
            print(f"{count:>8,} {python:>9.2f} {len(page) / 1e6:>6.2f} {opened:>7.2f} "
                  f"{react:>9.0f} {jump:>8.0f}   {bound}")
            tab.close()
        browser.close()


if __name__ == "__main__":
    main([int(a) for a in sys.argv[1:]] or [17, 34])
