# The two entry points of the README. Both install what is missing first.
BUILD ?= build
JOBS ?= $(shell nproc)
BUILD_TYPE ?= RelWithDebInfo

.PHONY: deps build demo test bench clean format

deps:
	@bash scripts/install-deps.sh

build: deps
	@cmake -S . -B $(BUILD) -DCMAKE_BUILD_TYPE=$(BUILD_TYPE) > /dev/null
	@cmake --build $(BUILD) -j $(JOBS)

demo: build
	@mkdir -p out
	$(BUILD)/bin/afterglow run --output out/demo.png --timings

test: build
	@cd $(BUILD) && ctest --output-on-failure -j $(JOBS)

# Speed against error at 1920x1080 on the current device; regenerates docs/performance.md.
bench: build
	@bash scripts/install-deps.sh --bench
	$(BUILD)/bin/afterglow-bench --csv $(BUILD)/bench.csv
	/usr/bin/python3 scripts/plot_performance.py $(BUILD)/bench.csv docs/performance.md docs/images/performance.png

format:
	@clang-format -i $$(git ls-files '*.cpp' '*.h')

clean:
	rm -rf $(BUILD) out
