# supertwist: the two commands a new user needs are `make run` and `make test`.
# Both install the Debian packages they need first (scripts/install-deps.sh, idempotent).
BUILD_DIR ?= build
BUILD_TYPE ?= Release
JOBS ?= $(shell nproc)
OUT ?= out/paper
CMAKE_FLAGS ?=

.PHONY: all deps configure build run test bench install clean

all: build

deps:
	@./scripts/install-deps.sh mpi node

configure: deps
	@cmake -S . -B $(BUILD_DIR) -G Ninja -DCMAKE_BUILD_TYPE=$(BUILD_TYPE) $(CMAKE_FLAGS) > /dev/null

build: configure
	@cmake --build $(BUILD_DIR) -j $(JOBS)

# The main job: the paper's four flights and Table I, measured beside the paper's numbers.
run: build
	@./$(BUILD_DIR)/apps/supertwist paper --out $(OUT)

test: build
	@cd $(BUILD_DIR) && ctest --output-on-failure -j $(JOBS)

bench: build
	@./$(BUILD_DIR)/bench/supertwist_bench --benchmark_repetitions=5 --benchmark_report_aggregates_only=true

install: build
	@cmake --install $(BUILD_DIR) --prefix $(or $(PREFIX),/usr/local)

clean:
	@rm -rf $(BUILD_DIR)
