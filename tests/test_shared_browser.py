"""The browser modules a worker runs in a row share one Chromium (tests/e2e/conftest.py), and it is stopped
before a test outside tests/e2e runs: Playwright's sync API keeps an asyncio loop running while it is
started, and such a test's ``asyncio.run`` would fail beside it.

Run as its own pytest, on a directory laid out like tests/: an ``e2e/`` whose conftest is the real one.
"""
import subprocess
import sys
from pathlib import Path

import pytest

TESTS = Path(__file__).resolve().parent
BROWSER_MODULE = '''
import json, os

def test_opens_a_page(chromium, browser):
    page = browser.new_page()
    page.set_content("<button>Go</button>")
    assert page.get_by_role("button", name="Go").is_visible()
    from conftest import SHARED
    with open(os.environ["SEEN_FILE"], "a") as f:
        f.write(json.dumps({"module": __name__, "browser": id(chromium), "launches": SHARED.launches}) + "\\n")
'''
OUTSIDE_MODULE = '''
import asyncio

def test_asyncio_runs():
    async def answer():
        return 42
    assert asyncio.run(answer()) == 42
'''


def test_browser_modules_in_a_row_share_one_chromium_stopped_before_other_tests(tmp_path, monkeypatch):
    import json

    from browser import CHROMIUM

    if not Path(CHROMIUM).exists():
        pytest.skip("Chromium not installed")
    e2e = tmp_path / "e2e"
    e2e.mkdir()
    (e2e / "conftest.py").write_text((TESTS / "e2e" / "conftest.py").read_text())
    for name in ("test_first", "test_second", "test_after"):
        (e2e / f"{name}.py").write_text(BROWSER_MODULE)
    (tmp_path / "test_outside.py").write_text(OUTSIDE_MODULE)
    seen = tmp_path / "seen.jsonl"
    monkeypatch.setenv("SEEN_FILE", str(seen))
    monkeypatch.setenv("PYTHONPATH", str(TESTS))  # browser.py, as for the real tests
    order = ["e2e/test_first.py", "e2e/test_second.py", "test_outside.py", "e2e/test_after.py"]
    run = subprocess.run([sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider", *order],
                         cwd=tmp_path, capture_output=True, text=True, timeout=180)
    assert run.returncode == 0, run.stdout + run.stderr
    first, second, after = (json.loads(line) for line in seen.read_text().splitlines())
    assert first["browser"] == second["browser"] and first["launches"] == second["launches"] == 1
    assert after["launches"] == 2  # stopped for test_outside (whose asyncio.run passed), started again
