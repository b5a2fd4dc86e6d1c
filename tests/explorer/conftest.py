from __future__ import annotations

from collections.abc import Iterator
from typing import Any

import pytest

from .browser import Page, launch, new_page


@pytest.fixture(scope="module")
def browser() -> Iterator[Any]:
    yield from launch()


@pytest.fixture
def page(browser: Any) -> Iterator[Page]:
    """A fresh page; the test fails if the page logged an error or a warning."""
    with new_page(browser) as p:
        yield p
        assert p.problems() == [], p.problems()
        assert p.dialogs == [], p.dialogs
