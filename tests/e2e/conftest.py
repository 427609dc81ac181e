"""Fixtures the browser tests share."""
import sys
from pathlib import Path

import pytest
from playwright.sync_api import sync_playwright

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
from browser import launch  # noqa: E402


@pytest.fixture
def browser():
    """The Debian Chromium, headless, closed after the test."""
    with sync_playwright() as p:
        b = launch(p)
        yield b
        b.close()
