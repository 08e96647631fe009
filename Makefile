# The two commands a user needs: `make demo` and `make test`. Everything else is for developers.
BUILD ?= build
JOBS ?= $(shell nproc)
CMAKE_FLAGS ?=

.PHONY: deps build demo test test-cluster test-sanitize bench evaluate fuzz clean format

deps:
	@./scripts/install-deps.sh

build: deps
	@cmake -S . -B $(BUILD) -DCMAKE_BUILD_TYPE=Release $(CMAKE_FLAGS) >/dev/null
	@cmake --build $(BUILD) -j $(JOBS)

demo: build
	@./scripts/demo.sh $(BUILD)/gcmap

test: build
	@cd $(BUILD) && ctest --output-on-failure -j $(JOBS)

# Only the SLURM workflow test (also part of `make test`): a one-node cluster started and stopped by the test; root.
test-cluster: build
	@cd $(BUILD) && ctest --output-on-failure -R '^slurm_workflow$$'

test-sanitize: deps
	@cmake -S . -B build-asan -DCMAKE_BUILD_TYPE=RelWithDebInfo -DGCMAP_SANITIZE=ON >/dev/null
	@cmake --build build-asan -j $(JOBS)
	@cd build-asan && ASAN_OPTIONS=detect_leaks=1 LSAN_OPTIONS=suppressions=$(CURDIR)/fuzz/lsan.supp UBSAN_OPTIONS=print_stacktrace=1 ctest --output-on-failure -j $(JOBS)

bench: deps
	@GCMAP_WITH_BENCH=1 ./scripts/install-deps.sh
	@cmake -S . -B build-bench -DCMAKE_BUILD_TYPE=Release -DGCMAP_BUILD_BENCH=ON -DGCMAP_BUILD_TESTS=OFF >/dev/null
	@cmake --build build-bench -j $(JOBS)
	@./scripts/bench.sh build-bench

# Registration tables of docs/register.md (real pair and generated pairs by number of flips).
evaluate: build
	@./scripts/evaluate.sh $(BUILD)

# Each parser gets FUZZ_RUNS executions (default one million) from small seeds, inputs capped at 4 KB.
FUZZ_RUNS ?= 1000000
# Executions per parser from the real-size seeds (phase 2 of scripts/fuzz.sh).
FUZZ_REAL_RUNS ?= 10000
fuzz: deps
	@GCMAP_WITH_FUZZ=1 ./scripts/install-deps.sh
	@CC=clang CXX=clang++ cmake -S . -B build-fuzz -DCMAKE_BUILD_TYPE=RelWithDebInfo -DGCMAP_BUILD_FUZZ=ON -DGCMAP_BUILD_TESTS=OFF >/dev/null
	@cmake --build build-fuzz -j $(JOBS)
	@./scripts/fuzz.sh build-fuzz $(FUZZ_RUNS) $(FUZZ_REAL_RUNS)

format:
	@clang-format -i $$(git ls-files '*.hpp' '*.cpp')

clean:
	rm -rf $(BUILD) build-asan build-bench build-fuzz
