# flight stage targets (owned by the flight stage).

PYEXT_DIR := pipeline/pyext
PYEXT_SRC := $(wildcard $(PYEXT_DIR)/src/*.rs $(PYEXT_DIR)/python/teevtol/*.py) $(PYEXT_DIR)/Cargo.toml \
             $(PYEXT_DIR)/pyproject.toml $(wildcard src/flight/*.rs src/plan/*.rs src/city/*.rs src/wind/*.rs)

.PHONY: pyext baselines bench-env bench-dijkstra bench-eval

# The Python bindings: an abi3 wheel built by maturin, installed into the venv
# (a wheel rather than `maturin develop` so the venv never points into a worktree;
# --auditwheel skip: it links the system libhdf5 from apt, which is not bundled;
# the main target/ dir is shared so the crate and its dependencies compile once).
pyext: build/.pyext-stamp
build/.pyext-stamp: build/.venv-stamp $(PYEXT_SRC)
	@mkdir -p build/wheels
	rm -f build/wheels/teevtol-*.whl
	cd $(PYEXT_DIR) && CARGO_TARGET_DIR=$${CARGO_TARGET_DIR:-$(CURDIR)/target} ../../$(VENV)/bin/maturin build --release --quiet --auditwheel skip -o ../../build/wheels
	$(VENV)/bin/pip install -q --force-reinstall --no-deps build/wheels/teevtol-*.whl
	@touch $@

PY_TEST_DEPS += pyext

# Dijkstra energy/time baselines and exact Pareto fronts over the shipped
# winds × evaluation OD pairs, then the PNGs (≈ 1 minute on 2 cores).
baselines: build build/.venv-stamp
	$(TEEVTOL) baselines --winds assets/winds --od assets/od/helsinki.json --out results/baselines
	$(PY) pipeline/plots/baselines_plots.py --out results/baselines

DEMO_TARGETS += baselines

# Env steps/s: Rust single and batched (1 and 2 threads), then through Python
# next to Gymnasium's SyncVectorEnv reference.
bench-env: build pyext
	$(CARGO) bench --bench env
	$(PY) pipeline/bench/bench_env.py --envs 1024

# Single-source Dijkstra on a ~1M-voxel grid vs scipy.sparse.csgraph.dijkstra
# on the same exported graph and costs (≈ 300 MB of CSR under build/bench/);
# then the many-pair references on the city grid (A*, landmarks, population).
# The scipy ratio is the Python step's: it drives the bench binary (--serve)
# so that both solves alternate rep by rep, under the same machine drift.
bench-dijkstra: build build/.venv-stamp
	$(CARGO) bench --bench dijkstra -- --export build/bench/dijkstra
	$(PY) pipeline/bench/bench_dijkstra.py build/bench/dijkstra
	rm -f build/bench/dijkstra/*.i64 build/bench/dijkstra/*.i32 build/bench/dijkstra/*.f64

# End-to-end evaluation throughput: `teevtol eval`'s rollout vs bare ort on the
# same observations vs the Gymnasium vector env + onnxruntime loop, same flights.
bench-eval: build pyext
	$(PY) pipeline/bench/eval_bench.py --out results/bench/eval.json

BENCH_TARGETS += bench-env bench-dijkstra bench-eval
