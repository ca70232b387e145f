# vcoil - `make target`: the firmware loop (src/firmware) cross-compiled for a Cortex-M4F
# and replayed under QEMU (mps2-an386) against the host float build and the double
# simulation; sizes, stack and instruction counts (docs/firmware.md). Called from the
# top-level Makefile after `deps` (the host build) and `deps-target` (the cross tools).
TB ?= build/target
VCOIL ?= build/vcoil
DESIGN ?= data/designs/grand_key.ini
TRACES = soft double-blow
# the loop with the real-time action model: vcoil haptic's position drives
HTRACES = dip finger press
# the same drives with Stein's Prellzungenmechanik in the action model
PACTION = data/actions/stein.ini
PTRACES = stein_dip stein_finger stein_press

ARMCC = arm-none-eabi-gcc
ARCH = -mcpu=cortex-m4 -mthumb -mfpu=fpv4-sp-d16 -mfloat-abi=hard
# -ffp-contract=off on both sides: no fused multiply-add, so float + - * / round alike
TWARN = -Wall -Wextra -Wpedantic -Wshadow -Wdouble-promotion -Werror
# -O3 (since issue 23's third pass): the stepper's worst update 25 440 -> 22 520 instructions
# (inlining and scheduling; IEEE operations unchanged, so still bit for bit with the host
# -O2 float build), for 3.7 kB more code; -funroll-loops gains nothing more (docs/firmware.md)
TCFLAGS = -std=c11 -O3 -g $(ARCH) -ffp-contract=off -ffunction-sections -fdata-sections \
          -fstack-usage -fcallgraph-info=su
TLDFLAGS = $(ARCH) -nostartfiles -T tests/target/mps2_an386.ld -Wl,--gc-sections
HOSTCC = gcc
HCFLAGS = -std=c11 -O2 -ffp-contract=off $(TWARN)

HARNESS = startup target_main replay
# every freestanding firmware source (the loop; the action model when it lands there)
FW = $(notdir $(basename $(wildcard src/firmware/*.c)))
# variants: f float (the target build), d double (soft-float, for the comparison of
# cost), m float with VC_FW_R_OHM one float ulp up (must mismatch), k float with the
# Kalman filter (`vcoil firmware --filter kalman`)
REAL_f = -DVC_FW_REAL=float
REAL_k = -DVC_FW_REAL=float
WARN_k = $(TWARN)
HDR_k = $(TB)/gen_k
REAL_d =
REAL_m = -DVC_FW_REAL=float
WARN_f = $(TWARN)
WARN_d = $(filter-out -Wdouble-promotion,$(TWARN))
WARN_m = $(TWARN)
HDR_f = $(TB)/gen
HDR_d = $(TB)/gen
HDR_m = $(TB)/gen_m
# with the real-time action model (F_mod from vc_fw_action_fmod, FWT_ACTION): a float
# (the target build), b double (soft-float, the cost), n float with the capstan felt's
# stiffness one float ulp up (must mismatch); all with the loop's header gen/
REAL_a = -DVC_FW_REAL=float
REAL_b =
REAL_n = -DVC_FW_REAL=float
WARN_a = $(TWARN)
WARN_b = $(WARN_d)
WARN_n = $(TWARN)
HDR_a = $(TB)/gen
HDR_b = $(TB)/gen
HDR_n = $(TB)/gen
ACT_a = -DFWT_ACTION -I$(CURDIR)/$(TB)/gen_a
ACT_b = -DFWT_ACTION -I$(CURDIR)/$(TB)/gen_a
ACT_n = -DFWT_ACTION -I$(CURDIR)/$(TB)/gen_n
AHDR_a = $(TB)/gen_a/fw_action_params.h
AHDR_b = $(TB)/gen_a/fw_action_params.h
AHDR_n = $(TB)/gen_n/fw_action_params.h
# s: as a, with the FPU's square root (vsqrt.f32) for the stepper's Newton iteration
SQRT = -DVC_FW_SQRT=__builtin_sqrtf -fno-math-errno
REAL_s = -DVC_FW_REAL=float $(SQRT)
WARN_s = $(TWARN)
HDR_s = $(TB)/gen
ACT_s = $(ACT_a)
AHDR_s = $(AHDR_a)
# p: as a, with Stein's PZM (the header of PACTION)
REAL_p = -DVC_FW_REAL=float
WARN_p = $(TWARN)
HDR_p = $(TB)/gen
ACT_p = -DFWT_ACTION -I$(CURDIR)/$(TB)/gen_p
AHDR_p = $(TB)/gen_p/fw_action_params.h

.PHONY: target FORCE
# Nothing to redo: the figures are shown again, with the design they were made from.
target: $(TB)/figures.txt
	@if [ -f $(TB)/figures.shown ]; then rm -f $(TB)/figures.shown; else \
	  echo "make target: up to date for $$(cut -d' ' -f1 $(DSTAMP)) ($(TB)/figures.txt)"; \
	  grep -v '^#' $(TB)/figures.txt; fi

# DESIGN=F by content, not by mtime: the stamp holds the design's path and SHA-256 and
# is rewritten (so it turns newer than everything made from it) only when either
# changes, so another design, or an older file, always regenerates the figures.
DSTAMP = $(TB)/design.sha256
$(DSTAMP): FORCE
	@mkdir -p $(dir $@)
	@test -f "$(DESIGN)" || { echo "make target: DESIGN=$(DESIGN): no such file" >&2; exit 1; }
	@new="$(DESIGN) $$(sha256sum < "$(DESIGN)" | cut -d' ' -f1)"; \
	  [ -f $@ ] && [ "$$(cat $@)" = "$$new" ] || echo "$$new" > $@
$(TB)/gen/actuator_params.h $(TB)/gen_k/actuator_params.h $(TB)/gen_a/fw_action_params.h \
  $(TB)/gen_p/fw_action_params.h $(patsubst %,$(TB)/%.haptic.trace,$(HTRACES) $(PTRACES)) $(patsubst %,$(TB)/%.lr.trace,$(TRACES)) \
  $(patsubst %,$(TB)/%.kalman.trace,$(TRACES)) $(TB)/figures.txt: $(DSTAMP)

$(TB)/gen/actuator_params.h: $(VCOIL) $(DESIGN)
	@mkdir -p $(dir $@)
	@echo "  GEN     $@"
	@$(VCOIL) firmware $(DESIGN) -o $@ > /dev/null

$(TB)/gen_k/actuator_params.h: $(VCOIL) $(DESIGN)
	@mkdir -p $(dir $@)
	@echo "  GEN     $@"
	@$(VCOIL) firmware $(DESIGN) -o $@ --filter kalman > /dev/null

$(TB)/fwt_bump: tests/target/bump.c
	@mkdir -p $(dir $@)
	@$(HOSTCC) $(HCFLAGS) $< -lm -o $@

$(TB)/gen_m/actuator_params.h: $(TB)/gen/actuator_params.h $(TB)/fwt_bump
	@mkdir -p $(dir $@)
	@$(TB)/fwt_bump $< $@ VC_FW_R_OHM

# the host tool linking the library (tests/target/haptic_trace.c): the action model's
# header and the haptic traces with the double simulation's commands
$(TB)/fwt_haptic: tests/target/haptic_trace.c $(TB)/gen/actuator_params.h build/libvcoil.a
	@$(MAKE) --no-print-directory -f mk/build.mk -f mk/target_host.mk TB=$(TB) $@

$(TB)/gen_a/fw_action_params.h: $(TB)/fwt_haptic $(DESIGN)
	@mkdir -p $(dir $@)
	@echo "  GEN     $@"
	@$(TB)/fwt_haptic header $(DESIGN) $@

$(TB)/gen_p/fw_action_params.h: $(TB)/fwt_haptic $(DESIGN) $(PACTION)
	@mkdir -p $(dir $@)
	@echo "  GEN     $@"
	@$(TB)/fwt_haptic header $(DESIGN) $@ $(PACTION)

$(TB)/stein_%.haptic.trace: $(TB)/fwt_haptic $(DESIGN) $(PACTION)
	@echo "  TRACE   $@"
	@$(TB)/fwt_haptic trace $(DESIGN) $* $@ $(PACTION) > /dev/null

$(TB)/gen_n/fw_action_params.h: $(TB)/gen_a/fw_action_params.h $(TB)/fwt_bump
	@mkdir -p $(dir $@)
	@$(TB)/fwt_bump $< $@ VC_FWA_CK_CAP

$(TB)/%.haptic.trace: $(TB)/fwt_haptic $(DESIGN)
	@echo "  TRACE   $@"
	@$(TB)/fwt_haptic trace $(DESIGN) $* $@ > /dev/null

$(TB)/%.lr.trace: $(VCOIL) $(DESIGN) data/profiles/%.csv
	@mkdir -p $(dir $@)
	@echo "  TRACE   $@"
	@$(VCOIL) transient $(DESIGN) --profile data/profiles/$*.csv --trace $@ > /dev/null

$(TB)/%.kalman.trace: $(VCOIL) $(DESIGN) data/profiles/%.csv
	@mkdir -p $(dir $@)
	@echo "  TRACE   $@"
	@$(VCOIL) transient $(DESIGN) --profile data/profiles/$*.csv --filter kalman --trace $@ > /dev/null

# the header contract: compiles clean with -Wdouble-promotion, and that flag does
# catch a float promoted to double (the same file with one such line must fail)
$(TB)/header_check.ok: tests/target/header_check.c $(TB)/gen/actuator_params.h \
                       $(TB)/gen_k/actuator_params.h $(TB)/gen_a/fw_action_params.h src/firmware/vc_fw.h
	@echo "  CHECK   actuator_params.h and fw_action_params.h for the Cortex-M4F (-Wdouble-promotion -Werror)"
	@$(ARMCC) -std=c11 $(ARCH) -DVC_FW_REAL=float -Wall -Wextra -Werror -Wdouble-promotion \
	  -I$(TB)/gen -Isrc/firmware -c $< -o $(TB)/header_check.o
	@$(ARMCC) -std=c11 $(ARCH) -DVC_FW_REAL=float -Wall -Wextra -Werror -Wdouble-promotion \
	  -I$(TB)/gen_k -Isrc/firmware -c $< -o $(TB)/header_check_k.o
	@$(ARMCC) -std=c11 $(ARCH) -DVC_FW_REAL=float -DFWT_ACTION_HEADER -Wall -Wextra -Werror \
	  -Wdouble-promotion -I$(TB)/gen -I$(TB)/gen_a -Isrc/firmware -c $< -o $(TB)/header_check_a.o
	@if $(ARMCC) -std=c11 $(ARCH) -DVC_FW_REAL=float -DFWT_ACTION_HEADER -DFWT_SILENT_DOUBLE -Wall \
	  -Wextra -Werror -Wdouble-promotion -I$(TB)/gen -I$(TB)/gen_a -Isrc/firmware -c $< \
	  -o $(TB)/header_check_bad.o 2>/dev/null; \
	  then echo "header_check: a silent double promotion compiled (action header)" >&2; exit 1; fi
	@if $(ARMCC) -std=c11 $(ARCH) -DVC_FW_REAL=float -DFWT_SILENT_DOUBLE -Wall -Wextra -Werror \
	  -Wdouble-promotion -I$(TB)/gen -Isrc/firmware -c $< -o $(TB)/header_check_bad.o 2>/dev/null; \
	  then echo "header_check: a silent double promotion compiled" >&2; exit 1; fi
	@touch $@

define variant
$(TB)/$(1)/%.o: tests/target/%.c tests/target/replay.h $(HDR_$(1))/actuator_params.h src/firmware/vc_fw.h $(AHDR_$(1))
	@mkdir -p $$(dir $$@)
	@echo "  ARMCC   $$< ($(1))"
	@cd $(TB)/$(1) && $(ARMCC) $(TCFLAGS) $(WARN_$(1)) $(REAL_$(1)) $(ACT_$(1)) -I$(CURDIR)/$(HDR_$(1)) \
	  -I$(CURDIR)/src/firmware -I$(CURDIR)/tests/target -c $(CURDIR)/$$< -o $(CURDIR)/$$@
$(TB)/$(1)/%.o: src/firmware/%.c $(wildcard src/firmware/*.h)
	@mkdir -p $$(dir $$@)
	@echo "  ARMCC   $$< ($(1))"
	@cd $(TB)/$(1) && $(ARMCC) $(TCFLAGS) $(WARN_$(1)) $(REAL_$(1)) -I$(CURDIR)/src/firmware \
	  -c $(CURDIR)/$$< -o $(CURDIR)/$$@
$(TB)/fw_$(1).elf: $(patsubst %,$(TB)/$(1)/%.o,$(HARNESS) $(FW)) tests/target/mps2_an386.ld
	@echo "  LINK    $$@"
	@$(ARMCC) $(TLDFLAGS) $(patsubst %,$(TB)/$(1)/%.o,$(HARNESS) $(FW)) -lc -lgcc \
	  -Wl,-Map=$(TB)/fw_$(1).map -o $$@
endef
$(foreach v,f d m k a b n s p,$(eval $(call variant,$(v))))

# 7: the action model's float build (as a) for a Cortex-M7 (QEMU mps2-an500, AN500: M7
# with FPU; the same memory map as AN386, so the same linker script): the whole keyboard
ARCH7 = -mcpu=cortex-m7 -mthumb -mfpu=fpv5-sp-d16 -mfloat-abi=hard
$(TB)/7/%.o: tests/target/%.c tests/target/replay.h $(TB)/gen/actuator_params.h src/firmware/vc_fw.h $(AHDR_a)
	@mkdir -p $(dir $@)
	@echo "  ARMCC   $< (7, Cortex-M7)"
	@cd $(TB)/7 && $(ARMCC) $(subst $(ARCH),$(ARCH7),$(TCFLAGS)) $(TWARN) $(REAL_a) $(ACT_a) \
	  -I$(CURDIR)/$(TB)/gen -I$(CURDIR)/src/firmware -I$(CURDIR)/tests/target -c $(CURDIR)/$< -o $(CURDIR)/$@
$(TB)/7/%.o: src/firmware/%.c $(wildcard src/firmware/*.h)
	@mkdir -p $(dir $@)
	@echo "  ARMCC   $< (7, Cortex-M7)"
	@cd $(TB)/7 && $(ARMCC) $(subst $(ARCH),$(ARCH7),$(TCFLAGS)) $(TWARN) $(REAL_a) -I$(CURDIR)/src/firmware \
	  -c $(CURDIR)/$< -o $(CURDIR)/$@
$(TB)/fw_7.elf: $(patsubst %,$(TB)/7/%.o,$(HARNESS) $(FW)) tests/target/mps2_an386.ld
	@echo "  LINK    $@"
	@$(ARMCC) $(subst $(ARCH),$(ARCH7),$(TLDFLAGS)) $(patsubst %,$(TB)/7/%.o,$(HARNESS) $(FW)) -lc -lgcc \
	  -Wl,-Map=$(TB)/fw_7.map -o $@

# the host twin: the same replay and loop, host compiler, float, no fused multiply-add
$(TB)/host_f: tests/target/host_main.c tests/target/replay.c tests/target/replay.h \
              $(wildcard src/firmware/*.[ch]) $(TB)/gen/actuator_params.h
	@echo "  CC      $@ (host float)"
	@$(HOSTCC) $(HCFLAGS) -DVC_FW_REAL=float -I$(TB)/gen -Isrc/firmware -Itests/target \
	  tests/target/host_main.c tests/target/replay.c $(wildcard src/firmware/*.c) -o $@

$(TB)/host_k: tests/target/host_main.c tests/target/replay.c tests/target/replay.h \
              $(wildcard src/firmware/*.[ch]) $(TB)/gen_k/actuator_params.h
	@echo "  CC      $@ (host float, Kalman)"
	@$(HOSTCC) $(HCFLAGS) -DVC_FW_REAL=float -I$(TB)/gen_k -Isrc/firmware -Itests/target \
	  tests/target/host_main.c tests/target/replay.c $(wildcard src/firmware/*.c) -o $@

$(TB)/host_a: tests/target/host_main.c tests/target/replay.c tests/target/replay.h \
              $(wildcard src/firmware/*.[ch]) $(TB)/gen/actuator_params.h $(TB)/gen_a/fw_action_params.h
	@echo "  CC      $@ (host float, action model)"
	@$(HOSTCC) $(HCFLAGS) -DVC_FW_REAL=float -DFWT_ACTION -I$(TB)/gen -I$(TB)/gen_a -Isrc/firmware \
	  -Itests/target tests/target/host_main.c tests/target/replay.c $(wildcard src/firmware/*.c) -o $@

$(TB)/host_s: tests/target/host_main.c tests/target/replay.c tests/target/replay.h \
              $(wildcard src/firmware/*.[ch]) $(TB)/gen/actuator_params.h $(TB)/gen_a/fw_action_params.h
	@echo "  CC      $@ (host float, action model, hardware sqrt)"
	@$(HOSTCC) $(HCFLAGS) -DVC_FW_REAL=float $(SQRT) -DFWT_ACTION -I$(TB)/gen -I$(TB)/gen_a -Isrc/firmware \
	  -Itests/target tests/target/host_main.c tests/target/replay.c $(wildcard src/firmware/*.c) -o $@

$(TB)/host_p: tests/target/host_main.c tests/target/replay.c tests/target/replay.h \
              $(wildcard src/firmware/*.[ch]) $(TB)/gen/actuator_params.h $(TB)/gen_p/fw_action_params.h
	@echo "  CC      $@ (host float, action model: Stein's PZM)"
	@$(HOSTCC) $(HCFLAGS) -DVC_FW_REAL=float -DFWT_ACTION -I$(TB)/gen -I$(TB)/gen_p -Isrc/firmware \
	  -Itests/target tests/target/host_main.c tests/target/replay.c $(wildcard src/firmware/*.c) -o $@

$(TB)/figures.txt: mk/target.mk tests/target/run.sh tests/target/stack.awk tests/target/mix.awk \
                   tests/target/asmgraph.awk $(TB)/header_check.ok \
                   $(patsubst %,$(TB)/fw_%.elf,f d m k a b n s p 7) $(TB)/host_f $(TB)/host_k $(TB)/host_a $(TB)/host_s \
                   $(TB)/host_p $(patsubst %,$(TB)/%.haptic.trace,$(HTRACES) $(PTRACES)) \
                   $(patsubst %,$(TB)/%.lr.trace,$(TRACES)) $(patsubst %,$(TB)/%.kalman.trace,$(TRACES))
	@sh tests/target/run.sh $(TB) "$(TRACES)" $(DESIGN) "$(HTRACES)" "$(PTRACES)"
	@touch $(TB)/figures.shown
