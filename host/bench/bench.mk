# host/bench: the whole control-cycle compute benchmark (issue 4 item 8, second half).
#
# bench-cycle replays a scenario kinematically (analytic ToF ray casts and capacitive model
# against the scenario's obstacles) and times ctrl_step and its parts; `make bench-host` runs
# it after the QP table (host/qp/qp.mk). Its sources span host/ctrl's HOST_CORE_SRCS (lazy, and
# completed by fragments read after this one), host/app's scenario-to-settings code, host/config
# and the scenario loader, so the rules are evaluated after every fragment (DEFERRED).

BENCH_CYCLE_SRCS = host/bench/bench_cycle_main.c host/bench/bc_replay.c host/bench/bc_scene.c \
                   host/bench/bc_timing.c host/app/compose_config.c host/app/rt_pace.c firmware/node/fw_cfg.c \
                   sim/scenario/scen.c sim/scenario/scen_file.c sim/sensors/sens.c sim/sensors/sens_dist.c \
                   $(XRNG_SRCS) $(HOST_CONFIG_SRCS) $(HOST_CONFIG_CTRL_SRCS) $(HOST_CORE_SRCS)

# The controller's unit test (host/ctrl: trajectory and ctrl_step).
TEST_CTRL_SRCS = tests/unit/ctrl/test_ctrl.c $(HOST_CORE_SRCS)

define bench_cycle_rules
$(call c_program,bench-cycle,$(sort $(BENCH_CYCLE_SRCS)),$(MUJOCO_LIBS) -linih)
$(call c_unit_test,test_ctrl,$(sort $(TEST_CTRL_SRCS)),)
endef
DEFERRED += bench_cycle_rules

# Two runs: the approach scenario as the paper runs it (collision avoidance off), and the same
# replay with every optional part of the cycle switched on (collision-avoidance rows in the QP,
# safe-configuration term), the heavier case the 50 us target must also hold for.
# BENCH_CYCLE_FLAGS adds options to both, e.g. BENCH_CYCLE_FLAGS='--fifo 10' (as root) to time
# under SCHED_FIFO like a real-time controller thread (docs/benchmarks.md).
BENCH_CYCLE_FLAGS ?=
.PHONY: bench-cycle-run
bench-cycle-run: $(BUILD)/bin/bench-cycle
	@$(BUILD)/bin/bench-cycle --scenario sim/scenarios/approach.ini $(BENCH_CYCLE_FLAGS)
	@$(BUILD)/bin/bench-cycle --scenario sim/scenarios/approach.ini $(BENCH_CYCLE_FLAGS) \
	    --set controller.collision_avoidance=on --set controller.safecfg=on

# bench-host (host/qp/qp.mk) prints the QP table, then these. Prerequisites run in the order
# the fragments are read (host/bench before host/qp), so when bench-host is asked for, this
# part waits for bench-qp: the tables come out in that order, and never overlap under -j,
# where they would also slow each other down.
bench-host: bench-cycle-run
ifneq ($(filter bench-host,$(MAKECMDGOALS)),)
bench-cycle-run: | bench-qp
endif
