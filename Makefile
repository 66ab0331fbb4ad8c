# beamparticle: set-up, demo, tests.  Every target sets itself up on a fresh machine.
VENV    ?= .venv
PYTHON  ?= python3
BIN      = $(VENV)/bin
STAMP    = $(VENV)/.installed
DEMO_OUT ?= runs/demo
# The exact versions CI and `make` install (pip -c); `make lock` rewrites it.
LOCK     = requirements/lock.txt

.PHONY: setup demo test test-all lint format bench clean system lock

setup: $(STAMP)

# libsuitesparse-dev provides CHOLMOD for scikit-sparse (the fast backend).
system:
	@if ! dpkg -s libsuitesparse-dev >/dev/null 2>&1; then \
	  echo "installing libsuitesparse-dev (apt-get)"; \
	  SUDO=$$( [ "$$(id -u)" = 0 ] || echo sudo ); \
	  $$SUDO apt-get update -qq && \
	  DEBIAN_FRONTEND=noninteractive $$SUDO apt-get install -y -qq libsuitesparse-dev >/dev/null; \
	fi

$(BIN)/python:
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install -q --upgrade pip

$(STAMP): pyproject.toml $(LOCK) | $(BIN)/python system
	$(BIN)/python -m pip install -q -c $(LOCK) -e ".[cholmod,dev]"
	@touch $(STAMP)

# The newest versions pyproject.toml allows, resolved in a scratch venv and pinned.
lock: system
	rm -rf .venv-lock
	$(PYTHON) -m venv .venv-lock
	.venv-lock/bin/python -m pip install -q --upgrade pip
	.venv-lock/bin/python -m pip install -q ".[cholmod,dev]"
	{ echo "# The versions CI and make install (pip -c $(LOCK)): the newest that"; \
	  echo "# pyproject.toml allowed on $$(date -u +%Y-%m-%d), Python $$(.venv-lock/bin/python -c 'import platform; print(platform.python_version())'). Rewritten by make lock."; \
	  .venv-lock/bin/python -m pip freeze --exclude beamparticle; } > $(LOCK)
	rm -rf .venv-lock

demo: setup
	$(BIN)/beamparticle run examples/demo.toml --out $(DEMO_OUT) --overwrite
	@echo "demo results are in $(DEMO_OUT)/ (summary.json, CSV, PNG, VTU)"

# Fast suite (a few minutes, spread over the cores, a test file per worker); slow
# verification tests run with `make test-all`.
test: setup
	$(BIN)/python -m pytest -q -m "not slow" -n auto --dist loadfile

test-all: setup
	$(BIN)/python -m pytest -q

lint: setup
	$(BIN)/ruff check .
	$(BIN)/ruff format --check .

format: setup
	$(BIN)/ruff format .
	$(BIN)/ruff check --fix .

clean:
	rm -rf $(VENV) .venv-* runs build dist .pytest_cache .ruff_cache
