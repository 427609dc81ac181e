"""`make test`'s pytest-xdist options keep every module on one worker (docs/testing.md).

A module's fixtures (its servers, its terrains) are set up once per worker that runs any of its tests:
a module split over both workers starts its servers twice. pytest-xdist 3.8's ``loadgroup`` split
every module under pytest 9 (it rewrote ``item._nodeid``, which pytest 9 no longer reads).
"""
import re
import subprocess
import sys
from collections import defaultdict
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
MODULE = '''
import os
import pytest

@pytest.mark.parametrize("i", range(12))
def test_records_its_worker(i):
    with open(os.environ["WORKERS_FILE"], "a") as f:
        f.write(f"{__name__} {os.environ['PYTEST_XDIST_WORKER']}\\n")
'''


def make_test_options() -> list[str]:
    """The scheduling options of the pytest line of the Makefile's test target."""
    line = next(line for line in (ROOT / "Makefile").read_text().splitlines() if "-m pytest" in line and "-n " in line)
    found = re.search(r"(-n \d+ --dist \S+(?: --no-loadscope-reorder)?)", line)
    assert found, line
    return found.group(1).split()


def test_each_module_runs_on_one_worker(tmp_path, monkeypatch):
    for name in ("test_first", "test_second", "test_third"):
        (tmp_path / f"{name}.py").write_text(MODULE)
    workers_file = tmp_path / "workers.txt"
    monkeypatch.setenv("WORKERS_FILE", str(workers_file))
    run = subprocess.run([sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider", *make_test_options(), "."],
                         cwd=tmp_path, capture_output=True, text=True, timeout=120)
    assert run.returncode == 0, run.stdout + run.stderr
    workers = defaultdict(set)
    for line in workers_file.read_text().splitlines():
        module, worker = line.split()
        workers[module].add(worker)
    assert len(workers) == 3 and sum(1 for _ in workers_file.open()) == 36
    assert all(len(w) == 1 for w in workers.values()), dict(workers)
