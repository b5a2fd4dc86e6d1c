"""Headless Chromium for the explorer's end-to-end tests (Debian's chromium, driven by
playwright; playwright's own browser download is never used)."""

from __future__ import annotations

import shutil
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import pytest

# The flags a closed network needs: without the background-networking ones Chromium keeps
# trying to reach Google's hosts.
CHROMIUM_ARGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic",
                 "--no-first-run", "--disable-background-networking",
                 "--disable-component-update", "--disable-sync"]


def chromium_path() -> str | None:
    for name in ("chromium", "chromium-browser", "google-chrome"):
        found = shutil.which(name)
        if found:
            return found
    return None


@dataclass
class Page:
    """A page with everything it logged: console messages and uncaught errors."""

    page: Any
    messages: list[tuple[str, str]] = field(default_factory=list)
    dialogs: list[str] = field(default_factory=list)

    def open(self, path: Path) -> None:
        self.page.goto(path.resolve().as_uri())
        self.page.wait_for_selector("body[data-ready]")

    def problems(self) -> list[tuple[str, str]]:
        return [m for m in self.messages if m[0] in ("error", "pageerror", "warning")]

    def click(self, selector: str) -> None:
        self.page.click(selector)

    def text(self, selector: str) -> str:
        text: str = self.page.inner_text(selector)
        return text


def launch() -> Iterator[Any]:
    """One browser (a module fixture uses it), or a skip that says why there is none."""
    try:
        from playwright.sync_api import sync_playwright
    except ImportError:
        pytest.skip("playwright is not installed (pip install -e '.[test]'): the explorer's "
                    "browser tests need it")
    exe = chromium_path()
    if exe is None:
        pytest.skip("no Chromium on this machine (Debian: apt-get install chromium "
                    "chromium-driver; .ci/run installs it): the explorer's browser tests "
                    "need one")
    with sync_playwright() as p:
        browser = p.chromium.launch(executable_path=exe, args=CHROMIUM_ARGS)
        try:
            yield browser
        finally:
            browser.close()


@contextmanager
def new_page(browser: Any) -> Iterator[Page]:
    context = browser.new_context(viewport={"width": 1400, "height": 1000},
                                  accept_downloads=True)
    raw = context.new_page()
    page = Page(raw)
    raw.on("console", lambda m: page.messages.append((m.type, m.text)))
    raw.on("pageerror", lambda e: page.messages.append(("pageerror", str(e))))

    def dialog(d: Any) -> None:
        page.dialogs.append(d.message)
        d.dismiss()

    raw.on("dialog", dialog)
    try:
        yield page
    finally:
        context.close()
