# wits — make setup | run | test | bench
SHELL := /bin/bash
PYTHON ?= python3.11
VENV := .venv
PY := $(VENV)/bin/python
LOCK := backend/requirements.lock
STAMP := $(VENV)/.installed

NODE_STAMP := frontend/node_modules/.installed

# Python caches its compiled modules (and pytest its rewritten tests) in __pycache__/ (git-ignored): a
# shell with PYTHONDONTWRITEBYTECODE set would compile every module again in each of the suite's
# server, CLI and worker processes (pytest's collection: 13 s instead of 8 s per worker).
unexport PYTHONDONTWRITEBYTECODE

.PHONY: setup run test fuzz bench lock clean schemas frontend

setup: $(STAMP) $(NODE_STAMP)

$(NODE_STAMP): frontend/package.json frontend/package-lock.json
	cd frontend && npm ci --no-audit --no-fund --loglevel=error
	@touch $(NODE_STAMP)

# Re-install only when the lock file or the package metadata changed; keeps `make setup` idempotent and fast.
$(STAMP): $(LOCK) backend/pyproject.toml
	@test -x $(PY) || { command -v $(PYTHON) >/dev/null || PYTHON=python3; $(PYTHON) -m venv $(VENV) || python3 -m venv $(VENV); }
	$(PY) -m pip install --disable-pip-version-check -q -r $(LOCK)
	$(PY) -m pip install --disable-pip-version-check -q --no-deps --no-build-isolation -e backend
	@# The solvers compiled once into numba's cache (a minute on a fresh clone), so that the first `make run`
	@# is ready in seconds; a server compiles what is missing itself, reporting "starting" meanwhile.
	$(PY) -c "from wits.warmup import warm_up; warm_up()"
	@touch $(STAMP)

FRONTEND_BUILD := frontend/dist/index.html
FRONTEND_SOURCES := $(shell find frontend/src -type f 2>/dev/null) frontend/index.html frontend/vite.config.ts \
	frontend/tsconfig.json frontend/package-lock.json

$(FRONTEND_BUILD): $(NODE_STAMP) $(FRONTEND_SOURCES)
	cd frontend && npm run --silent build

# Serves the app and its API at http://127.0.0.1:8000 (WITS_HOST / WITS_PORT); data in ./data (WITS_DATA_DIR).
run: setup $(FRONTEND_BUILD)
	$(VENV)/bin/wits serve

# Regenerate shared-schemas/ and the TypeScript types from the pydantic models.
schemas: setup
	$(PY) scripts/gen_schemas.py

test: setup $(FRONTEND_BUILD)
	$(VENV)/bin/lint-imports --no-cache  # the import layers of .importlinter
	@# Three independent checks side by side (each a few seconds, mostly waiting on one core): the committed
	@# schemas are current, the Vitest suite, and the solvers compiled once into numba's cache (so that no
	@# server under test waits for the compiler). Each one's failure fails the target.
	$(PY) scripts/gen_schemas.py --check & schemas=$$!; \
	$(PY) -c "from wits.warmup import warm_up; warm_up()" & warm=$$!; \
	(cd frontend && npm run --silent test) && wait $$schemas && wait $$warm
	$(PY) -m pytest -q -n 2 --dist loadfile --no-loadscope-reorder --doctest-modules --ignore=backend/wits/storage/migrations tests backend/wits

# The API fuzzing of `make test` at depth: many examples per operation, a fresh random seed each run.
FUZZ_EXAMPLES ?= 200
fuzz: setup
	WITS_FUZZ_EXAMPLES=$(FUZZ_EXAMPLES) WITS_FUZZ_RANDOM=1 $(PY) -m pytest -q tests/test_fuzz.py

bench: setup $(FRONTEND_BUILD)
	$(PY) benchmarks/bench_core.py
	$(PY) benchmarks/bench_accuracy.py
	$(PY) benchmarks/bench_terrain.py
	$(PY) benchmarks/bench_service.py
	$(PY) benchmarks/bench_ops.py
	$(PY) benchmarks/bench_load.py
	@# The same 50 users at 0-4 s think time (the targets: every p99 < 250 ms; at 0-1 s above, < 1 s).
	WITS_LOAD_THINK_S=2.0 $(PY) benchmarks/bench_load.py
	@# The same load with the whole-plan rule of older clients: the baseline of its conflicts per edit.
	WITS_LOAD_BASIS=revision $(PY) benchmarks/bench_load.py
	$(PY) benchmarks/bench_detect.py
	$(PY) benchmarks/bench_route.py
	$(PY) benchmarks/bench_telemetry.py
	$(PY) benchmarks/bench_physics.py
	$(PY) benchmarks/bench_loop.py
	$(PY) benchmarks/bench_web.py
	$(PY) benchmarks/bench_web_fresh.py
	$(PY) benchmarks/bench_mission.py
	$(PY) benchmarks/bench_mission_web.py

# Regenerate the lock file from the ranges in backend/pyproject.toml.
lock:
	rm -rf /tmp/wits-lock-venv && python3 -m venv /tmp/wits-lock-venv
	/tmp/wits-lock-venv/bin/pip install -q "./backend[test]" "setuptools>=69,<81"
	/tmp/wits-lock-venv/bin/pip freeze --all --exclude wits --exclude pip > $(LOCK)

frontend: $(FRONTEND_BUILD)

clean:
	rm -rf $(VENV) frontend/node_modules frontend/dist
