# halfcar: `make app` runs the dashboard, `make test` runs every test.
# Both install what they need first (a virtual environment in .venv; as
# root, Debian's chromium/chromedriver/redis for the browser and queue tests).

VENV ?= .venv
PY := $(VENV)/bin/python
STAMP := $(VENV)/.installed-$(shell cat requirements.txt requirements-dev.txt | sha256sum | cut -c1-12)
SYSTEM_PACKAGES := chromium chromium-driver redis-server

.PHONY: app test install system-deps lint bench clean

$(STAMP): requirements.txt requirements-dev.txt
	test -x $(PY) || python3 -m venv $(VENV)
	$(PY) -m pip install --quiet --disable-pip-version-check -r requirements-dev.txt
	rm -f $(VENV)/.installed-*
	touch $(STAMP)

install: $(STAMP)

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

app: install
	$(PY) app.py

test: install system-deps
	SE_CHROMEDRIVER=/usr/bin/chromedriver $(PY) -m pytest

lint: install
	$(VENV)/bin/ruff check .
	if [ -f Dockerfile ]; then $(VENV)/bin/hadolint Dockerfile; fi

bench: install
	$(PY) benchmarks/bench_sweep.py

clean:
	rm -rf $(VENV) .pytest_cache .ruff_cache .hypothesis
	find . -name __pycache__ -type d -prune -exec rm -rf {} +
