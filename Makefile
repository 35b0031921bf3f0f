# The two entry points of the README. Both install what is missing first.
BUILD ?= build
JOBS ?= $(shell nproc)
BUILD_TYPE ?= RelWithDebInfo

.PHONY: deps build demo test test-sanitize bench clean format

deps:
	@bash scripts/install-deps.sh

# With ccache (installed by deps), paths are hashed relative to the checkout, so the
# package test that add_subdirectory()s afterglow (tests/embed) reuses this build's objects
# instead of compiling the engine a second time.
LAUNCHER ?= $(if $(shell command -v ccache),env;CCACHE_BASEDIR=$(CURDIR);CCACHE_NOHASHDIR=true;ccache)

build: deps
	@cmake -S . -B $(BUILD) -DCMAKE_BUILD_TYPE=$(BUILD_TYPE) \
		-DCMAKE_CXX_COMPILER_LAUNCHER="$(LAUNCHER)" -DCMAKE_C_COMPILER_LAUNCHER="$(LAUNCHER)" > /dev/null
	@cmake --build $(BUILD) -j $(JOBS)

demo: build
	@mkdir -p out
	$(BUILD)/bin/afterglow run --output out/demo.png --timings

test: build
	@cd $(BUILD) && ctest --output-on-failure -j $(JOBS)

# The unit tests built with AddressSanitizer + UndefinedBehaviorSanitizer (any report fails
# the test). A bounded subset: the suites that read hostile input and plan graphs on the
# CPU (configs, EXR/PNG/.cube/glTF/camera readers, compiler, verifier, the fuzz replays),
# where the sanitizers find what the normal build cannot; the GPU image tests run on
# lavapipe, which is not instrumented, and would add ~10 minutes of CI for little.
# SANITIZE_TESTS overrides the ctest -R pattern ('.' for all). -O1 -g1 (line tables for the
# reports' stacks) keeps this second build cheap enough for CI.
SAN_BUILD ?= build-sanitize
SANITIZE_TESTS ?= ^(Config|ConfigErrors|ConfigHostile|ConfigFuzz|Cube|Io|IoFiles|IoTestFrame|Gltf|CameraFile|Compiler|Verifier|Hostile|CliValues|DeviceFit|InputFuzz|Ciede2000|Ssim|Flip|CompareCli|ChunkValues|DevicePick|MemoryBudgetEnvironment)[A-Za-z]*\.
test-sanitize: deps
	@cmake -S . -B $(SAN_BUILD) -DCMAKE_BUILD_TYPE=Sanitize -DAFTERGLOW_SANITIZE=ON \
		-DCMAKE_CXX_FLAGS_SANITIZE="-O1 -g1" -DCMAKE_C_FLAGS_SANITIZE="-O1 -g1" \
		-DCMAKE_CXX_FLAGS="-fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer" \
		> /dev/null
	@cmake --build $(SAN_BUILD) -j $(JOBS) --target afterglow_tests
	@# Leak checking is on: the driver and the layers stay loaded to the end in this build
	@# (engine/vk/context.cpp, keep_vulkan_libraries), so lsan.supp can name what they keep.
	@cd $(SAN_BUILD) && ASAN_OPTIONS=abort_on_error=1 \
		LSAN_OPTIONS=suppressions=$(CURDIR)/tests/support/lsan.supp \
		UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
		ctest --output-on-failure -j $(JOBS) -LE fuzz -R '$(SANITIZE_TESTS)'

# Speed against error at 1920x1080 on the current device; regenerates docs/performance.md.
bench: build
	@bash scripts/install-deps.sh --bench
	$(BUILD)/bin/afterglow-bench --csv $(BUILD)/bench.csv
	/usr/bin/python3 scripts/plot_performance.py $(BUILD)/bench.csv docs/performance.md docs/images/performance.png
	$(BUILD)/bin/afterglow-bench --embedding --runs 5 --md docs/performance.md

format:
	@clang-format -i $$(git ls-files '*.cpp' '*.h')

clean:
	rm -rf $(BUILD) out
