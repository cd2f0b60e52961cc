# train stage targets (owned by the train stage).
#
# make train            energy, time, all on the training fields -> assets/policies/{energy,time,all}.onnx
#                       (+ assets/policies/<strategy>/{args.json,progress.csv,eval.csv,curves.png,summary.json})
# make train-ablations  ours w/o stage training and vanilla PPO (energy), for the paper's training figure
# TRAIN_BUDGET_S / ABLATION_BUDGET_S: seconds of training per run (time-boxed; 2 cores).

# The shipped policies: 780 s per strategy; for energy a second 780 s run warm-started from Dijkstra
# demonstrations (teevtol_train.expert), the better of the two shipped. ENERGY_PHASE2_S > 0 adds the
# older γ = 0.999 second phase of the plain energy run.
TRAIN_BUDGET_S ?= 780
ENERGY_PHASE2_S ?= 0
ABLATION_BUDGET_S ?= 330
TRAIN_PY := cd pipeline && ../$(PY)

.PHONY: train train-ablations train-figure

train: build/.venv-stamp pyext
	$(TRAIN_PY) -m teevtol_train.train_shipped --budget-s $(TRAIN_BUDGET_S) --energy-phase2-s $(ENERGY_PHASE2_S) \
		--winds-dir ../assets/winds --od ../assets/od/helsinki.json --runs ../runs/train --dest ../assets/policies

train-ablations: build/.venv-stamp pyext
	$(TRAIN_PY) -m teevtol_train.train_shipped --only-ablations --ablation-budget-s $(ABLATION_BUDGET_S) \
		--winds-dir ../assets/winds --od ../assets/od/helsinki.json --runs ../runs/train

# The paper's training figure: PPO from scratch (the shipped energy run, or its archived copy when
# the demonstration-warm-started run was shipped) and the two ablations.
OURS_RUN = $(if $(wildcard assets/policies/ablations/energy/progress.csv),assets/policies/ablations/energy,assets/policies/energy)
train-figure:
	$(PY) pipeline/plots/train_curves.py --paper results/figures/training.png \
		$(OURS_RUN) assets/policies/ablations/energy-nostage assets/policies/ablations/energy-vanilla
