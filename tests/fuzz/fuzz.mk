# tests/fuzz: libFuzzer harnesses (clang, ASan + UBSan) for the host's frame decoding and
# E2E checking (host/canrx), the E2E check alone (proto/e2e) and the node's receive path
# (firmware/node, fixed-point build), and their regression tests.
#
#   make fuzz-build   build/fuzz/fuzz_{canrx,e2e,fw_rx} and the seed corpora
#   make fuzz-smoke   each harness FUZZ_SMOKE_S seconds (default 20): for `make test`
#   make fuzz         each harness FUZZ_S seconds (default 300)
# Each run prints executions, coverage (cov, ft), corpus size and findings
# (tests/fuzz/run-fuzz). The regression runners build/tests/test_fuzz_regress_* (gcc,
# ASan + UBSan, part of `make test`) replay tests/fuzz/regress/<harness>/.
#
# clang is not gcc: the fuzz objects have their own pattern rule into build/fuzz/obj/.

FUZZ_CC      := clang
FUZZ_SAN     := -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer
FUZZ_CFLAGS   = $(CSTD) $(WARN) -O1 -g $(FUZZ_SAN)
FUZZ_SMOKE_S ?= 20
FUZZ_S       ?= 300
FUZZ_DIR     := $(BUILD)/fuzz

fuzz_objs = $(patsubst %.c,$(FUZZ_DIR)/obj/%.o,$(1))

$(FUZZ_DIR)/obj/%.o: %.c | generated
	@mkdir -p $(@D)
	@echo "  CLANG [fuzz] $<"
	@$(FUZZ_CC) $(CPPFLAGS) $(FUZZ_CFLAGS) $(FUZZ_VCFLAGS) $(FUZZ_GENFLAGS) -MMD -MP -c $< -o $@

# cantools' generated C has static inline helpers it does not always use; clang (unlike gcc)
# warns about those in a .c file.
$(FUZZ_DIR)/obj/$(BUILD)/gen/%.o: FUZZ_GENFLAGS := -Wno-unused-function

# harness NAME, SRCS (the harness file first), EXTRA_CFLAGS, REGRESS_VARIANT
define fuzz_harness
FUZZ_HARNESSES += $(1)
$(FUZZ_DIR)/fuzz_$(1): $(call fuzz_objs,$(2))
	@mkdir -p $$(@D)
	@echo "  LD [fuzz] $$@"
	@$$(FUZZ_CC) $$(FUZZ_SAN) $$^ -o $$@ -lm
$(call fuzz_objs,$(2)): FUZZ_VCFLAGS := $(3)
-include $(patsubst %.o,%.d,$(call fuzz_objs,$(2)))
$$(eval $$(call c_unit_test,test_fuzz_regress_$(1),tests/fuzz/regress_main.c $(2),,$(4)))
endef

FUZZ_HARNESSES :=
$(eval $(call fuzz_harness,canrx,tests/fuzz/fuzz_canrx.c $(CANRX_SRCS),,san))
$(eval $(call fuzz_harness,e2e,tests/fuzz/fuzz_e2e.c proto/e2e/e2e_p11.c,,san))
# The node's receive path exists once firmware/firmware.mk defines FW_SRCS.
ifneq ($(strip $(FW_SRCS)),)
$(eval $(call fuzz_harness,fw_rx,tests/fuzz/fuzz_fw_rx.c $(FW_SRCS),-DFW_FIXED=1,san-fixed))
endif

$(FUZZ_DIR)/seeds/.stamp: tests/fuzz/gen_seeds.py proto/cuff.dbc | $(PY)
	@mkdir -p $(@D)
	@echo "  GEN $(FUZZ_DIR)/seeds"
	@$(PY) tests/fuzz/gen_seeds.py $(FUZZ_DIR)/seeds
	@touch $@

.PHONY: fuzz-build fuzz-smoke fuzz
fuzz-build: $(foreach h,$(FUZZ_HARNESSES),$(FUZZ_DIR)/fuzz_$(h)) $(FUZZ_DIR)/seeds/.stamp

# One harness after the other (the machine is shared); every harness runs even if an
# earlier one found something, and the target fails if any did.
fuzz-smoke: fuzz-build
	@rc=0; for h in $(FUZZ_HARNESSES); do tests/fuzz/run-fuzz $$h $(FUZZ_SMOKE_S) || rc=1; done; exit $$rc

fuzz: fuzz-build
	@rc=0; for h in $(FUZZ_HARNESSES); do tests/fuzz/run-fuzz $$h $(FUZZ_S) || rc=1; done; exit $$rc
