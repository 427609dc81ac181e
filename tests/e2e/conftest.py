"""Fixtures the browser tests share."""

import pytest
from playwright.sync_api import expect, sync_playwright

from browser import launch

# Playwright's expect() waits 5 s by default: on this 2-core machine shared by several engineers' runs
# (load 10-19) opening a plan on a 16 M-cell terrain took longer (ui.open_plan failed so, 24 December).
# Every expectation still waits for its condition; only the bound is wider.
expect.set_options(timeout=20_000)


@pytest.fixture(scope="module")
def chromium():
    """The Debian Chromium, headless: one per test module (a launch costs about a second). Not one per
    session: Playwright's sync API keeps an asyncio loop running in this thread while it is started, and
    the worker's later tests that call ``asyncio.run`` (doctests, tests/test_request_gate.py) would fail."""
    with sync_playwright() as p:
        b = launch(p)
        yield b
        b.close()


@pytest.fixture
def browser(chromium):
    """The session's Chromium, left as the test found it: every page and context the test opened is closed
    after it (each ``new_page`` has a context of its own, so tests share no cookies or storage)."""
    before = set(chromium.contexts)
    yield chromium
    for context in chromium.contexts:
        if context not in before:
            context.close()
