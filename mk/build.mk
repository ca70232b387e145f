# vcoil - the real build (called from the top-level Makefile after `deps`).
# Library sources are globbed per module folder, so adding a file needs no edit here.
BUILD ?= build
SAN ?=
FUZZ ?=
WERROR ?=

CC = gcc
CXX = g++
ifeq ($(FUZZ),1)
CC = clang
CXX = clang++
endif

PKGS = gsl nlopt ipopt inih libcjson plplot gmp mpfr
PKG_CFLAGS := $(shell pkg-config --cflags $(PKGS))
PKG_LIBS := $(shell pkg-config --libs $(PKGS))
CMOCKA_CFLAGS := $(shell pkg-config --cflags cmocka)
CMOCKA_LIBS := $(shell pkg-config --libs cmocka)

WARN = -Wall -Wextra -Wpedantic -Wshadow -Wundef -Wwrite-strings -Wmissing-prototypes \
       -Wstrict-prototypes -Wold-style-definition -Wdouble-promotion
OPT = -O2 -g
ifeq ($(SAN),1)
OPT = -O1 -g -fno-omit-frame-pointer -fsanitize=address,undefined -fno-sanitize-recover=undefined
endif
ifeq ($(FUZZ),1)
OPT = -O1 -g -fno-omit-frame-pointer -fsanitize=fuzzer-no-link,address,undefined
endif
CPPFLAGS = -Isrc -I. -I/usr/include/suitesparse $(PKG_CFLAGS) -D_POSIX_C_SOURCE=200809L
CFLAGS = -std=c11 $(OPT) $(WARN) $(WERROR) -MMD -MP
CXXFLAGS = -std=c++17 $(OPT) -Wall -Wextra $(WERROR) -frounding-math -MMD -MP
LDLIBS = $(PKG_LIBS) -lcholmod -lsuitesparseconfig -lm -lstdc++
LDFLAGS = $(filter -fsanitize=%,$(OPT))

LIB_DIRS = src/core src/plot src/actuator src/firmware src/device src/size src/transient src/control src/fit mesh fem optim profiles src/haptic src/study src/proftool src/app
LIB_C = $(foreach d,$(LIB_DIRS),$(wildcard $(d)/*.c))
LIB_CXX = $(foreach d,$(LIB_DIRS),$(wildcard $(d)/*.cpp))
LIB_OBJ = $(patsubst %.c,$(BUILD)/obj/%.o,$(LIB_C)) $(patsubst %.cpp,$(BUILD)/obj/%.o,$(LIB_CXX))
CLI_OBJ = $(patsubst %.c,$(BUILD)/obj/%.o,$(wildcard src/cli/*.c))
TEST_SRC = $(wildcard tests/test_*.c)
TEST_BIN = $(patsubst tests/%.c,$(BUILD)/tests/%,$(TEST_SRC))
TEST_SUPPORT = $(patsubst %.c,$(BUILD)/obj/%.o,$(wildcard tests/support/*.c))
BENCH_BIN = $(patsubst tests/bench/%.c,$(BUILD)/bench/%,$(wildcard tests/bench/bench_*.c))
FUZZ_BIN = $(patsubst tests/fuzz/%.c,$(BUILD)/fuzz/%,$(wildcard tests/fuzz/fuzz_*.c))

LIB = $(BUILD)/libvcoil.a
VCOIL = $(BUILD)/vcoil

.PHONY: all test run bench fuzz valgrind study-slurm
.SECONDARY:
all: $(VCOIL)

$(BUILD)/obj/%.o: %.c
	@mkdir -p $(dir $@)
	@echo "  CC      $<"
	@$(CC) $(CPPFLAGS) $(CFLAGS) -c $< -o $@

$(BUILD)/obj/%.o: %.cpp
	@mkdir -p $(dir $@)
	@echo "  CXX     $<"
	@$(CXX) $(CPPFLAGS) $(CXXFLAGS) -c $< -o $@

$(LIB): $(LIB_OBJ)
	@mkdir -p $(dir $@)
	@rm -f $@
	@echo "  AR      $@"
	@ar rcs $@ $^

$(VCOIL): $(CLI_OBJ) $(LIB)
	@echo "  LINK    $@"
	@$(CC) $(LDFLAGS) -o $@ $(CLI_OBJ) $(LIB) $(LDLIBS)

$(BUILD)/tests/%: tests/%.c $(TEST_SUPPORT) $(LIB)
	@mkdir -p $(dir $@)
	@echo "  TEST    $@"
	@$(CC) $(CPPFLAGS) $(CMOCKA_CFLAGS) $(CFLAGS) -Itests/support $(LDFLAGS) -o $@ $< $(TEST_SUPPORT) $(LIB) $(CMOCKA_LIBS) $(LDLIBS)

$(BUILD)/bench/%: tests/bench/%.c $(LIB)
	@mkdir -p $(dir $@)
	@echo "  BENCH   $@"
	@$(CC) $(CPPFLAGS) $(CFLAGS) $(LDFLAGS) -o $@ $< $(LIB) $(LDLIBS)

test: $(VCOIL) $(BUILD)/oom/vcoil $(TEST_BIN)
	@sh tests/run.sh $(BUILD)

valgrind: $(VCOIL) $(TEST_BIN)
	@VC_VALGRIND=1 sh tests/run.sh $(BUILD)

run: $(VCOIL)
	$(VCOIL) run data/designs/grand_key.ini -o out

study-slurm: $(VCOIL)
	@sh tests/study/slurm_test.sh $(BUILD)

bench: $(VCOIL) $(BENCH_BIN)
	@for b in $(BENCH_BIN); do echo "== $$b"; $$b || exit 1; done

FUZZ_TIME ?= 20
$(BUILD)/fuzz/%: tests/fuzz/%.c $(LIB)
	@mkdir -p $(dir $@)
	@echo "  FUZZ    $@"
	@$(CC) $(CPPFLAGS) $(CFLAGS) -fsanitize=fuzzer,address,undefined -fsanitize-link-c++-runtime -o $@ $< $(LIB) $(LDLIBS)

fuzz: $(FUZZ_BIN)
	@for f in $(FUZZ_BIN); do \
	  n=$$(basename $$f); mkdir -p $(BUILD)/fuzz/corpus-$$n; \
	  echo "== $$n for $(FUZZ_TIME) s"; \
	  if ! LSAN_OPTIONS=suppressions=$(CURDIR)/tests/lsan.supp:print_suppressions=0 \
	      $$f -max_total_time=$(FUZZ_TIME) -artifact_prefix=$(BUILD)/fuzz/$$n- \
	      $(BUILD)/fuzz/corpus-$$n tests/fuzz/seeds/$$n >$(BUILD)/fuzz/$$n.log 2>&1; then \
	    tail -30 $(BUILD)/fuzz/$$n.log; \
	    echo "$$n found a crash: add $(BUILD)/fuzz/$$n-crash-* to tests/data/bad or tests/fuzz/seeds"; \
	    exit 1; \
	  fi; \
	  grep -E "^Done" $(BUILD)/fuzz/$$n.log; \
	done

# The binary, the shipped data (PREFIX/share/vcoil, where the binary looks from
# PREFIX/bin) and the man page generated from --help. DESTDIR for staged installs.
PREFIX ?= /usr/local
.PHONY: install
$(BUILD)/vcoil.1: $(VCOIL) mk/man.sh
	@sh mk/man.sh $(VCOIL) > $@.tmp && mv $@.tmp $@
install: $(VCOIL) $(BUILD)/vcoil.1
	@install -d $(DESTDIR)$(PREFIX)/bin $(DESTDIR)$(PREFIX)/share/vcoil $(DESTDIR)$(PREFIX)/share/man/man1
	@install -m 755 $(VCOIL) $(DESTDIR)$(PREFIX)/bin/vcoil
	@cp -R data/. $(DESTDIR)$(PREFIX)/share/vcoil/
	@install -m 644 $(BUILD)/vcoil.1 $(DESTDIR)$(PREFIX)/share/man/man1/vcoil.1
	@echo "installed $(DESTDIR)$(PREFIX)/bin/vcoil, $(DESTDIR)$(PREFIX)/share/vcoil, $(DESTDIR)$(PREFIX)/share/man/man1/vcoil.1"

-include $(LIB_OBJ:.o=.d) $(CLI_OBJ:.o=.d)

# Regenerate the README's design-file reference from the schema table, and re-run the
# command blocks of README.md and docs/tour.md (their real output put back).
.PHONY: readme
readme: $(VCOIL)
	@$(VCOIL) design schema --markdown > $(BUILD)/schema.md
	@awk -v f=$(BUILD)/schema.md '/<!-- schema:begin -->/{print; while ((getline l < f) > 0) print l; skip=1; next} /<!-- schema:end -->/{skip=0} !skip' README.md > $(BUILD)/README.md.new
	@mv $(BUILD)/README.md.new README.md
	@echo "README.md design reference regenerated"
	@python3 tests/readme/tour.py README.md docs/tour.md
	@echo "README.md and docs/tour.md tour blocks re-run (tests/readme/tour.py)"

# Allocation-failure test build (tests/oom/run.sh, run by tests/test_oom.c): the same
# objects, every malloc, calloc, realloc and strdup routed through tests/oom/oom_wrap.c.
OOM_WRAP = -Wl,--wrap=malloc,--wrap=calloc,--wrap=realloc,--wrap=strdup
$(BUILD)/oom/vcoil: $(CLI_OBJ) $(LIB) $(BUILD)/obj/tests/oom/oom_wrap.o
	@mkdir -p $(dir $@)
	@echo "  LINK    $@"
	@$(CC) $(LDFLAGS) $(OOM_WRAP) -o $@ $(CLI_OBJ) $(BUILD)/obj/tests/oom/oom_wrap.o $(LIB) $(LDLIBS)

.PHONY: oom
oom: $(BUILD)/oom/vcoil
	@sh tests/oom/run.sh $(BUILD)
