# teevtol: `make demo` runs the main job on the shipped city, winds and
# policies; `make test` runs the whole test suite. Both install what they need.
# Each stage's targets live in mk/<stage>.mk; this file holds the shared ones.

SHELL := /bin/bash
.DEFAULT_GOAL := help

# Debian's OpenFOAM v1912 finds none of its etc/ files without this.
export WM_PROJECT_DIR := /usr/share/openfoam
VENV := .venv
PY := $(VENV)/bin/python
PYTEST := $(VENV)/bin/pytest
TEEVTOL := target/release/teevtol
CARGO := cargo
APT_PACKAGES := openfoam libhdf5-dev hdf5-tools pkg-config fonts-dejavu-core slurm-wlm munge

# Stage fragments append to these.
BENCH_TARGETS :=
DEMO_TARGETS :=
PY_TEST_DEPS :=

.PHONY: help setup build test rust-test py-test demo bench lint

help:
	@echo "make demo   - the main job on the shipped defaults (city, baselines, policies, report)"
	@echo "make test   - the whole test suite (Rust + Python), installing what it needs"
	@echo "make bench  - every benchmark, each against its reference implementation"
	@echo "stages: make osm city cases winds baselines train eval paper; see README.md"

include mk/*.mk

# ---- set-up (idempotent; stamps under build/) ------------------------------

setup: build/.apt-stamp build/.venv-stamp

build/.apt-stamp:
	@mkdir -p build
	@if dpkg -s $(APT_PACKAGES) >/dev/null 2>&1; then echo "apt packages present"; \
	else apt-get update && DEBIAN_FRONTEND=noninteractive apt-get install -y $(APT_PACKAGES); fi
	@touch $@

build/.venv-stamp: pipeline/requirements.txt
	@mkdir -p build
	@test -x $(PY) || python3 -m venv $(VENV)
	$(PY) -m pip install -q --upgrade pip
	$(PY) -m pip install -q -r pipeline/requirements.txt
	@touch $@

build: build/.apt-stamp
	$(CARGO) build --release

# ---- tests ----------------------------------------------------------------

test: setup
	$(MAKE) rust-test
	$(MAKE) py-test

rust-test: build/.apt-stamp
	$(CARGO) test --release --no-fail-fast

py-test: build/.venv-stamp build $(PY_TEST_DEPS)
	$(PYTEST) -q pipeline/tests

lint:
	$(CARGO) fmt --all -- --check
	$(CARGO) clippy --release --all-targets -- -D warnings

# ---- main job -------------------------------------------------------------

demo: setup build $(DEMO_TARGETS)
	@echo "report: results/report.md"

bench: setup build $(BENCH_TARGETS)
