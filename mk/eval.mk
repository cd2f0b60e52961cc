# eval stage targets (owned by the eval stage).
#
# make eval       the shipped policies over every shipped wind field on OD1-3 (Table I), masked and
#                 unmasked -> results/eval/eval.{csv,md,json}
# make eval-population  the same policies over the OD set's evaluation population (300 fresh pairs)
#                 on every field, masked and unmasked; exact Pareto fronts for POP_PARETO_PAIRS of the
#                 pairs -> results/eval-population/
# make paper      eval + eval-population + figures + results/report.md (Table I, Table II, t-tests,
#                 Pareto, population per field class, crash analysis, training figure)
# make bench-ort  Rust ort vs Python onnxruntime at 1/64/1024 observations, and the full evaluation wall time
# make bench-population  wall time of the population evaluation with Dijkstra references (masked, no Pareto
#                 fronts), against issue 15's 30 s for 3 policies x 22 fields x 300 pairs -> build/bench-population/

POLICIES := $(wildcard assets/policies/energy.onnx assets/policies/time.onnx assets/policies/all.onnx)
EVAL_WINDS = $(sort $(wildcard assets/winds/D*-S*.h5))

# Pairs of the population whose exact Pareto front is computed (BOA*, the slow part: about 0.2 s
# per field and pair on one core; every pair gets its energy and lexicographic time optimum).
POP_PARETO_PAIRS ?= 30

.PHONY: eval eval-population paper paper-figures bench-ort bench-population

eval: build
	@test -n "$(POLICIES)" || { echo "no policies in assets/policies (make train)"; exit 1; }
	@test -n "$(EVAL_WINDS)" || { echo "no wind assets in assets/winds (make winds)"; exit 1; }
	$(TEEVTOL) eval --policy $(POLICIES) --wind $(EVAL_WINDS) --od assets/od/helsinki.json --greedy \
		--mask both --out results/eval

eval-population: build
	@test -n "$(POLICIES)" || { echo "no policies in assets/policies (make train)"; exit 1; }
	@test -n "$(EVAL_WINDS)" || { echo "no wind assets in assets/winds (make winds)"; exit 1; }
	$(TEEVTOL) eval --policy $(POLICIES) --wind $(EVAL_WINDS) --od assets/od/helsinki.json --greedy \
		--pairs population --mask both --pareto-pairs $(POP_PARETO_PAIRS) --out results/eval-population

paper-figures: build/.venv-stamp build/.pyext-stamp
	$(PY) pipeline/plots/report_paths.py results/eval/eval.json results/figures --winds-dir assets/winds --od OD3
	@if [ -f assets/policies/ablations/energy-vanilla/progress.csv ]; then \
		$(PY) pipeline/plots/train_curves.py --paper results/figures/training.png $(OURS_RUN) \
			assets/policies/ablations/energy-nostage assets/policies/ablations/energy-vanilla; \
	else echo "no ablation logs (make train-ablations); training figure skipped"; fi

paper: eval eval-population paper-figures
	@# The policy card rewrites assets/policies/README.md and carries over its last section, "Why they
	@# crash" (the evaluation side's).
	cd pipeline && ../$(PY) -m teevtol_train.policy_card --eval ../results/eval/eval.json --population ../results/eval-population/eval.md --policies ../assets/policies
	$(TEEVTOL) report --eval results/eval/eval.json --population results/eval-population/eval.json \
		--policies assets/policies --figures results/figures --out results/report.md

bench-ort: build build/.venv-stamp
	$(PY) pipeline/bench/ort_bench.py $(firstword $(POLICIES)) --out results/bench/ort.json
	@test -n "$(POLICIES)" && test -n "$(EVAL_WINDS)" && \
		$(TEEVTOL) eval --policy $(POLICIES) --wind $(EVAL_WINDS) --od assets/od/helsinki.json --greedy \
			--out build/bench-eval | tail -5 || echo "full-evaluation timing needs policies and winds"

BENCH_TARGETS += bench-ort

bench-population: build
	@test -n "$(POLICIES)" || { echo "no policies in assets/policies (make train)"; exit 1; }
	@echo "population evaluation, $(words $(POLICIES)) policies x $(words $(EVAL_WINDS)) fields, load $$(cut -d' ' -f1-3 /proc/loadavg)"
	@start=$$(date +%s.%N); \
	$(TEEVTOL) eval --policy $(POLICIES) --wind $(EVAL_WINDS) --od assets/od/helsinki.json --greedy \
		--pairs population --mask on --no-pareto --out build/bench-population | grep -E "episodes reached|total"; \
	end=$$(date +%s.%N); \
	echo "$$start $$end" | awk '{ w = $$2 - $$1; printf "population evaluation wall %.2f s (target <= 30 s for 3 policies x 22 fields x 300 pairs): %s\n", w, (w <= 30 ? "met" : "not met") }'

BENCH_TARGETS += bench-population

# The demo runs the report after the baselines; mk/flight.mk is included after this file, so the
# order comes from an order-only prerequisite rather than from the position in DEMO_TARGETS.
DEMO_TARGETS += paper
ifneq ($(filter demo,$(MAKECMDGOALS)),)
eval: | baselines
eval-population: | eval
endif
