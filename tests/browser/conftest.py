"""Fixtures for the real-browser tests: an in-process workbench on a free loopback port and
Debian's Chromium driven by Playwright."""

from __future__ import annotations

from collections.abc import Iterator

import pytest
from _helpers import CHROMIUM, CHROMIUM_ARGS, start_workbench


@pytest.fixture(scope="session")
def browser():
    if not CHROMIUM.exists():
        pytest.fail(f"{CHROMIUM} is missing: apt-get install -y chromium")
    from playwright.sync_api import sync_playwright

    with sync_playwright() as p:
        b = p.chromium.launch(executable_path=str(CHROMIUM), args=CHROMIUM_ARGS)
        yield b
        b.close()


@pytest.fixture(scope="module")
def workbench() -> Iterator:
    app = start_workbench()
    yield app
    app.stop()
