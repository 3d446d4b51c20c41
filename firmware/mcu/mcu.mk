# firmware/mcu/mcu.mk: Cortex-M builds of the cuff node and its on-target unit tests.
#
#   make firmware-size   cross-compile the node to build/mcu/cuff_fixed_cm0plus.elf (Cortex-M0+,
#                        fixed point, STM32G0B1-class) and build/mcu/cuff_float_cm4f.elf
#                        (Cortex-M4F, hard float, STM32G474-class); print flash and RAM; fail if
#                        over the per-node budget or if the fixed image links a float routine
#   make mcu-tests       cross-compile the unit tests for both cores (build/mcu/tests/*.elf);
#                        tools/mcu-test runs them under qemu-system-arm (mps2-an385: Cortex-M3,
#                        runs the ARMv6-M code of the M0+ build; mps2-an386: Cortex-M4F)
#
#   make mcu-selftest    the on-target runner's own check images (tests/py/mcu/test_mcu_test.py)
#
# Nothing here is part of `make` (all): a tree without the ARM toolchain still builds. Two
# ordinary host unit tests are registered too: test_fdcan and test_mcu_node.

MCU_CC    := arm-none-eabi-gcc
MCU_DIR   := firmware/mcu
MCU_BUILD := $(BUILD)/mcu

# Cores. The M0+ has no FPU and no divide instruction (libgcc's integer __aeabi_*div are fine);
# the M4F's FPU is single precision, so the float build must not use double in the cycle.
MCU_CPU_cm0plus := -mcpu=cortex-m0plus -mthumb -mfloat-abi=soft
MCU_CPU_cm4f    := -mcpu=cortex-m4 -mthumb -mfpu=fpv4-sp-d16 -mfloat-abi=hard
# Device interrupt lines of the part (vector table length): STM32G0B1 32, STM32G474 102,
# MPS2 AN385/AN386 32.
MCU_IRQS_cm0plus := 32
MCU_IRQS_cm4f    := 102
MCU_IRQS_mps2    := 32
MCU_QEMU_cm0plus := mps2-an385
MCU_QEMU_cm4f    := mps2-an386
MCU_LD_cm0plus   := stm32g0b1_cm0plus.ld
MCU_LD_cm4f      := stm32g474_cm4f.ld

MCU_CPPFLAGS := -I. -I$(BUILD)/gen
MCU_CFLAGS   := $(CSTD) $(WARN) -Wdouble-promotion -Os -g -ffunction-sections -fdata-sections \
                -fstack-usage
MCU_LDFLAGS  := -nostartfiles -Wl,--gc-sections -L$(MCU_DIR)/ld

# mcu_flavour,FLAVOUR,CORE,EXTRA_CFLAGS: objects of SRC.c in build/mcu/obj/FLAVOUR/SRC.o.
define mcu_flavour
MCU_FLAGS_$(1) := $$(MCU_CPU_$(2)) $(3)
$(MCU_BUILD)/obj/$(1)/%.o: %.c | generated
	@mkdir -p $$(@D)
	@echo "  CC [mcu $(1)] $$<"
	@$$(MCU_CC) $$(MCU_CPPFLAGS) $$(MCU_CFLAGS) $$(MCU_FLAGS_$(1)) -MMD -MP -c $$< -o $$@
endef
mcu_objs = $(patsubst %.c,$(MCU_BUILD)/obj/$(1)/%.o,$(2))

# ---- product images ----------------------------------------------------------------------
MCU_NODE_SRCS := $(MCU_DIR)/startup.c $(MCU_DIR)/board_common.c $(MCU_DIR)/board_stm32.c $(MCU_DIR)/fdcan.c \
                 $(MCU_DIR)/mcu_hal.c $(MCU_DIR)/mcu_main.c firmware/port/stim/fw_stim.c $(FW_SRCS) \
                 $(BUILD)/gen/stimulus_fw.c
$(eval $(call mcu_flavour,node_fixed_cm0plus,cm0plus,-DMCU_IRQ_COUNT=$(MCU_IRQS_cm0plus) -DFW_FIXED=1))
$(eval $(call mcu_flavour,node_float_cm4f,cm4f,-DMCU_IRQ_COUNT=$(MCU_IRQS_cm4f) -DFW_FIXED=0))

# mcu_node,IMAGE,FLAVOUR,CORE,BOARD_SRC
define mcu_node
$(MCU_BUILD)/$(1).elf: $(call mcu_objs,$(2),$(MCU_NODE_SRCS) $(4)) $(MCU_DIR)/ld/$(MCU_LD_$(3)) $(MCU_DIR)/ld/sections.ld
	@mkdir -p $$(@D)
	@echo "  LD [mcu] $$@"
	@$$(MCU_CC) $$(MCU_CPU_$(3)) $$(MCU_LDFLAGS) --specs=nano.specs -T $(MCU_LD_$(3)) \
	    -Wl,-Map,$$(@:.elf=.map) $$(filter %.o,$$^) -o $$@
endef
$(eval $(call mcu_node,cuff_fixed_cm0plus,node_fixed_cm0plus,cm0plus,$(MCU_DIR)/board_stm32g0b1.c))
$(eval $(call mcu_node,cuff_float_cm4f,node_float_cm4f,cm4f,$(MCU_DIR)/board_stm32g474.c))

.PHONY: firmware-size
firmware-size: $(MCU_BUILD)/cuff_fixed_cm0plus.elf $(MCU_BUILD)/cuff_float_cm4f.elf
	@$(if $(FW_SRCS),,echo "firmware-size: FW_SRCS is empty (firmware/firmware.mk not read first?)" >&2; false)
	@$(PY) $(MCU_DIR)/mcu_size.py --flash-kib 32 --ram-kib 8 \
	    $(MCU_BUILD)/cuff_fixed_cm0plus.elf:nofloat $(MCU_BUILD)/cuff_float_cm4f.elf

# ---- on-target unit tests -----------------------------------------------------------------
# Test images: the test source unchanged, compiled against firmware/mcu/cmocka/cmocka.h (a
# cmocka-API runner over semihosting stdio, newlib's librdimon), linked for the MPS2 memory map.
MCU_TEST_COMMON := $(MCU_DIR)/startup.c $(MCU_DIR)/test_support.c $(MCU_DIR)/cmocka/cmocka_shim.c

MCU_TESTS :=
# mcu_test,NAME,SRCS,CORES[,EXTRA_CFLAGS]: build/mcu/tests/NAME_CORE.elf for each core.
define mcu_test_core
MCU_TESTS += $(MCU_BUILD)/tests/$(1)_$(3).elf
$(eval $(call mcu_flavour,test_$(1)_$(3),$(3),-DMCU_IRQ_COUNT=$(MCU_IRQS_mps2) -I$(MCU_DIR)/cmocka $(4)))
$(MCU_BUILD)/tests/$(1)_$(3).elf: $(call mcu_objs,test_$(1)_$(3),$(2) $(MCU_TEST_COMMON)) $(MCU_DIR)/ld/mps2_an38x.ld $(MCU_DIR)/ld/sections.ld
	@mkdir -p $$(@D)
	@echo "  LD [mcu] $$@"
	@$$(MCU_CC) $$(MCU_CPU_$(3)) $$(MCU_LDFLAGS) --specs=nano.specs --specs=rdimon.specs -u _printf_float \
	    -T mps2_an38x.ld -Wl,-Map,$$(@:.elf=.map) $$(filter %.o,$$^) -o $$@ -lm
endef
mcu_test = $(foreach c,$(3),$(eval $(call mcu_test_core,$(1),$(2),$(c),$(4))))

$(call mcu_test,fdcan,tests/unit/mcu/test_fdcan.c $(MCU_DIR)/fdcan.c,cm0plus cm4f)
# The node's stack on RAM images of both controllers (host: fixed build; target: fixed on M0+, float on M4F).
MCU_NODE_TEST_SRCS := tests/unit/mcu/test_mcu_node.c $(MCU_DIR)/fdcan.c $(MCU_DIR)/mcu_hal.c firmware/port/stim/fw_stim.c $(FW_SRCS) \
                      $(BUILD)/gen/stimulus_fw.c $(BUILD)/gen/cuff.c $(BUILD)/gen/stimulus.c
$(call mcu_test,mcu_node_fixed,$(MCU_NODE_TEST_SRCS),cm0plus,-DFW_FIXED=1)
$(call mcu_test,mcu_node_float,$(MCU_NODE_TEST_SRCS),cm4f,-DFW_FIXED=0)
$(call mcu_test,e2e_p11,tests/unit/e2e/test_e2e_p11.c proto/e2e/e2e_p11.c,cm0plus cm4f)

# The firmware's own unit tests (firmware/firmware.mk: FW_SRCS, FW_TESTS, FW_TEST_EXTRA_*),
# fixed point on the M0+ and float on the M4F, as the product images are built.
# (firmware/firmware.mk is read before this file: the Makefile includes fragments sorted.)
$(foreach t,$(filter $(patsubst tests/unit/firmware/%.c,%,$(wildcard tests/unit/firmware/test_fw_*.c)),$(FW_TESTS)),\
  $(call mcu_test,$(t)_fixed,tests/unit/firmware/$(t).c $(FW_SRCS) $(FW_TEST_EXTRA_$(t)),cm0plus,-DFW_FIXED=1)\
  $(call mcu_test,$(t)_float,tests/unit/firmware/$(t).c $(FW_SRCS) $(FW_TEST_EXTRA_$(t)),cm4f,-DFW_FIXED=0))

# The runner's own check (known pass/fail counts, and a faulting variant); not in the list.
MCU_SELFTEST := $(MCU_BUILD)/selftest
define mcu_selftest
$(eval $(call mcu_flavour,selftest_$(1)_$(2),$(2),-DMCU_IRQ_COUNT=$(MCU_IRQS_mps2) -I$(MCU_DIR)/cmocka $(3)))
$(MCU_SELFTEST)/$(1)_$(2).elf: $(call mcu_objs,selftest_$(1)_$(2),tests/unit/mcu/shim_selftest.c $(MCU_TEST_COMMON))
	@mkdir -p $$(@D)
	@echo "  LD [mcu] $$@"
	@$$(MCU_CC) $$(MCU_CPU_$(2)) $$(MCU_LDFLAGS) --specs=nano.specs --specs=rdimon.specs -u _printf_float \
	    -T mps2_an38x.ld $$^ -o $$@ -lm
endef
$(foreach c,cm0plus cm4f,$(eval $(call mcu_selftest,shim,$(c),))$(eval $(call mcu_selftest,crash,$(c),-DSHIM_CRASH)))
.PHONY: mcu-selftest
mcu-selftest: $(foreach c,cm0plus cm4f,$(MCU_SELFTEST)/shim_$(c).elf $(MCU_SELFTEST)/crash_$(c).elf)

# The list tools/mcu-test runs (image, qemu machine), so a test that failed to build is
# missing from the run, not silently absent from the list. Rewritten on every run (the set of
# firmware tests comes from a wildcard).
.PHONY: mcu-tests-list
mcu-tests-list:
	@mkdir -p $(MCU_BUILD)
	@printf '%s\n' $(foreach t,$(MCU_TESTS),"$(t) $(MCU_QEMU_$(lastword $(subst _, ,$(basename $(notdir $(t))))))") > $(MCU_BUILD)/tests.list

.PHONY: mcu-tests
mcu-tests: $(MCU_TESTS) mcu-tests-list

# ---- host unit tests ----------------------------------------------------------------------
$(eval $(call c_unit_test,test_fdcan,tests/unit/mcu/test_fdcan.c $(MCU_DIR)/fdcan.c,))
$(eval $(call c_unit_test,test_mcu_node,$(MCU_NODE_TEST_SRCS),,san-fixed))

-include $(shell find $(MCU_BUILD)/obj -name '*.d' 2>/dev/null)
