"""Fixtures the browser tests share."""

from pathlib import Path

import pytest
from playwright.sync_api import expect, sync_playwright

from browser import launch

# Playwright's expect() waits 5 s by default: on this 2-core machine shared by several engineers' runs
# (load 10-19) opening a plan on a 16 M-cell terrain took longer (ui.open_plan failed so, 24 December).
# Every expectation still waits for its condition; only the bound is wider.
expect.set_options(timeout=20_000)


E2E = Path(__file__).resolve().parent


class SharedChromium:
    """The Debian Chromium, headless, shared by the browser modules a worker runs one after another: a
    launch and the first page of a fresh browser cost about 3 s of CPU (docs/testing.md, "One Chromium per
    row"), and a worker runs many browser modules in a row. Not one per session: Playwright's sync API keeps an
    asyncio loop running in this thread while it is started, and the worker's later tests that call
    ``asyncio.run`` (doctests, tests/test_request_gate.py) would fail; so it is stopped before any test
    outside tests/e2e runs (``pytest_runtest_teardown`` below), and started again by the next browser
    module."""

    def __init__(self):
        self._playwright = None
        self._browser = None
        self.launches = 0

    def get(self):
        if self._browser is None or not self._browser.is_connected():  # none yet, or it crashed
            self.stop()
            self._playwright = sync_playwright().start()
            self._browser = launch(self._playwright)
            self.launches += 1
        return self._browser

    def stop(self) -> None:
        browser, playwright, self._browser, self._playwright = self._browser, self._playwright, None, None
        try:
            if browser is not None and browser.is_connected():
                browser.close()
        finally:
            if playwright is not None:
                playwright.stop()


SHARED = SharedChromium()


def in_e2e(item) -> bool:
    return item is not None and Path(item.path).resolve().is_relative_to(E2E)


@pytest.hookimpl(wrapper=True)
def pytest_runtest_teardown(item, nextitem):
    """After the last browser test of a row (its fixtures torn down): stop the shared Chromium."""
    try:
        return (yield)
    finally:
        if not in_e2e(nextitem):
            SHARED.stop()


@pytest.fixture(scope="module")
def chromium():
    """The worker's shared Chromium (:class:`SharedChromium`), started if this module is the first of a row."""
    return SHARED.get()


@pytest.fixture
def browser(chromium):
    """The shared Chromium, left as the test found it: every page and context the test opened is closed
    after it (each ``new_page`` has a context of its own, so tests share no cookies or storage)."""
    before = set(chromium.contexts)
    yield chromium
    for context in chromium.contexts:
        if context not in before:
            context.close()
