# flight stage targets (owned by the flight stage).

PYEXT_DIR := pipeline/pyext
PYEXT_SRC := $(wildcard $(PYEXT_DIR)/src/*.rs $(PYEXT_DIR)/python/teevtol/*.py) $(PYEXT_DIR)/Cargo.toml \
             $(PYEXT_DIR)/pyproject.toml $(wildcard src/flight/*.rs src/plan/*.rs src/city/*.rs src/wind/*.rs)

.PHONY: pyext baselines bench-env bench-dijkstra

# The Python bindings: an abi3 wheel built by maturin, installed into the venv
# (a wheel rather than `maturin develop` so the venv never points into a worktree).
pyext: build/.pyext-stamp
build/.pyext-stamp: build/.venv-stamp $(PYEXT_SRC)
	@mkdir -p build/wheels
	rm -f build/wheels/teevtol-*.whl
	cd $(PYEXT_DIR) && ../../$(VENV)/bin/maturin build --release --quiet -o ../../build/wheels
	$(VENV)/bin/pip install -q --force-reinstall --no-deps build/wheels/teevtol-*.whl
	@touch $@

PY_TEST_DEPS += pyext

# Dijkstra energy/time baselines and exact Pareto fronts over the shipped
# winds × evaluation OD pairs, then the PNGs (≈ 1 minute on 2 cores).
baselines: build build/.venv-stamp
	$(TEEVTOL) baselines --winds assets/winds --od assets/od/helsinki.json --out results/baselines
	$(PY) pipeline/plots/baselines_plots.py --out results/baselines

DEMO_TARGETS += baselines
