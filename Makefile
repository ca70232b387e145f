# vcoil - public targets. Each runs `deps` first (installs only what pkg-config or
# dpkg cannot find), then the real build in mk/build.mk, so that compiler flags
# are read from pkg-config after the packages exist.
.PHONY: all deps test asan run bench fuzz valgrind readme clean oom oom-asan

INNER = $(MAKE) --no-print-directory -f mk/build.mk

all: deps
	@$(INNER) all

test: deps
	@$(INNER) test

asan: deps
	@$(INNER) BUILD=build-asan SAN=1 test

# Its own build: CGAL's start-up check of the FPU rounding mode fails under
# valgrind, which does not emulate directed rounding, so it is disabled there.
valgrind: deps
	@$(INNER) BUILD=build-vg VALGRIND=1 valgrind

# Allocation-failure sweep (tests/oom/run.sh): plain, and under ASan for leaks.
oom: deps
	@$(INNER) oom

oom-asan: deps
	@$(INNER) BUILD=build-asan SAN=1 oom

run: deps
	@$(INNER) run

bench: deps
	@$(INNER) bench

fuzz: deps
	@$(INNER) BUILD=build-fuzz FUZZ=1 fuzz

readme: deps
	@$(INNER) readme

clean:
	rm -rf build build-asan build-fuzz build-vg out

# pkg-config module:Debian package, then packages without a .pc file checked by
# dpkg. Everything DESIGN.md lists is installed now so later work never edits this.
PC_DEPS = gsl:libgsl-dev nlopt:libnlopt-dev ipopt:coinor-libipopt-dev inih:libinih-dev \
          libcjson:libcjson-dev plplot:libplplot-dev cmocka:libcmocka-dev gmp:libgmp-dev \
          mpfr:libmpfr-dev
DPKG_DEPS = libcgal-dev libsuitesparse-dev plplot-driver-cairo g++ clang libclang-rt-14-dev \
            valgrind pkg-config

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
