# vcoil - public targets. Each runs `deps` first (installs only what pkg-config or
# dpkg cannot find), then the real build in mk/build.mk, so that compiler flags
# are read from pkg-config after the packages exist.
.PHONY: all deps test asan run bench fuzz valgrind readme clean oom oom-asan install target deps-target study-slurm

# Every core by default: the inner make gets -j<cores> unless the caller chose -j.
NPROC := $(shell nproc 2>/dev/null || echo 1)
JOBS = $(if $(filter -j%,$(MAKEFLAGS)),,-j$(NPROC))
INNER = $(MAKE) $(JOBS) --no-print-directory -f mk/build.mk

all: deps
	@$(INNER) all

test: deps
	@$(INNER) test

asan: deps
	@$(INNER) BUILD=build-asan SAN=1 test

# The same build as `make test`: mesh/cgal_mesher.cpp disables CGAL's start-up
# rounding-mode check itself (valgrind does not emulate directed rounding).
valgrind: deps
	@$(INNER) valgrind

# Allocation-failure sweep (tests/oom/run.sh): plain, and under ASan for leaks.
oom: deps
	@$(INNER) oom

oom-asan: deps
	@$(INNER) BUILD=build-asan SAN=1 oom

run: deps
	@$(INNER) run

bench: deps
	@$(INNER) bench

# The Slurm array script on a one-node cluster the test starts itself (about 20 s;
# tests/study/slurm_test.sh); installs Debian's slurm-wlm and munge when absent.
study-slurm: deps
	@for p in slurm-wlm munge; do dpkg-query -W -f='$${Status}' $$p 2>/dev/null | grep -q "ok installed" || \
	  { if [ "$$(id -u)" != 0 ]; then SUDO=sudo; else SUDO=; fi; \
	    DEBIAN_FRONTEND=noninteractive $$SUDO apt-get install -y -qq $$p; }; done
	@$(INNER) study-slurm

fuzz: deps
	@$(INNER) BUILD=build-fuzz FUZZ=1 fuzz

readme: deps
	@$(INNER) readme

# make install PREFIX=/opt/vcoil: PREFIX/bin/vcoil, the data under PREFIX/share/vcoil
# (found from the binary's path, docs/architecture.md) and the man page vcoil(1).
PREFIX ?= /usr/local
install: deps
	@$(INNER) PREFIX=$(PREFIX) install

# The firmware loop cross-compiled for a Cortex-M4F and replayed under QEMU
# (mk/target.mk, docs/firmware.md): its own packages, so `make test` stays as it is.
target: deps deps-target
	@$(INNER) all
	@$(MAKE) --no-print-directory -f mk/target.mk target

TARGET_DEPS = gcc-arm-none-eabi libnewlib-arm-none-eabi qemu-system-arm

deps-target:
	@missing=""; \
	for p in $(TARGET_DEPS); do \
	  dpkg-query -W -f='$${Status}' $$p 2>/dev/null | grep -q "ok installed" || missing="$$missing $$p"; \
	done; \
	if [ -n "$$missing" ]; then \
	  echo "make deps-target: installing missing packages:$$missing"; \
	  if [ "$$(id -u)" != 0 ]; then SUDO=sudo; else SUDO=; fi; \
	  $$SUDO apt-get update -qq && \
	  DEBIAN_FRONTEND=noninteractive $$SUDO apt-get install -y -qq --no-install-recommends $$missing || \
	  { echo "make deps-target: apt-get install failed for:$$missing" >&2; exit 1; }; \
	fi

clean:
	rm -rf build build-asan build-fuzz build-vg out

# pkg-config module:Debian package, then packages without a .pc file checked by
# dpkg. Every library the project uses is listed, so later work never edits this.
PC_DEPS = gsl:libgsl-dev nlopt:libnlopt-dev ipopt:coinor-libipopt-dev inih:libinih-dev \
          libcjson:libcjson-dev plplot:libplplot-dev cmocka:libcmocka-dev gmp:libgmp-dev \
          mpfr:libmpfr-dev
DPKG_DEPS = libcgal-dev libsuitesparse-dev plplot-driver-cairo g++ clang libclang-rt-14-dev \
            valgrind pkg-config parallel

deps:
	@missing=""; \
	for p in $(DPKG_DEPS); do \
	  dpkg-query -W -f='$${Status}' $$p 2>/dev/null | grep -q "ok installed" || missing="$$missing $$p"; \
	done; \
	if command -v pkg-config >/dev/null 2>&1; then \
	  for spec in $(PC_DEPS); do \
	    pc=$${spec%%:*}; deb=$${spec#*:}; \
	    pkg-config --exists $$pc || missing="$$missing $$deb"; \
	  done; \
	else \
	  for spec in $(PC_DEPS); do missing="$$missing $${spec#*:}"; done; \
	fi; \
	if [ -n "$$missing" ]; then \
	  echo "make deps: installing missing packages:$$missing"; \
	  if [ "$$(id -u)" != 0 ]; then SUDO=sudo; else SUDO=; fi; \
	  $$SUDO apt-get update -qq && \
	  DEBIAN_FRONTEND=noninteractive $$SUDO apt-get install -y -qq $$missing || \
	  { echo "make deps: apt-get install failed for:$$missing" >&2; exit 1; }; \
	fi
