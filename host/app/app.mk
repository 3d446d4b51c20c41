# host/app: robot-host, the running system (plant + cuff bus + controller + telemetry).
# Its sources span every module, so its rules are evaluated after all fragments (DEFERRED).

HOST_APP_SRCS := host/app/robot_host_main.c host/app/compose.c host/app/compose_config.c host/app/hil_bus.c \
                 host/app/rh_run.c host/supervisor/supervisor.c host/app/stats.c host/app/publish.c host/app/telem.c \
                 host/app/rt_pace.c host/app/nmt_master.c host/app/bringup.c host/app/rx_drain.c \
                 host/app/run_verdict.c

# LCM's generated C and the cantools code are not ours: compiled without -Wshadow and friends.
$(eval $(call add_variant,gen,-Wno-shadow -Wno-missing-prototypes -Wno-strict-prototypes -Wno-unused-parameter))

# The firmware runs in-process in SIL mode: its default (fixed-point) build, like cuff-node's.
ROBOT_HOST_SRCS = $(sort $(HOST_APP_SRCS) $(HOST_CONFIG_CTRL_SRCS) $(HOST_CORE_SRCS) $(CANRX_SRCS) $(FW_SRCS) $(SIM_SRCS) $(SIM_RIG_SRCS))
define robot_host_rules
$(call c_program,robot-host,$(ROBOT_HOST_SRCS),$(LCM_LIBS) $(SIM_LIBS))
$(BUILD)/bin/robot-host: $(call objs,gen,$(LCM_C_SRCS)) | $(SIM_MODEL)
$(call objs,native,host/app/robot_host_main.c): CPPFLAGS += -DROBOT_HOST_MODEL_DEFAULT='"$(abspath $(SIM_MODEL))"'
endef
DEFERRED += robot_host_rules

# Whether a finished run is a result, from counters (no LCM, no plant).
$(eval $(call c_unit_test,test_run_verdict,tests/unit/app/test_run_verdict.c host/app/run_verdict.c,))

# The real-time pacing on a fake clock (no LCM, no plant).
$(eval $(call c_unit_test,test_rt_pace,tests/unit/app/test_rt_pace.c host/app/rt_pace.c,))

# The supervisor alone: no LCM, no clock (it returns its events).
define supervisor_test_rules
$(call c_unit_test,test_supervisor,tests/unit/supervisor/test_supervisor.c host/supervisor/supervisor.c $(CANRX_SRCS))
endef
DEFERRED += supervisor_test_rules

define nmt_master_test_rules
$(call c_unit_test,test_nmt_master,tests/unit/app/test_nmt_master.c host/app/nmt_master.c $(CANRX_SRCS))
endef
DEFERRED += nmt_master_test_rules

define telem_test_rules
$(call c_unit_test,test_telem,tests/unit/app/test_telem.c host/app/telem.c,$(LCM_LIBS))
$(BUILD)/tests/test_telem: $(call objs,gen,$(LCM_C_SRCS))
endef
DEFERRED += telem_test_rules

# SIL speed (issue 6): robot-host --sil on every scenario, real-time factor and cycle time,
# with the MuJoCo plant alone beside it (tools/bench-sil; a tool, not a test).
.PHONY: bench-sil
bench-sil: $(BUILD)/bin/robot-host $(BUILD)/bin/bench-plant $(GENERATED)
	@$(PY) tools/bench-sil $(BENCH_SIL_FLAGS)

# Real-time pacing (issue 11 item 7): robot-host --sil --realtime with clock_nanosleep alone and
# with the spin margin, normal and SCHED_FIFO, round robin; wake-up jitter median / p99, overruns,
# missed slots (tools/bench-rt; a tool, not a test). BENCH_RT_FLAGS adds options, e.g.
# BENCH_RT_FLAGS='--runs 9 --spin-us 0,50,100,150,200'.
.PHONY: bench-rt
bench-rt: $(BUILD)/bin/robot-host $(GENERATED)
	@$(PY) tools/bench-rt $(BENCH_RT_FLAGS)
