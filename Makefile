# The README's two commands: `make demo` and `make test`. Each does its own set-up.
PYTHON ?= $(shell command -v python3.11 || command -v python3)
VENV := .venv
PY := $(VENV)/bin/python
export VIRTUAL_ENV := $(abspath $(VENV))
export PATH := $(abspath $(VENV))/bin:$(PATH)

.PHONY: demo test build lint bench clean

$(VENV)/.installed: requirements.lock
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install -q --upgrade pip
	$(PY) -m pip install -q -r requirements.lock
	touch $@

build: $(VENV)/.installed
	$(VENV)/bin/maturin develop --release -q

demo: build
	$(PY) -m safeplan demo --out demo/

test: build lint
	cargo test --workspace --exclude safeplan-py -q
	$(PY) -m pytest tests

lint: $(VENV)/.installed
	cargo fmt --all --check
	cargo clippy --workspace --all-targets -q -- -D warnings
	$(VENV)/bin/ruff check python tests examples
	$(VENV)/bin/ruff format --check python tests examples

bench: build
	$(PY) -m safeplan bench kinematics

clean:
	rm -rf $(VENV) target
