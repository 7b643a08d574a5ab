# Every target bootstraps what it needs from nothing: a fresh clone only needs python3 (>= 3.11).
PYTHON ?= python3
VENV   := .venv
BIN    := $(VENV)/bin
STAMP  := $(VENV)/.installed

.PHONY: run test bench install clean deps

$(BIN)/python:
	$(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --upgrade pip

$(STAMP): $(BIN)/python pyproject.toml
	$(BIN)/python -m pip install --quiet -e '.[dev]'
	touch $(STAMP)

install: $(STAMP)

# System packages: Prosody (the XMPP server of the spade runtime). Idempotent, fast when present.
deps:
	@command -v prosody >/dev/null && command -v openssl >/dev/null || { apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq prosody openssl >/dev/null; }

run: $(STAMP) deps
	$(BIN)/momas run --scenario 1

test: $(STAMP) deps
	$(BIN)/python -m pytest -q

bench: $(STAMP) deps
	$(BIN)/momas bench

clean:
	rm -rf $(VENV) build src/*.egg-info .pytest_cache
