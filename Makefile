# cpgmotion: `make demo` runs the main job, `make test` every test suite. Both set up
# what they need (virtual environment, pinned Python packages, the native module, the
# wasm targets, npm packages) and skip what is already done.

SHELL := /bin/bash
PYTHON ?= python3
VENV := .venv
BIN := $(VENV)/bin
STAMPS := .stamps
# CI clones into a fresh folder each run: keep its Rust builds in the user's cache so
# registry crates are compiled once per machine, not once per run.
ifdef CI
export CARGO_TARGET_DIR ?= $(HOME)/.cache/cpgmotion/target
endif

RUST_SOURCES := $(shell find crates -name '*.rs' -o -name 'Cargo.toml') Cargo.toml Cargo.lock
PY_SOURCES := $(shell find python -name '*.py' -o -name '*.pyi') pyproject.toml

.PHONY: setup demo test test-rust test-wasm test-python bench bench-rust bench-python optimisers clean

setup: $(STAMPS)/native

$(STAMPS)/venv: requirements.lock
	@mkdir -p $(STAMPS)
	@test -x $(BIN)/python || $(PYTHON) -m venv $(VENV)
	$(BIN)/python -m pip install --quiet --disable-pip-version-check -r requirements.lock
	@touch $@

$(STAMPS)/native: $(STAMPS)/venv $(RUST_SOURCES) $(PY_SOURCES)
	VIRTUAL_ENV=$(CURDIR)/$(VENV) $(BIN)/maturin develop --release --quiet
	@touch $@

# npm packages of the browser front, exactly as web/package-lock.json pins them.
$(STAMPS)/web: web/package-lock.json
	@mkdir -p $(STAMPS)
	cd web && npm ci --no-audit --no-fund --loglevel=error
	@touch $@

$(STAMPS)/wasm-target:
	@mkdir -p $(STAMPS)
	@for t in wasm32-unknown-unknown wasm32-wasip1; do rustup target list --installed | grep -qx $$t || rustup target add $$t; done
	@touch $@

demo: setup
	$(BIN)/cpgmotion demo --out out

test: test-rust test-wasm test-python

test-rust:
	cargo test --release --locked --workspace --exclude cpgmotion-python

# The core must build for the browser: nothing in it may depend on the OS.
test-wasm: $(STAMPS)/wasm-target
	cargo build --release --locked -p cpgmotion-core --target wasm32-unknown-unknown

test-python: setup $(STAMPS)/wasm-target $(STAMPS)/web
	$(BIN)/python -m pytest

bench: bench-rust bench-python

bench-rust:
	cargo bench --locked -p cpgmotion-core --bench engine --bench bvh --bench fit

bench-python: setup
	$(BIN)/cpgmotion bench --json

# The paper's optimiser comparison, written into docs/optimisers.md (about a minute).
optimisers: setup
	$(BIN)/cpgmotion compare-optimisers ../shared/mocap/walk/cmu_02_01_walk.bvh --out docs/optimisers.md

clean:
	rm -rf $(STAMPS) out target
