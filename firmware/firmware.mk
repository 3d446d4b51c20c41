# firmware/firmware.mk: the cuff node firmware (hardware-free logic, fixed and float builds
# from one source), its Linux SocketCAN port, and the E2E wire-contract code of proto/e2e/.
#
# Variants: fw-fixed  FW_FIXED=1 with -mgeneral-regs-only: a float anywhere in the firmware
#                     or the port is a compile error, which is the "no float" proof on x86
#           fw-float  FW_FIXED=0 (single-precision filter state)
#           san-fixed, san-float: the same under ASan + UBSan, for the unit tests
# Programs: build/bin/cuff-node (fixed; --float execs the sibling build/bin/cuff-node-float)

E2E_SRCS := proto/e2e/e2e_p11.c
FW_SRCS  := firmware/tof/fw_tof.c firmware/cap/fw_cap.c firmware/diag/fw_mdiag.c \
            firmware/node/fw_cfg.c firmware/node/fw_nmt.c firmware/node/fw_node.c \
            firmware/node/fw_app.c $(E2E_SRCS) $(BUILD)/gen/cuff_fw.c
FW_LINUX_SRCS := firmware/port/linux/cuff_node.c firmware/port/linux/lx_hal.c $(BUILD)/gen/stimulus_fw.c

$(eval $(call add_variant,fw-fixed,-DFW_FIXED=1 -mgeneral-regs-only))
$(eval $(call add_variant,fw-float,-DFW_FIXED=0))
$(eval $(call add_variant,san-fixed,$(SANFLAGS) -DFW_FIXED=1))
$(eval $(call add_variant,san-float,$(SANFLAGS) -DFW_FIXED=0))

# The fixed and float objects of the firmware alone (no port), e.g. for size checks.
fw-objs: $(call objs,fw-fixed,$(FW_SRCS)) $(call objs,fw-float,$(FW_SRCS))
.PHONY: fw-objs

$(eval $(call c_unit_test,test_e2e_p11,tests/unit/e2e/test_e2e_p11.c $(E2E_SRCS),))
