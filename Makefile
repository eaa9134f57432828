# The README's two commands, `make demo` and `make test`, plus the developer targets.
# Everything real lives in CMake; this file only sequences deps → configure → build → run.

PRESET   ?= default
BUILD    := build/$(PRESET)
DURATION ?= 0
JOBS     ?= $(shell nproc)
# CI builds with -Werror; developers get the same warnings without the hard stop.
WERROR   := $(if $(CI),ON,OFF)

.PHONY: all deps configure build test test-default test-tsan test-asan demo demo-trials bench accuracy install clean help \
	cube cube-deps test-gpiod2 test-arm64 packages

all: build

help:
	@echo "make demo [DURATION=S]  run cubed on the simulated cube and watch it with cubestat"
	@echo "make test               build and run the whole test suite (default build, TSan and ASan runs)"
	@echo "make demo-trials [RUNS=10]  RUNS x make demo DURATION=30, idle and under stress-ng: how often it balances"
	@echo "make bench              shared-memory and latency benchmarks"
	@echo "make accuracy           estimator accuracy against the simulator's ground truth"
	@echo "make install [PREFIX=/usr/local] [DESTDIR=]  binaries, config, systemd units, cubed::shm package"
	@echo "make cube               the cube's platform: libgpiod 2 backend, arm64 tests under qemu, .deb packages"
	@echo "make packages           cubed and cubed-dev .deb for amd64 and arm64, checked (build/package*/packages)"

deps:
	@scripts/install-deps.sh

configure: deps
	@cmake --preset $(PRESET) -DCUBED_WERROR=$(WERROR) >/dev/null

build: configure
	cmake --build --preset $(PRESET) -j $(JOBS)

# The whole suite on the default build, then the concurrency tests again under ThreadSanitizer
# and the readers' fuzz test under AddressSanitizer (+UBSan).
test: test-default test-tsan test-asan

test-default:
	@$(MAKE) --no-print-directory build PRESET=default
	ctest --preset default -j $(JOBS) --output-on-failure

test-tsan:
	@$(MAKE) --no-print-directory configure PRESET=tsan
	cmake --build --preset tsan -j $(JOBS) --target cubed_concurrency_tests
	ctest --preset tsan --output-on-failure

test-asan:
	@$(MAKE) --no-print-directory configure PRESET=asan
	cmake --build --preset asan -j $(JOBS) --target cubed_fuzz_tests
	ctest --preset asan -L fuzz --output-on-failure

demo: build
	@scripts/demo.sh $(BUILD) $(DURATION)

# A benchmark of the closed loop: RUNS x `make demo DURATION=30`, idle and under stress-ng.
RUNS ?= 10
demo-trials: build
	@scripts/demo-trials.sh $(BUILD) $(RUNS) $(if $(filter 0,$(DURATION)),30,$(DURATION))

bench: build
	@scripts/bench.sh $(BUILD)

accuracy: build
	@scripts/accuracy.sh $(BUILD)

# PREFIX as for any CMake project; DESTDIR (staging) is passed through the environment.
PREFIX ?= /usr/local
install: build
	DESTDIR=$(DESTDIR) cmake --install $(BUILD) --prefix $(PREFIX)

# --- The cube's platform (CI runs `make cube` after `make test`).
cube: test-gpiod2 test-arm64 packages

cube-deps: deps
	@scripts/install-cube-deps.sh

# The libgpiod 2 backend, built against bookworm-backports' libgpiod 2.1 unpacked into
# build/deps (the system keeps its 1.6), and its tests against the v2 double.
GPIOD2_TARGETS := cubed cube-balancer cubed_gpiod_tests
test-gpiod2: deps
	@scripts/fetch-libgpiod2.sh
	@cmake --preset gpiod2 -DCUBED_WERROR=$(WERROR) >/dev/null
	cmake --build --preset gpiod2 -j $(JOBS) --target $(GPIOD2_TARGETS)
	ctest --preset gpiod2
	build/gpiod2/service/loop/cubed --version

# The cross build for the cube (aarch64), its unit tests run as aarch64 binaries under qemu-user.
test-arm64: cube-deps
	@cmake --preset arm64 -DCUBED_WERROR=$(WERROR) >/dev/null
	cmake --build --preset arm64 -j $(JOBS)
	@scripts/test-arm64.sh

# The packages: amd64 from a production build (no test toolchain: the path an operator's own
# build takes), arm64 from the cross build whose binaries test-arm64 ran under qemu (preset
# package-arm64 is the production-only equivalent). Then both are checked as installed.
packages: cube-deps
	@cmake --preset package -DCUBED_WERROR=$(WERROR) >/dev/null
	cmake --build --preset package -j $(JOBS)
	@cmake --preset arm64 -DCUBED_WERROR=$(WERROR) >/dev/null
	cmake --build --preset arm64 -j $(JOBS)
	@for b in build/package build/arm64; do \
	  (cd $$b && cpack -G DEB >cpack.log 2>&1) || { cat $$b/cpack.log; exit 1; }; \
	done
	tests/package/check_packages.sh build/package/packages amd64 build/package/check
	tests/package/check_packages.sh build/arm64/packages arm64 build/arm64/check
	@ls -l build/package/packages/*.deb build/arm64/packages/*.deb

clean:
	rm -rf build
