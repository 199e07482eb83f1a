# cpgmotion: `make demo` runs the main job, `make test` every test suite. Both set up
# what they need (virtual environment, pinned Python packages, the native module, the
# wasm targets and core, npm packages, Chromium) and skip what is already done.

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

RUST_SOURCES := $(shell find crates -path '*/target' -prune -o \( -name '*.rs' -o -name 'Cargo.toml' \) -print) Cargo.toml \
	Cargo.lock
PY_SOURCES := $(shell find python -name '*.py' -o -name '*.pyi') pyproject.toml

# Tools built from source once per machine (CI too), outside the repository.
TOOLS := $(HOME)/.cache/cpgmotion/tools
# wasm-bindgen-cli must be exactly the version of the wasm-bindgen crate: read it from
# Cargo.lock so the two cannot drift.
WASM_BINDGEN_VERSION := $(shell awk '/^name = "wasm-bindgen"$$/ { getline; gsub(/[^0-9.]/, ""); print }' Cargo.lock)
WASM_BINDGEN := $(TOOLS)/bin/wasm-bindgen
# The wasm core of the page: cargo's .wasm, then its JS glue in web/pkg (git-ignored).
WASM_BUILD := $(or $(CARGO_TARGET_DIR),target)/wasm32-unknown-unknown/release/cpgmotion_wasm.wasm
WEB_PKG := web/pkg/cpgmotion_wasm.js

.PHONY: setup demo test check-mocap lint fmt test-rust test-fuzz test-wasm test-python test-web bench bench-rust bench-python \
	bench-web \
	optimisers view web web/pkg clean

setup: $(STAMPS)/native

# requirements.lock pins the extras too (cpgmotion[plots] and [eval]: matplotlib, scipy), so
# make demo, the evaluation and the tests have them.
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

$(STAMPS)/wasm-bindgen: Cargo.lock
	@mkdir -p $(STAMPS)
	@test -n "$(WASM_BINDGEN_VERSION)" || { echo "no wasm-bindgen in Cargo.lock" >&2; exit 1; }
	@if [ "$$($(WASM_BINDGEN) --version 2>/dev/null)" != "wasm-bindgen $(WASM_BINDGEN_VERSION)" ]; then \
		cargo install --locked wasm-bindgen-cli --version =$(WASM_BINDGEN_VERSION) --root $(TOOLS); fi
	@touch $@

# The browser tests' Chromium: Debian's (playwright-core downloads no browser).
$(STAMPS)/chromium:
	@mkdir -p $(STAMPS)
	@test -x /usr/bin/chromium || { apt-get update && DEBIAN_FRONTEND=noninteractive apt-get install -y chromium; }
	@touch $@

# Blender's own BVH and glTF importers read our files in the Python tests: Debian's,
# whose glTF importer needs Debian's numpy.
$(STAMPS)/blender:
	@mkdir -p $(STAMPS)
	@{ command -v blender && /usr/bin/python3 -c 'import numpy'; } >/dev/null 2>&1 || { apt-get update && \
		DEBIAN_FRONTEND=noninteractive apt-get install -y --no-install-recommends blender python3-numpy; }
	@touch $@

web/pkg: $(WEB_PKG)

$(WEB_PKG): $(STAMPS)/wasm-target $(STAMPS)/wasm-bindgen $(RUST_SOURCES)
	cargo build --release --locked --target wasm32-unknown-unknown -p cpgmotion-wasm
	$(WASM_BINDGEN) --target web --out-dir web/pkg $(WASM_BUILD)
	@touch $@

# The page, bundled into web/dist.
web: $(STAMPS)/web $(WEB_PKG)
	cd web && npm run build

# The viewer on 127.0.0.1 (opens the browser).
view: web setup
	$(BIN)/cpgmotion view

demo: setup
	$(BIN)/cpgmotion demo --out out

test: check-mocap lint test-rust test-fuzz test-wasm test-python test-web

# The suites read real clips from ../shared/mocap; without it their clip tests would be
# skipped (Rust: ignored), so under make test a missing folder fails the run instead.
MOCAP := $(abspath ../shared/mocap)
check-mocap:
	@test -d $(MOCAP) || { echo "error: the motion capture folder $(MOCAP) is missing: make test needs ../shared/mocap beside the repository" >&2; exit 1; }

test-rust: check-mocap
	cargo test --release --locked --workspace --exclude cpgmotion-python

# Every formatter check and linter (make test runs it first). The shipped Rust code calls
# no std transcendental function (clippy.toml, the determinism rule); tests may, as
# independent references. mypy checks python/ (pyproject.toml); stubtest checks the native
# module's stubs against the built module, so lint needs it built.
PY_LINTED := python tests examples
# The browser front's JavaScript, by prettier (web/.prettierrc.json); prettier expands the globs.
WEB_FORMATTED := "src/**/*.{js,mjs}" "tests/**/*.{js,mjs}" "bench/**/*.{js,mjs}"
lint: $(STAMPS)/native $(STAMPS)/web
	cargo fmt --all --check
	cargo clippy --release --locked --workspace --all-targets -- -D warnings -A clippy::disallowed_methods
	cargo clippy --release --locked --workspace --lib --bins -- -D warnings
	$(BIN)/ruff check $(PY_LINTED)
	$(BIN)/ruff format --check $(PY_LINTED)
	$(BIN)/mypy
	$(BIN)/python -m mypy.stubtest cpgmotion._native --mypy-config-file pyproject.toml \
		--allowlist python/stubtest-allowlist.txt
	cd web && node_modules/.bin/prettier --check --log-level warn $(WEB_FORMATTED)

# Formats what lint checks.
fmt: $(STAMPS)/venv $(STAMPS)/web
	cargo fmt --all
	$(BIN)/ruff format $(PY_LINTED)
	cd web && node_modules/.bin/prettier --write --log-level warn $(WEB_FORMATTED)

# Each fuzz target of the core's readers for a few seconds (libFuzzer on nightly), from
# its seed files (zero frames, zero channels) and the corpus it keeps (git-ignored).
FUZZ_TARGETS := bvh_read asf_amc_read model_load script_parse
FUZZ_SECONDS ?= 5
CARGO_FUZZ := $(TOOLS)/bin/cargo-fuzz

$(STAMPS)/cargo-fuzz:
	@mkdir -p $(STAMPS)
	@rustup toolchain list | grep -q '^nightly' || rustup toolchain install nightly --profile minimal
	@test -x $(CARGO_FUZZ) || cargo install --locked cargo-fuzz --root $(TOOLS)
	@touch $@

test-fuzz: $(STAMPS)/cargo-fuzz
	cd crates/core/fuzz && for t in $(FUZZ_TARGETS); do \
		mkdir -p corpus/$$t && PATH=$(TOOLS)/bin:$$PATH cargo +nightly fuzz run $$t corpus/$$t \
			$$(test -d seeds/$$t && echo seeds/$$t) -- -max_total_time=$(FUZZ_SECONDS) || exit 1; done

# The core must build for the browser (nothing in it may depend on the OS): the page's
# wasm core is that build.
test-wasm: $(WEB_PKG)

test-python: check-mocap setup $(STAMPS)/wasm-target $(STAMPS)/web $(STAMPS)/blender
	$(BIN)/python -m pytest

# The wasm core's API in Node (web/tests/core) and the page in headless Chromium.
test-web: check-mocap web setup $(STAMPS)/chromium
	cd web && npm test

# Every benchmark, then docs/benchmarks.md and the README's headline table from them and
# from the evaluation on the shared clips (about 8 minutes). One BLAS thread: on
# two cores OpenBLAS's threads make the baselines' small solves 100x slower.
BENCH_OUT := out/bench
bench: bench-rust bench-python bench-web
	OPENBLAS_NUM_THREADS=1 $(BIN)/cpgmotion evaluate --out docs/benchmarks.md --readme README.md \
		--criterion $(BENCH_OUT)/criterion --web-bench $(BENCH_OUT)/web.json --engine-bench $(BENCH_OUT)/engine.json

bench-rust:
	rm -rf $(BENCH_OUT)/criterion
	CRITERION_HOME=$(CURDIR)/$(BENCH_OUT)/criterion cargo bench --locked -p cpgmotion-core \
		--bench engine --bench bvh --bench fit --bench play

bench-python: setup
	@mkdir -p $(BENCH_OUT)
	set -o pipefail; $(BIN)/cpgmotion bench --json --clips $(MOCAP) | tee $(BENCH_OUT)/engine.json

# 100 characters stepped and posed per frame in headless Chromium, wasm beside native.
bench-web: web setup $(STAMPS)/chromium
	@mkdir -p $(BENCH_OUT)
	set -o pipefail; cd web && npm run --silent bench | tee ../$(BENCH_OUT)/web.json

# The paper's optimiser comparison, written into docs/optimisers.md (about a minute).
optimisers: setup
	$(BIN)/cpgmotion compare-optimisers ../shared/mocap/walk/cmu_02_01_walk.bvh --out docs/optimisers.md

clean:
	rm -rf $(STAMPS) out target
