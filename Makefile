# Every target bootstraps what it needs from nothing: a fresh clone only needs python3 (>= 3.11).
# PYTHON=python3.13: another Python, in its own venv (.venv-3.13).
PYTHON ?= python3
VENV   ?= $(if $(filter python3,$(PYTHON)),.venv,.venv-$(patsubst python%,%,$(notdir $(PYTHON))))
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.installed

VENDOR := src/momas/web/static/vendor

.PHONY: run test test-timing test-fast coverage flake-hunt lint-imports bench install clean serve deps browser xmpp lock vendor wheel test-pythons docs docs-images

# The lock (hashes, every extra, Python 3.11-3.13): what every target installs; `make lock` remakes it.
LOCK      := requirements/all.txt
CORE_LOCK := requirements/core.txt
UV_LOCK   := requirements/uv.txt
UV_INSTALL = $(BIN)/uv pip install --quiet --python $(BIN)/python

$(BIN)/python:
	$(PYTHON) -m venv $(VENV)

# uv (from PyPI, hash-checked by pip) installs the lock: the same hashes as pip checks, ten times faster.
$(BIN)/uv: $(BIN)/python $(UV_LOCK)
	$(BIN)/python -m pip install --quiet --require-hashes -r $(UV_LOCK)

$(STAMP): $(BIN)/uv pyproject.toml $(LOCK)
	$(UV_INSTALL) --require-hashes -r $(LOCK)
	$(UV_INSTALL) --no-deps -e .
	touch $(STAMP)

# Resolve pyproject.toml's dependencies again (every extra, for Python 3.11 to 3.13 at once), keeping
# the versions locked today unless UPGRADE=1; then `make` installs the new lock.
UV_COMPILE = $(BIN)/uv pip compile pyproject.toml --universal --python-version 3.11 --generate-hashes \
             --quiet --custom-compile-command 'make lock' $(if $(UPGRADE),--upgrade)
lock: $(STAMP)
	$(UV_COMPILE) --all-extras -o $(LOCK)
	cp $(LOCK) $(CORE_LOCK)  # the same versions, fewer packages
	$(UV_COMPILE) -o $(CORE_LOCK)
	grep -o '^uv==[^ ]*' $(LOCK) | $(UV_COMPILE:pyproject.toml=-) -o $(UV_LOCK)

install: $(STAMP) $(VENDOR)/.built

# The web app's browser libraries (three.js, uPlot; Swagger UI and ReDoc for /docs and /redoc) from npm,
# copied into a gitignored folder of the package that the app serves (no CDN); three.js and uPlot are
# minified by esbuild (npm, a dev dependency), the API viewers' bundles come minified. Rebuilt when
# this Makefile changes (the recipe may have).
node_modules/.package-lock.json: package.json package-lock.json
	npm ci --no-audit --no-fund --loglevel=error

$(VENDOR)/.built: node_modules/.package-lock.json Makefile
	rm -rf $(VENDOR) && mkdir -p $(VENDOR)
	node_modules/.bin/esbuild node_modules/three/build/three.module.js node_modules/three/build/three.core.js \
	   node_modules/three/examples/jsm/controls/OrbitControls.js node_modules/uplot/dist/uPlot.esm.js \
	   --minify --log-level=warning --outdir=$(VENDOR) --outbase=node_modules --entry-names=[name]
	cp node_modules/uplot/dist/uPlot.min.css node_modules/swagger-ui-dist/swagger-ui-bundle.js \
	   node_modules/swagger-ui-dist/swagger-ui.css $(VENDOR)/
	# ReDoc's menu shows Redocly's logo from its CDN (blocked by the page's policy, and offline): no logo
	sed 's|https://cdn.redoc.ly/redoc/logo-mini.svg|data:,|' node_modules/redoc/bundles/redoc.standalone.js \
	   > $(VENDOR)/redoc.standalone.js
	! grep -q 'cdn.redoc.ly' $(VENDOR)/redoc.standalone.js
	cp node_modules/three/LICENSE $(VENDOR)/three.LICENSE
	cp node_modules/uplot/LICENSE $(VENDOR)/uPlot.LICENSE
	cp node_modules/swagger-ui-dist/LICENSE $(VENDOR)/swagger-ui.LICENSE
	cp node_modules/redoc/LICENSE $(VENDOR)/redoc.LICENSE
	touch $@

vendor: $(VENDOR)/.built

# The wheel (dist/), with the browser libraries (setup.py refuses to build one without them).
wheel: $(STAMP) $(VENDOR)/.built
	$(BIN)/python -m pip wheel --quiet --no-deps --wheel-dir dist .

# Headless Chromium for the end-to-end tests of the web app (Debian packages).
browser: /usr/bin/chromium /usr/bin/chromedriver
/usr/bin/chromium /usr/bin/chromedriver:
	apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq chromium chromium-driver

serve: $(STAMP) $(VENDOR)/.built
	$(BIN)/momas serve

# System packages of the spade runtime: the XMPP servers (Prosody, the default; ejabberd, the faster)
# and openssl (their certificate).
xmpp:
	@command -v prosody >/dev/null && command -v openssl >/dev/null || { apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq prosody openssl >/dev/null; }
	@command -v ejabberdctl >/dev/null || { apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends ejabberd >/dev/null; }

# Everything the tests need.
deps: $(STAMP) $(VENDOR)/.built browser xmpp

run: $(STAMP) $(VENDOR)/.built
	$(BIN)/momas run --scenario 1

# Two pytest processes (one per core); a test file stays on one process. The files are handed out in
# the order tests/conftest.py gives them (the longest first, tests/baselines/file-durations.json):
# xdist's own reordering (by the number of tests of a file) would leave long files of few tests last.
XDIST := -n 2 --dist loadfile --no-loadscope-reorder

# Everything: the import contracts (pyproject.toml [tool.importlinter]), then every test but the
# response-time ones, two pytest processes (one per core; a test file stays on one process).
test: deps lint-imports
	$(BIN)/python -m pytest -q $(XDIST) -m "not timing"

# The tests that assert a response time (marker `timing`), alone: run them on an idle machine.
test-timing: deps
	$(BIN)/python -m pytest -q -m timing

# The tests that need no XMPP server, no browser and no long run (markers in pyproject.toml): the
# venv and the page's browser libraries (`make vendor`: npm ci once; the API docs page and momas
# serve's checks need them), no apt-get; two pytest processes (one per core); under a minute.
FAST := not slow and not spade and not web and not xmpp and not timing
test-fast: $(STAMP) $(VENDOR)/.built lint-imports
	$(BIN)/python -m pytest -q $(XDIST) -m "$(FAST)"

# test-fast on each supported Python, a venv each (.venv-3.12...). With pyenv, make them visible first:
# PYENV_VERSION=3.11.7:3.12.1:3.13.0 make test-pythons
PYTHONS ?= python3.11 python3.12 python3.13
test-pythons:
	for python in $(PYTHONS); do $(MAKE) test-fast PYTHON=$$python || exit 1; done

# Line coverage of src/momas per module (coverage.py, [tool.coverage] in pyproject.toml): the tests of
# `make test`, their xdist workers and every `momas` subprocess they start; the report goes to
# .cache/coverage/ (report.txt, coverage.json). Two reports compared per module (no module may lose
# covered lines): scripts/coverage-compare BEFORE.json AFTER.json
COVERAGE_DIR := $(CURDIR)/.cache/coverage
coverage: deps
	rm -rf $(COVERAGE_DIR) && mkdir -p $(COVERAGE_DIR)
	export COVERAGE_FILE=$(COVERAGE_DIR)/data; \
	$(BIN)/coverage run -m pytest -q $(XDIST) -m "not timing" --durations=60 $(PYTEST_ARGS); status=$$?; \
	$(BIN)/coverage combine --quiet $(COVERAGE_DIR) && $(BIN)/coverage json --quiet -o $(COVERAGE_DIR)/coverage.json && \
	$(BIN)/coverage report > $(COVERAGE_DIR)/report.txt && tail -1 $(COVERAGE_DIR)/report.txt && exit $$status

# The whole suite N times on fresh clones of HEAD, one after the other: per test, how often it failed.
N ?= 3
flake-hunt:
	scripts/flake-hunt $(N)

lint-imports: $(STAMP)
	PYTHONPATH=src $(BIN)/lint-imports --no-cache

bench: $(STAMP)
	$(BIN)/momas bench

# The documentation site (mkdocs.yml, docs/; its packages are the lock's `docs` extra): every
# warning is an error; the pages go to site/.
docs: $(STAMP)
	NO_MKDOCS_2_WARNING=1 $(BIN)/mkdocs build --strict --site-dir site

# The docs' pictures, made by the project (scripts/docs-images: the web app in headless Chromium).
docs-images: $(STAMP) $(VENDOR)/.built browser
	$(BIN)/python scripts/docs-images

clean:
	rm -rf $(VENV) build dist src/*.egg-info .pytest_cache node_modules $(VENDOR) artifacts site .cache
