# Handsight — the two commands a user needs: `make demo` and `make test`.
# Both install missing Debian packages (scripts/ensure-deps), configure, build and run.
BUILD ?= build
JOBS ?= $(shell nproc 2>/dev/null || echo 2)
CMAKE_FLAGS ?= -DCMAKE_BUILD_TYPE=Release -DHANDSIGHT_WERROR=OFF
# ccache rewrites paths under the checkout, so a fresh clone elsewhere reuses the cache.
export CCACHE_BASEDIR := $(CURDIR)

.PHONY: all deps configure build demo test bench fuzz check-sanitize clean FORCE

all: build

deps:
	@scripts/ensure-deps

# The CMAKE_FLAGS the build folder was configured with: other flags (CI's -Werror, a Debug
# build) configure it again instead of being ignored.
$(BUILD)/cmake-flags: FORCE
	@mkdir -p $(BUILD); [ "$$(cat $@ 2>/dev/null)" = '$(CMAKE_FLAGS)' ] || echo '$(CMAKE_FLAGS)' > $@

$(BUILD)/build.ninja: CMakeLists.txt $(BUILD)/cmake-flags | deps
	cmake -S . -B $(BUILD) -G Ninja $(CMAKE_FLAGS)
	@touch $@

configure: deps $(BUILD)/build.ninja

build: configure
	cmake --build $(BUILD) -j $(JOBS)

demo: build
	$(BUILD)/handsight demo --out out

test: build
	cd $(BUILD) && ctest --output-on-failure -j $(JOBS) --timeout 600

bench: build
	$(BUILD)/handsight bench all --json out/bench.json
	@for b in $(BUILD)/bench_*; do [ -x "$$b" ] && "$$b" --benchmark_min_time=0.2 || true; done

# libFuzzer targets (fuzz/*.cpp) built by clang with ASan + UBSan in build-fuzz/, each run for
# FUZZ_SECONDS on its seed corpus (fuzz/corpus/NAME); FUZZ_TARGETS="palette grammar" picks some.
FUZZ_SECONDS ?= 60
FUZZ_TARGETS ?=
FUZZ_BUILD ?= build-fuzz
fuzz: deps
	cmake -S . -B $(FUZZ_BUILD) -G Ninja -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_BUILD_TYPE=Release -DHANDSIGHT_FUZZ=ON
	cmake --build $(FUZZ_BUILD) -j $(JOBS) --target fuzzers
	scripts/run-fuzzers $(FUZZ_BUILD) $(FUZZ_SECONDS) $(FUZZ_TARGETS)

# The library and every test under AddressSanitizer + UndefinedBehaviorSanitizer (gcc) in
# build-asan/, then the pipeline, sink and studio tests (labels core, io, studio) under
# ThreadSanitizer in build-tsan/. Benches are left out of both. ASAN_EXCLUDE: tests left out
# by name under ASan (empty: every test runs).
ASAN_BUILD ?= build-asan
TSAN_BUILD ?= build-tsan
ASAN_EXCLUDE ?=
TSAN_LABELS ?= ^(core|io|studio)$$
SANITIZE_FLAGS ?= -DCMAKE_BUILD_TYPE=Release -DHANDSIGHT_BENCHES=OFF
check-sanitize: deps
	cmake -S . -B $(ASAN_BUILD) -G Ninja $(SANITIZE_FLAGS) -DHANDSIGHT_SANITIZE=address,undefined
	cmake --build $(ASAN_BUILD) -j $(JOBS)
	cd $(ASAN_BUILD) && ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1 \
	  ctest --output-on-failure -j $(JOBS) --timeout 1800 $(if $(ASAN_EXCLUDE),-E '$(ASAN_EXCLUDE)')
	cmake -S . -B $(TSAN_BUILD) -G Ninja $(SANITIZE_FLAGS) -DHANDSIGHT_SANITIZE=thread
	cmake --build $(TSAN_BUILD) -j $(JOBS) --target test_core test_io test_studio
	cd $(TSAN_BUILD) && TSAN_OPTIONS=halt_on_error=1:second_deadlock_stack=1 \
	  ctest --output-on-failure -j $(JOBS) --timeout 1800 -L '$(TSAN_LABELS)'

clean:
	rm -rf $(BUILD) out
