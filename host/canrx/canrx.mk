# host/canrx: the host's cuff-bus receive path (decode, E2E check, per-node counters and
# proximity data) and the host-side encoder of SYNC/CMD/CFG_REQ; pure modules, no I/O.

CANRX_SRCS := host/canrx/canrx.c host/canrx/cantx.c $(BUILD)/gen/cuff.c proto/e2e/e2e_p11.c

# The unit test also links the firmware's generated packers (cuff_fw.c): frames are made the
# way a node makes them.
$(eval $(call c_unit_test,test_canrx,tests/unit/canrx/test_canrx.c $(CANRX_SRCS) $(BUILD)/gen/cuff_fw.c,))

# Golden frames from the independent Python encoder (cantools + autosar-e2e), regenerated
# whenever the contract or the script changes, so they cannot go stale.
$(BUILD)/gen/canrx_golden.h: tests/unit/canrx/gen_canrx_golden.py proto/cuff.dbc | $(PY)
	@mkdir -p $(@D)
	@echo "  GEN $@"
	@$(PY) tests/unit/canrx/gen_canrx_golden.py $@
$(call objs,san,tests/unit/canrx/test_canrx.c): $(BUILD)/gen/canrx_golden.h
