# winds stage targets (owned by the winds stage).
# `make cases`  writes openfoam_cases/ (shared mesh case + one case per condition)
# `make winds`  meshes once, solves all 20 conditions (2 at once), writes assets/winds/*.h5 (resumable)
# `make winds-unseen` solves the five unseen-direction conditions (not among the 20 the policies
#                   see) on the same mesh, preset and grid: assets/winds/D030-S14.h5, D225-S18.h5,
#                   D045-S10.h5, D135-S10.h5, D315-S10.h5
# `make winds-metadata` rewrites the metadata of the shipped assets (CF grid mapping with the city's
#                   lon/lat, inflow, blockage, margins, measured mesh uncertainty) without solving;
#                   refuses an asset whose inputs differ; the arrays stay bit for bit
# `make winds-tiny` the same end to end on the tiny preset for two conditions (what CI exercises)
WIND_PRESET ?= coarse
WIND_JOBS ?= 2
WIND_NP ?= 1
CITY_OBJ ?= assets/city/helsinki.obj
CITY_GRID ?= assets/city/helsinki.grid.json
MESH_UNCERTAINTY ?= openfoam_cases/mesh_uncertainty.json
WIND_ARGS = --obj $(CITY_OBJ) --grid $(CITY_GRID) --preset $(WIND_PRESET)
# Recorded in every asset the wind targets write (the measured mesh uncertainty of this preset).
WIND_META = --mesh-uncertainty $(MESH_UNCERTAINTY)

BENCH_TARGETS += bench-foam-parse bench-wind-compress

comma := ,
empty :=
space := $(empty) $(empty)
UNSEEN_CONDITIONS := D030-S14,D225-S18,D045-S10,D135-S10,D315-S10

.PHONY: cases winds winds-metadata winds-unseen winds-tiny winds-slurm wind-plots bench-foam-parse bench-wind-compress

cases: build
	$(TEEVTOL) cases $(WIND_ARGS) --np $(WIND_NP)

winds: build
	nice -n 5 $(TEEVTOL) winds $(WIND_ARGS) $(WIND_META) --jobs $(WIND_JOBS) --np $(WIND_NP)
	$(MAKE) wind-plots

winds-metadata: build
	$(TEEVTOL) winds $(WIND_ARGS) $(WIND_META) --refresh-metadata --conditions $(subst $(space),$(comma),$(basename $(notdir $(wildcard assets/winds/*.h5))))

winds-unseen: build
	nice -n 5 $(TEEVTOL) winds $(WIND_ARGS) $(WIND_META) --conditions $(UNSEEN_CONDITIONS) --jobs $(WIND_JOBS) --np $(WIND_NP)
	$(PY) pipeline/plots/wind_fields.py $(foreach c,$(subst $(comma), ,$(UNSEEN_CONDITIONS)),assets/winds/$(c).h5) --out assets/winds/png
	$(PY) pipeline/plots/wind_residuals.py openfoam_cases --conditions $(UNSEEN_CONDITIONS) --out assets/winds/png

winds-tiny: build
	$(TEEVTOL) winds --obj $(CITY_OBJ) --grid $(CITY_GRID) --preset tiny --cases build/winds-tiny/cases \
	  --out build/winds-tiny/assets --conditions D000-S04,D090-S04 --jobs 2

winds-slurm: build
	$(TEEVTOL) winds $(WIND_ARGS) --np 8 --slurm build/teevtol-winds.sbatch

wind-plots: build/.venv-stamp
	$(PY) pipeline/plots/wind_fields.py assets/winds --out assets/winds/png
	$(PY) pipeline/plots/wind_residuals.py openfoam_cases --out assets/winds/png

# Rust reader vs Python's fluidfoam on the same 1M-cell files, in one run.
bench-foam-parse: build build/.venv-stamp
	$(CARGO) bench --bench foam_parse

# Filters on the real shipped fields (needs assets/winds/*.h5).
bench-wind-compress: build build/.venv-stamp
	$(CARGO) bench --bench wind_compress
