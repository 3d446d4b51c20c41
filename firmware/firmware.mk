# firmware/firmware.mk: the cuff node firmware (hardware-free logic, fixed and float builds
# from one source), its Linux SocketCAN port, and the E2E wire-contract code of proto/e2e/.
#
# Variants: fw-fixed  FW_FIXED=1 with -mgeneral-regs-only: a float anywhere in the firmware
#                     or the port is a compile error, which is the "no float" proof on x86
#           fw-float  FW_FIXED=0 (single-precision filter state)
#           san-fixed, san-float: the same under ASan + UBSan, for the unit tests
# Programs: build/bin/cuff-node (fixed; --float execs the sibling build/bin/cuff-node-float)

comma := ,
E2E_SRCS := proto/e2e/e2e_p11.c
FW_SRCS  := firmware/tof/fw_tof.c firmware/cap/fw_cap.c firmware/diag/fw_mdiag.c \
            firmware/node/fw_cfg.c firmware/node/fw_nmt.c firmware/node/fw_node.c \
            firmware/node/fw_app.c $(E2E_SRCS) $(BUILD)/gen/cuff_fw.c
FW_LINUX_SRCS := firmware/port/linux/cuff_node.c firmware/port/linux/lx_hal.c firmware/port/stim/fw_stim.c \
                 $(BUILD)/gen/stimulus_fw.c

# cantools 45 emits <signal>_is_in_phys_range(double) even with --no-floating-point-numbers;
# nothing calls them. Under -mgeneral-regs-only they compile to soft-float calls that x86
# libgcc lacks, so the fixed link garbage-collects unused functions: a float function the
# firmware does call is still an unresolved symbol, i.e. a link error.
FW_FIXED_CFLAGS := -DFW_FIXED=1 -mgeneral-regs-only -ffunction-sections -fdata-sections
$(eval $(call add_variant,fw-fixed,$(FW_FIXED_CFLAGS)))
$(eval $(call add_variant,fw-float,-DFW_FIXED=0))
$(eval $(call add_variant,san-fixed,$(SANFLAGS) -DFW_FIXED=1))
$(eval $(call add_variant,san-float,$(SANFLAGS) -DFW_FIXED=0))

# The fixed and float objects of the firmware alone (no port), e.g. for size checks.
fw-objs: $(call objs,fw-fixed,$(FW_SRCS)) $(call objs,fw-float,$(FW_SRCS))
.PHONY: fw-objs

$(eval $(call c_unit_test,test_e2e_p11,tests/unit/e2e/test_e2e_p11.c $(E2E_SRCS),))

$(eval $(call c_program,cuff-node,$(FW_LINUX_SRCS) $(FW_SRCS),-Wl$(comma)--gc-sections,fw-fixed))
$(eval $(call c_program,cuff-node-float,$(FW_LINUX_SRCS) $(FW_SRCS),,fw-float))

# Unit tests: every firmware module test runs in both builds.
FW_TESTS := test_fw_tof test_fw_cap test_fw_mdiag test_fw_cfg test_fw_nmt test_fw_node
define fw_test_pair
$$(eval $$(call c_unit_test,$(1)_fixed,tests/unit/firmware/$(1).c $$(FW_SRCS) $$(FW_TEST_EXTRA_$(1)),,san-fixed))
$$(eval $$(call c_unit_test,$(1)_float,tests/unit/firmware/$(1).c $$(FW_SRCS) $$(FW_TEST_EXTRA_$(1)),,san-float))
endef
FW_TEST_EXTRA_test_fw_node := $(BUILD)/gen/cuff.c
$(foreach t,$(filter $(patsubst tests/unit/firmware/%.c,%,$(wildcard tests/unit/firmware/test_fw_*.c)),$(FW_TESTS)),$(eval $(call fw_test_pair,$(t))))

# Fixed/float equivalence harness (tests/py/firmware/test_fixed_float.py).
FW_REPLAY_SRCS := firmware/port/replay/fw_replay.c firmware/tof/fw_tof.c firmware/cap/fw_cap.c firmware/node/fw_cfg.c
$(eval $(call c_program,fw-replay-fixed,$(FW_REPLAY_SRCS),-Wl$(comma)--gc-sections,fw-fixed))
$(eval $(call c_program,fw-replay-float,$(FW_REPLAY_SRCS),,fw-float))

# Native timing of the firmware's work per event: median and p99 (docs/can-bus.md).
FW_BENCH_SRCS := firmware/port/bench/fw_bench.c $(FW_SRCS) $(XRNG_CORE_SRCS) $(PCTL_SRCS)
$(eval $(call c_program,fw-bench-fixed,$(FW_BENCH_SRCS),-Wl$(comma)--gc-sections,fw-fixed))
$(eval $(call c_program,fw-bench-float,$(FW_BENCH_SRCS),,fw-float))
