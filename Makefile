# Every target bootstraps the virtual environment in .venv/ when it is missing.
VENV    := .venv
BIN     := $(VENV)/bin
STAMP   := $(VENV)/.installed-stamp
PYTHON  ?= python3

.PHONY: all derive generate test lint bench clean

all: derive generate

$(STAMP): pyproject.toml
	test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install -q --upgrade pip
	$(BIN)/python -m pip install -q -e '.[dev]'
	touch $(STAMP)

derive: $(STAMP)
	$(BIN)/trackslip derive

generate: $(STAMP)
	$(BIN)/trackslip generate

lint: $(STAMP)
	$(BIN)/ruff check .

test: $(STAMP) lint
	$(BIN)/python -m pytest

bench: $(STAMP)
	$(BIN)/python -m trackslip_gen.bench.derive_time
	$(BIN)/python -m trackslip_gen.bench.controller_calls

clean:
	rm -rf build .pytest_cache .hypothesis
