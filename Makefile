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

# One clang build in build-fuzz/ serves both the fuzzers and the AddressSanitizer +
# UndefinedBehaviorSanitizer test run: the library, the tests and the libFuzzer targets
# (fuzz/*.cpp) all compiled with -fsanitize=address,undefined (plus libFuzzer's coverage
# instrumentation), benches left out. One build instead of two keeps CI's time down.
FUZZ_SECONDS ?= 60
FUZZ_TARGETS ?=
FUZZ_BUILD ?= build-fuzz
FUZZ_FLAGS ?= -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_BUILD_TYPE=Release -DHANDSIGHT_FUZZ=ON -DHANDSIGHT_BENCHES=OFF
$(FUZZ_BUILD)/build.ninja: CMakeLists.txt | deps
	cmake -S . -B $(FUZZ_BUILD) -G Ninja $(FUZZ_FLAGS)
	@touch $@

# make fuzz: every target for FUZZ_SECONDS on its seed corpus (fuzz/corpus/NAME), JOBS at a time;
# FUZZ_TARGETS="palette grammar" picks some.
fuzz: $(FUZZ_BUILD)/build.ninja
	cmake --build $(FUZZ_BUILD) -j $(JOBS) --target fuzzers
	scripts/run-fuzzers $(FUZZ_BUILD) $(FUZZ_SECONDS) $(FUZZ_TARGETS)

# make check-sanitize: (1) every test under ASan + UBSan in build-fuzz/ (ASAN_EXCLUDE: tests left
# out by name; empty = every test), (2) every fuzz target for SANITIZE_FUZZ_SECONDS (CI's short
# budget), (3) the pipeline, sink and studio tests (labels core, io, studio) under ThreadSanitizer
# in build-tsan/; between (1) and (2), the simulator's frames from this clang build and from
# make test's GCC build compared byte for byte (scripts/compare-sim-builds). `make test` stays
# the fast path; .ci/run calls both.
TSAN_BUILD ?= build-tsan
# Left out under ASan: `install` (it links a user's program, built without -fsanitize, against
# the installed library, which holds ASan's instrumentation) and `studio_browser` (its page waits
# are real time, 20 s for a mocap take, and the ASan build runs the apps 5-10 times slower); both
# run in `make test`.
ASAN_EXCLUDE ?= ^(install|studio_browser)$$
SANITIZE_FUZZ_SECONDS ?= 60
TSAN_LABELS ?= ^(core|io|studio)$$
# studio_browser (label studio) needs the CLI and the page's node modules, not built here.
TSAN_EXCLUDE ?= ^studio_browser$$
TSAN_FLAGS ?= -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_BUILD_TYPE=Release -DCMAKE_CXX_FLAGS_RELEASE=-O1 \
  -DHANDSIGHT_BENCHES=OFF -DHANDSIGHT_SANITIZE=thread
check-sanitize: $(FUZZ_BUILD)/build.ninja
	cmake --build $(FUZZ_BUILD) -j $(JOBS)
	cd $(FUZZ_BUILD) && ASAN_OPTIONS=detect_leaks=1:abort_on_error=1:allocator_may_return_null=1 \
	  UBSAN_OPTIONS=print_stacktrace=1 \
	  ctest --output-on-failure -j $(JOBS) --timeout 1800 $(if $(ASAN_EXCLUDE),-E '$(ASAN_EXCLUDE)')
	@if [ -f $(BUILD)/build.ninja ]; then cmake --build $(BUILD) -j $(JOBS) --target handsight && \
	  scripts/compare-sim-builds $(BUILD) $(FUZZ_BUILD); \
	  else echo "check-sanitize: no $(BUILD)/handsight (make test builds it): the simulator's GCC/clang comparison skipped"; fi
	scripts/run-fuzzers $(FUZZ_BUILD) $(SANITIZE_FUZZ_SECONDS)
	cmake -S . -B $(TSAN_BUILD) -G Ninja $(TSAN_FLAGS)
	cmake --build $(TSAN_BUILD) -j $(JOBS) --target test_core test_io test_studio
	cd $(TSAN_BUILD) && TSAN_OPTIONS=halt_on_error=1:second_deadlock_stack=1:suppressions=$(CURDIR)/scripts/tsan.supp \
	  ctest --output-on-failure -j $(JOBS) --timeout 1800 -L '$(TSAN_LABELS)' $(if $(TSAN_EXCLUDE),-E '$(TSAN_EXCLUDE)')

clean:
	rm -rf $(BUILD) out
