# The README's two commands: `make demo` and `make test`. Each does its own set-up.
PYTHON ?= $(shell command -v python3.11 || command -v python3)
VENV := .venv
PY := $(VENV)/bin/python
export VIRTUAL_ENV := $(abspath $(VENV))
export PATH := $(abspath $(VENV))/bin:$(PATH)

.PHONY: demo test build lint bench clean fuzz coverage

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

# Fuzzing (issue 16): each Rust target (cargo-fuzz, stable Rust, no sanitizer) and each Python
# target (atheris) runs FUZZ_SECONDS and prints its execution count. cargo-fuzz is installed on
# first use. FUZZ_SANITIZER=address FUZZ_TOOLCHAIN=nightly adds AddressSanitizer (nightly only).
FUZZ_SECONDS ?= 60
fuzz: build
	FUZZ_SECONDS=$(FUZZ_SECONDS) fuzz/run.sh; rust=$$?; \
	FUZZ_SECONDS=$(FUZZ_SECONDS) PY=$(PY) fuzz/run_python.sh; py=$$?; \
	test $$rust -eq 0 -a $$py -eq 0

# Line coverage of the Rust engine (cargo llvm-cov over its tests) and of the Python package
# (coverage.py over pytest). cargo-llvm-cov and llvm-tools are installed on first use.
coverage: build
	rustup component add llvm-tools-preview
	# Not --locked: its lock names a crate version the registry here no longer serves.
	command -v cargo-llvm-cov >/dev/null || cargo install cargo-llvm-cov
	cargo llvm-cov -p safeplan --summary-only -q | tee target/coverage-rust.txt
	COVERAGE_FILE=target/.coverage $(PY) -m coverage run --source=safeplan -m pytest tests -q
	COVERAGE_FILE=target/.coverage $(PY) -m coverage report | tee target/coverage-python.txt
	@echo "Rust engine lines: $$(awk '/^TOTAL/ {print $$10}' target/coverage-rust.txt)"
	@echo "Python package lines: $$(awk '/^TOTAL/ {print $$NF}' target/coverage-python.txt)"

clean:
	rm -rf $(VENV) target
