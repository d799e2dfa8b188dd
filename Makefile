# Thin wrapper for the README's two commands. Each installs what is missing (Debian packages), configures,
# builds and runs. BUILD selects the build folder; JOBS the parallel build jobs.
BUILD ?= build
JOBS ?= $(shell nproc)
CMAKE_FLAGS ?= -DCMAKE_BUILD_TYPE=Release

.PHONY: deps configure build main test sanitize clean

deps:
	scripts/install-deps

configure: deps
	cmake -S . -B $(BUILD) -G Ninja $(CMAKE_FLAGS)

build: configure
	cmake --build $(BUILD) -j $(JOBS)

# The main job: the CI validation tier and its report (see README).
main: build
	scripts/main-job $(BUILD)

# All tests (unit tests and the validation-ci tier), through ctest.
test: build
	ctest --test-dir $(BUILD) --output-on-failure -j 2

# Unit tests under AddressSanitizer and UndefinedBehaviorSanitizer, in their own build folder.
sanitize: deps
	cmake -S . -B build-asan -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCRUSHBENCH_SANITIZE=ON \
	  -DCRUSHBENCH_BENCHMARKS=OFF
	cmake --build build-asan -j $(JOBS)
	ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
	  ctest --test-dir build-asan --output-on-failure -j 2 -L unit

clean:
	rm -rf $(BUILD) build-asan
