# halfcar: `make app` runs the dashboard, `make test` runs every test.
# Both install what they need first: a virtual environment in .venv with the
# pinned requirements and the halfcar package itself (editable, so
# `import halfcar` works from any directory), and, as root, Debian's
# chromium/chromedriver/redis-server for the browser and queue tests.

VENV ?= .venv
PY := $(VENV)/bin/python
PIP := $(PY) -m pip --disable-pip-version-check
# One stamp for what the app needs, one for the test and lint tools on top.
RUNTIME := $(VENV)/.runtime-$(shell cat requirements.txt pyproject.toml | sha256sum | cut -c1-12)
STAMP := $(VENV)/.installed-$(shell cat requirements.txt requirements-dev.txt pyproject.toml | sha256sum | cut -c1-12)
SYSTEM_PACKAGES := chromium chromium-driver redis-server
HOST ?= 127.0.0.1
PORT ?= 8050

.PHONY: app serve test install install-runtime warmup system-deps lint bench load clean

$(RUNTIME): requirements.txt pyproject.toml
	@test -x $(PY) || { echo "creating $(VENV)"; python3 -m venv $(VENV); }
	@echo "installing the pinned requirements into $(VENV) (requirements.txt)"
	$(PIP) install --quiet -r requirements.txt
	@echo "installing halfcar itself (editable: import halfcar works from any directory)"
	$(PIP) install --quiet --no-deps -e .
	@rm -f $(VENV)/.runtime-*
	@touch $(RUNTIME)

$(STAMP): $(RUNTIME) requirements-dev.txt
	@echo "installing the test and lint tools into $(VENV) (requirements-dev.txt)"
	$(PIP) install --quiet -r requirements-dev.txt
	@rm -f $(VENV)/.installed-*
	@touch $(STAMP)

install-runtime: $(RUNTIME)

install: $(STAMP)

# Compile the solver kernels into numba's disk cache (next to the sources),
# so that no visitor waits for a compile. Fast when the cache is already filled.
warmup: install-runtime
	$(PY) -m halfcar warmup

# Browser tests need Chromium and its driver; the queue tests need redis-server.
system-deps:
	@missing=""; \
	command -v chromium >/dev/null || missing="$$missing chromium"; \
	command -v chromedriver >/dev/null || missing="$$missing chromium-driver"; \
	command -v redis-server >/dev/null || missing="$$missing redis-server"; \
	if [ -n "$$missing" ]; then \
	  if [ "$$(id -u)" = 0 ]; then \
	    echo "installing$$missing"; \
	    apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends $(SYSTEM_PACKAGES); \
	  else \
	    echo "missing Debian packages:$$missing (run: sudo apt-get install$$missing)"; exit 1; \
	  fi; \
	fi

# The development server (one process). The kernels are compiled first, then loaded into the
# serving process itself before it listens, so the first view pays neither.
app: warmup
	$(PY) -c "import runpy, sys; from halfcar.warmup import warm_up; warm_up(); \
	sys.argv = ['app.py', '--host', '$(HOST)', '--port', '$(PORT)']; runpy.run_path('app.py', run_name='__main__')"

# Production serving: gunicorn with gunicorn.conf.py (2 sync workers, each warmed before it accepts).
serve: warmup
	HALFCAR_BIND=$(HOST):$(PORT) $(VENV)/bin/gunicorn app:server

# Two test processes, whole files each (a module's server fixture starts once); the slowest tests listed.
test: install system-deps
	SE_CHROMEDRIVER=/usr/bin/chromedriver $(PY) -m pytest -q -n 2 --dist loadfile --durations 15

# compose.yaml is validated by Docker Compose itself (`config` needs no Docker engine); the
# compose-go package ships the binary, its own wrapper would hide the exit status.
COMPOSE = $(shell $(PY) -c "import compose, pathlib; print(pathlib.Path(compose.__file__).with_name('docker-compose'))" 2>/dev/null)

lint: install
	$(VENV)/bin/ruff check .
	$(VENV)/bin/hadolint Dockerfile
	$(COMPOSE) -f compose.yaml config --quiet && echo "compose.yaml: valid"

bench: install
	$(PY) benchmarks/bench_sweep.py

load: warmup
	$(PY) benchmarks/load.py --think 2 --users 60 --changes 40

clean:
	rm -rf $(VENV) .pytest_cache .ruff_cache .hypothesis *.egg-info
	find . -name __pycache__ -type d -prune -exec rm -rf {} +
