# Handsight — the two commands a user needs: `make demo` and `make test`.
# Both install missing Debian packages (scripts/ensure-deps), configure, build and run.
BUILD ?= build
JOBS ?= $(shell nproc 2>/dev/null || echo 2)
CMAKE_FLAGS ?= -DCMAKE_BUILD_TYPE=Release -DHANDSIGHT_WERROR=OFF
# ccache rewrites paths under the checkout, so a fresh clone elsewhere reuses the cache.
export CCACHE_BASEDIR := $(CURDIR)

.PHONY: all deps configure build demo test bench clean FORCE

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

clean:
	rm -rf $(BUILD) out
