"""Fixtures the browser tests share."""

import pytest
from playwright.sync_api import sync_playwright

from browser import launch


@pytest.fixture
def browser():
    """The Debian Chromium, headless, closed after the test."""
    with sync_playwright() as p:
        b = launch(p)
        yield b
        b.close()
