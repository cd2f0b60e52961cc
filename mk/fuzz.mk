# Fuzzing of the readers (issue 11), on the stable toolchain. Not part of
# `make test` (CI's time budget): `make fuzz` runs each target FUZZ_SECONDS
# (default 600) one after the other at low priority, from fuzz/seeds plus the
# growing fuzz/corpus, with the target's dictionary, and prints execs and
# coverage per target from libFuzzer's final stats. A crash stops the run and
# leaves its input under fuzz/artifacts/<target>/ (make it a regression test).
FUZZ_SECONDS ?= 600
FUZZ_TARGETS ?= foam_field foam_polymesh city_obj od_json wind_asset
FUZZ_FLAGS ?= -timeout=10 -malloc_limit_mb=512 -rss_limit_mb=2048 -print_final_stats=1

.PHONY: fuzz fuzz-build

build/.cargo-fuzz-stamp:
	@mkdir -p build
	command -v cargo-fuzz >/dev/null || cargo install cargo-fuzz --locked
	@touch $@

fuzz-build: build/.apt-stamp build/.cargo-fuzz-stamp
	cd fuzz && RUSTC_BOOTSTRAP=1 nice -n 15 cargo fuzz build

fuzz: fuzz-build
	@mkdir -p fuzz/logs
	@set -e; for t in $(FUZZ_TARGETS); do \
	  mkdir -p fuzz/corpus/$$t fuzz/artifacts/$$t; \
	  case $$t in foam_*) d=-dict=dict/foam.dict;; city_obj) d=-dict=dict/obj.dict;; od_json) d=-dict=dict/json.dict;; *) d=;; esac; \
	  echo "fuzz $$t for $(FUZZ_SECONDS) s (log: fuzz/logs/$$t.log)"; \
	  (cd fuzz && RUSTC_BOOTSTRAP=1 nice -n 15 cargo fuzz run $$t corpus/$$t seeds/$$t -- \
	    $$d -max_total_time=$(FUZZ_SECONDS) -artifact_prefix=artifacts/$$t/ $(FUZZ_FLAGS)) \
	    > fuzz/logs/$$t.log 2>&1 || { tail -40 fuzz/logs/$$t.log; exit 1; }; \
	  grep -E "^stat::number_of_executed_units|^stat::average_exec_per_sec|DONE" fuzz/logs/$$t.log | tr '\n' ' '; echo; \
	done
