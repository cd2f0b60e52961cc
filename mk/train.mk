# train stage targets (owned by the train stage).
#
# make train            energy, time, all on the training fields -> assets/policies/{energy,time,all}.onnx
#                       (+ assets/policies/<strategy>/{args.json,progress.csv,eval.csv,curves.png,summary.json})
# make train-ablations  ours w/o stage training and vanilla PPO (energy), for the paper's training figure
# make train-broad      energy on 12 fields instead of 6 (held-out experiment, not shipped)
# TRAIN_BUDGET_S / ABLATION_BUDGET_S: seconds of training per run (time-boxed; 2 cores).

# The shipped policies (issue 10's recipe, teevtol_train.train_shipped --recipe fresh): per strategy one
# run of TRAIN_BUDGET_S wall seconds in all (Dijkstra-expert warm start on fresh pairs over the 12 training
# fields (180 destinations of one pair each per field for time, 30 of six for the others; energy's expert the
# weighted-sum optimum at w = 1e-3, all's at 5e-4), DAgger (1 round for
# energy, 5 for time and all), then masked PPO with the cloning term; energy and all on observation
# layout 2 and every field also at 1.6x its wind, time on layout 1), then the
# quick held-out check of each shipped policy (teevtol_train.check, CHECK_PAIRS fresh pairs per class) -> assets/policies/<strategy>/check.json.
# TRAIN_RECIPE=paper runs the previous recipe (780 s PPO per strategy on Table I's six fields).
TRAIN_BUDGET_S ?= 840
TRAIN_RECIPE ?= fresh
CHECK_PAIRS ?= 20
ENERGY_PHASE2_S ?= 0
ABLATION_BUDGET_S ?= 330
TRAIN_PY := cd pipeline && ../$(PY)

.PHONY: train train-ablations train-figure train-broad

train: build/.venv-stamp pyext
	$(TRAIN_PY) -m teevtol_train.train_shipped --recipe $(TRAIN_RECIPE) --budget-s $(TRAIN_BUDGET_S) \
		--energy-phase2-s $(ENERGY_PHASE2_S) --check-pairs-per-class $(CHECK_PAIRS) \
		--winds-dir ../assets/winds --od ../assets/od/helsinki.json --runs ../runs/train --dest ../assets/policies
	$(TRAIN_PY) -m teevtol_train.policy_card --eval none --policies ../assets/policies

train-ablations: build/.venv-stamp pyext
	$(TRAIN_PY) -m teevtol_train.train_shipped --recipe paper --only-ablations --ablation-budget-s $(ABLATION_BUDGET_S) \
		--winds-dir ../assets/winds --od ../assets/od/helsinki.json --runs ../runs/train

# The paper's training figure: PPO from scratch (the shipped energy run, or its archived copy when
# the demonstration-warm-started run was shipped) and the two ablations.
OURS_RUN = $(if $(wildcard assets/policies/ablations/energy/progress.csv),assets/policies/ablations/energy,assets/policies/energy)
train-figure:
	$(PY) pipeline/plots/train_curves.py --paper results/figures/training.png \
		$(OURS_RUN) assets/policies/ablations/energy-nostage assets/policies/ablations/energy-vanilla

# Beyond the paper: the warm-started energy recipe on all four directions at 4, 8 and 12 m/s (12 fields)
# instead of Table I's six, evaluated on all 20 fields. It measures how much of the shipped energy
# policy's held-out failures comes from the training split. Not shipped; its card says what it reaches.
BROAD_FIELDS := $(foreach s,S04 S08 S12,$(foreach d,D000 D090 D180 D270,$(d)-$(s)))
BROAD_DEST := assets/policies/ablations/energy-broad
train-broad: build/.venv-stamp pyext build
	$(TRAIN_PY) -m teevtol_train.train_shipped --recipe paper --budget-s 780 --strategies energy --expert-only \
		--train-fields $(BROAD_FIELDS) --winds-dir ../assets/winds --od ../assets/od/helsinki.json \
		--runs ../runs/broad --dest ../$(BROAD_DEST)
	$(TEEVTOL) eval --policy $(BROAD_DEST)/energy.onnx --wind $(EVAL_WINDS) \
		--od assets/od/helsinki.json --greedy --out $(BROAD_DEST)/eval
	cd pipeline && ../$(PY) -m teevtol_train.policy_card --eval ../$(BROAD_DEST)/eval/eval.json --population none \
		--policies ../$(BROAD_DEST) --title "energy trained on 12 fields (all directions, 4-12 m/s)"
