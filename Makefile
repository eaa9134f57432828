# The README's two commands, `make demo` and `make test`, plus the developer targets.
# Everything real lives in CMake; this file only sequences deps → configure → build → run.

PRESET   ?= default
BUILD    := build/$(PRESET)
DURATION ?= 0
JOBS     ?= $(shell nproc)
# CI builds with -Werror; developers get the same warnings without the hard stop.
WERROR   := $(if $(CI),ON,OFF)

.PHONY: all deps configure build test test-default test-tsan test-asan demo demo-trials bench accuracy install clean help \
	cube cube-deps test-gpiod2 test-arm64 packages packages-native test-trixie trixie trixie-packages

all: build

help:
	@echo "make demo [DURATION=S]  run cubed on the simulated cube and watch it with cubestat"
	@echo "make test               build and run the whole test suite (default build, TSan and ASan runs)"
	@echo "make demo-trials [RUNS=10]  RUNS x make demo DURATION=30, idle and under stress-ng: how often it balances"
	@echo "make bench              shared-memory and latency benchmarks"
	@echo "make accuracy           estimator accuracy against the simulator's ground truth"
	@echo "make install [PREFIX=/usr/local] [DESTDIR=]  binaries, config, systemd units, cubed::shm package"
	@echo "make cube               the cube's platform: libgpiod 2 backend, arm64 tests under qemu, .deb packages"
	@echo "make packages           cubed and cubed-dev .deb for amd64 and arm64, bookworm and trixie, checked (build/packages)"
	@echo "make test-trixie        make test in a Debian trixie root (mmdebstrap, build/trixie; needs root)"
	@echo "make trixie             test-trixie, the arm64 tests under qemu and the packages, in the trixie root"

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
cube: test-gpiod2 test-arm64 packages-native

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
# ARM64_TEST_SUITES: the tests/ directories to build and run (empty: all; `make trixie` runs a
# subset, below).
ARM64_TEST_SUITES ?=
ARM64_CONFIGURE = cmake --preset arm64 -DCUBED_WERROR=$(WERROR) "-DCUBED_TEST_SUITES=$(ARM64_TEST_SUITES)" >/dev/null
test-arm64: cube-deps
	@$(ARM64_CONFIGURE)
	cmake --build --preset arm64 -j $(JOBS)
	@scripts/test-arm64.sh

# The packages of this machine's Debian release (1~deb12 on bookworm, 1~deb13 on trixie), from
# the trees the tests ran: amd64 from the default build, arm64 from the cross build whose
# binaries test-arm64 ran under qemu (presets package and package-arm64 are the same without
# the test toolchain, for an operator's own build). Both are checked as installed, then copied
# to build/packages.
packages-native: cube-deps
	@$(MAKE) --no-print-directory build PRESET=default
	@$(ARM64_CONFIGURE)
	cmake --build --preset arm64 -j $(JOBS)
	@for b in build/default build/arm64; do \
	  rm -rf $$b/packages; (cd $$b && cpack -G DEB >cpack.log 2>&1) || { cat $$b/cpack.log; exit 1; }; \
	done
	tests/package/check_packages.sh build/default/packages amd64 build/default/check
	tests/package/check_packages.sh build/arm64/packages arm64 build/arm64/check
	@mkdir -p build/packages && cp build/default/packages/*.deb build/arm64/packages/*.deb build/packages/
	@ls -l build/default/packages/*.deb build/arm64/packages/*.deb

# Both releases' packages in build/packages: this machine's, and trixie's from the trixie root
# (on a machine that is not trixie itself).
packages: packages-native
	@if ! grep -qx 'VERSION_CODENAME=trixie' /etc/os-release; then $(MAKE) --no-print-directory trixie-packages; fi
	@ls -l build/packages/*.deb

# --- Debian 13 "trixie", the release of Raspberry Pi OS since October 2025, from a bookworm
# machine: in a trixie root that scripts/trixie.sh makes once with mmdebstrap (build/trixie/root)
# and whose build trees are build/trixie/tree. test-trixie: the whole suite there; trixie: that,
# the arm64 cross build under qemu and the trixie packages (CI runs it after `make cube`).
test-trixie:
	scripts/trixie.sh make test

# The arm64 run there is the service's own parts (the segment, the estimator, the driver, the
# GPIO and timer data-ready, the loop, the configuration, the real-time set-up, the installed
# binaries' command lines and units): what trixie's aarch64 compiler and libraries could change.
# The clients' tests run on trixie amd64 and, under qemu, on bookworm arm64 (CI's time).
TRIXIE_ARM64_TEST_SUITES := support;shm;estimator;lsm9ds0;hw;loop;config;pipeline;rt;sim;cli;systemd
trixie:
	scripts/trixie.sh make test test-arm64 packages-native 'ARM64_TEST_SUITES=$(TRIXIE_ARM64_TEST_SUITES)'
	@mkdir -p build/packages && cp build/trixie/tree/packages/*.deb build/packages/

trixie-packages:
	scripts/trixie.sh make packages-native 'ARM64_TEST_SUITES=$(TRIXIE_ARM64_TEST_SUITES)'
	@mkdir -p build/packages && cp build/trixie/tree/packages/*.deb build/packages/

clean:
	rm -rf build
