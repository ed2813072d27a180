# supertwist: the two commands a new user needs are `make run` and `make test`.
# Both install the Debian packages they need first (scripts/install-deps.sh, idempotent), each only
# what it needs: `run` the build's packages, `test` also Node.js for the MAVLink interop test.
BUILD_DIR ?= build
BUILD_TYPE ?= Release
JOBS ?= $(shell nproc)
OUT ?= out/paper
CMAKE_FLAGS ?=
FUZZ_SECONDS ?= 60

.PHONY: all deps test-deps lint-deps configure build run test bench bench-campaign install clean fuzz sanitize lint \
        format format-check

all: build

deps:
	@./scripts/install-deps.sh mpi

test-deps:
	@./scripts/install-deps.sh mpi node

lint-deps:
	@./scripts/install-deps.sh lint

# CMake's warnings and errors show (e.g. a missing MPI); its routine status lines do not.
configure: deps
	@cmake -S . -B $(BUILD_DIR) -G Ninja -DCMAKE_BUILD_TYPE=$(BUILD_TYPE) --log-level=NOTICE $(CMAKE_FLAGS)

build: configure
	@cmake --build $(BUILD_DIR) -j $(JOBS)

# The main job: the paper's four flights and Table I, measured beside the paper's numbers.
run: build
	@./$(BUILD_DIR)/apps/supertwist paper --out $(OUT)

test: test-deps build
	@cd $(BUILD_DIR) && ctest --output-on-failure -j $(JOBS) -LE soak

bench: build
	@./$(BUILD_DIR)/bench/supertwist_bench --benchmark_repetitions=5 --benchmark_report_aggregates_only=true

# Campaign time per run and peak RSS against the number of runs (CAMPAIGN_SIZES short flights each).
CAMPAIGN_SIZES ?= 1000 10000
bench-campaign: build
	@/usr/bin/python3 bench/campaign_scaling.py ./$(BUILD_DIR)/apps/supertwist $(CAMPAIGN_SIZES)

install: build
	@cmake --install $(BUILD_DIR) --prefix $(or $(PREFIX),/usr/local)

# ---- Reliability: README "What we test and what it survives" ----
# Fuzzers (libFuzzer, clang, ASan + UBSan), FUZZ_SECONDS each, from the seed corpora in fuzz/corpus.
fuzz:
	@./scripts/install-deps.sh fuzz
	@cmake -S . -B build-fuzz -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_CXX_COMPILER=clang++ \
	  -DSUPERTWIST_FUZZ=ON -DSUPERTWIST_BUILD_BENCHMARKS=OFF -DSUPERTWIST_BUILD_PYTHON=OFF \
	  -DSUPERTWIST_WITH_MPI=OFF --log-level=NOTICE
	@cmake --build build-fuzz -j $(JOBS) --target fuzzers
	@./fuzz/run.sh build-fuzz $(FUZZ_SECONDS)

# The whole ctest suite built with ASan + UBSan; the first report fails the run. The real-time
# loopback tests (labels realtime, soak) are left out: they assert wall-clock deadlines, which an
# instrumented build does not keep; their logic runs under ASan in bridge_test (manual clock).
# Full unwinding on malloc lets LSan see through OpenMPI's frames (scripts/sanitizer/lsan.supp).
SANITIZE_ENV = ASAN_OPTIONS=abort_on_error=1:detect_leaks=1:strict_string_checks=1:detect_stack_use_after_return=1 \
  UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1 \
  LSAN_OPTIONS=suppressions=$(CURDIR)/scripts/sanitizer/lsan.supp:fast_unwind_on_malloc=0
sanitize: test-deps
	@cmake -S . -B build-asan -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DSUPERTWIST_SANITIZE=address,undefined \
	  -DSUPERTWIST_BUILD_BENCHMARKS=OFF --log-level=NOTICE $(CMAKE_FLAGS)
	@cmake --build build-asan -j $(JOBS)
	@cd build-asan && $(SANITIZE_ENV) ctest --output-on-failure -j $(JOBS) -LE "realtime|soak"

# clang-tidy (.clang-tidy) and cppcheck over lib/; any finding fails.
lint: lint-deps
	@./scripts/lint.sh build-lint $(JOBS)

# clang-format (.clang-format) over every C++ file: `format` rewrites, `format-check` only reports.
format: lint-deps
	@./scripts/format.sh

format-check: lint-deps
	@./scripts/format.sh --check

# Every build folder the targets above make.
clean:
	@rm -rf $(BUILD_DIR) build-asan build-fuzz build-lint build-lint.configure.log
