# eval stage targets (owned by the eval stage).
#
# make eval       the shipped policies over every shipped wind field -> results/eval/eval.{csv,md,json}
# make paper      eval + figures + results/report.md (Table I, Table II, t-tests, Pareto, training figure)
# make bench-ort  Rust ort vs Python onnxruntime at 1/64/1024 observations, and the full evaluation wall time

POLICIES := $(wildcard assets/policies/energy.onnx assets/policies/time.onnx assets/policies/all.onnx)
EVAL_WINDS = $(sort $(wildcard assets/winds/D*-S*.h5))

.PHONY: eval paper paper-figures bench-ort

eval: build
	@test -n "$(POLICIES)" || { echo "no policies in assets/policies (make train)"; exit 1; }
	@test -n "$(EVAL_WINDS)" || { echo "no wind assets in assets/winds (make winds)"; exit 1; }
	$(TEEVTOL) eval --policy $(POLICIES) --wind $(EVAL_WINDS) --od assets/od/helsinki.json --greedy --out results/eval

paper-figures: build/.venv-stamp
	$(PY) pipeline/plots/report_paths.py results/eval/eval.json results/figures --winds-dir assets/winds --od OD3
	@if [ -f assets/policies/ablations/energy-vanilla/progress.csv ]; then \
		$(PY) pipeline/plots/train_curves.py --paper results/figures/training.png $(OURS_RUN) \
			assets/policies/ablations/energy-nostage assets/policies/ablations/energy-vanilla; \
	else echo "no ablation logs (make train-ablations); training figure skipped"; fi

paper: eval paper-figures
	cd pipeline && ../$(PY) -m teevtol_train.policy_card --eval ../results/eval/eval.json --policies ../assets/policies
	$(TEEVTOL) report --eval results/eval/eval.json --policies assets/policies --figures results/figures \
		--out results/report.md

bench-ort: build build/.venv-stamp
	$(PY) pipeline/bench/ort_bench.py $(firstword $(POLICIES)) --out results/bench/ort.json
	@test -n "$(POLICIES)" && test -n "$(EVAL_WINDS)" && \
		$(TEEVTOL) eval --policy $(POLICIES) --wind $(EVAL_WINDS) --od assets/od/helsinki.json --greedy \
			--out build/bench-eval | tail -5 || echo "full-evaluation timing needs policies and winds"

BENCH_TARGETS += bench-ort
# The demo runs the report after the baselines; mk/flight.mk is included after this file, so the
# order comes from an order-only prerequisite rather than from the position in DEMO_TARGETS.
DEMO_TARGETS += paper
ifneq ($(filter demo,$(MAKECMDGOALS)),)
eval: | baselines
endif
