# host/bench: the benchmark programs of the host controller, the whole control cycle
# (bench-cycle, issue 4 item 8, second half) and one per module (qp-bench, imp-bench,
# perc-bench, canrx-bench): each is its own composition of the modules it times, so no module
# folder links a higher module for a benchmark.
#
# bench-cycle replays a scenario kinematically (analytic ToF ray casts and capacitive model
# against the scenario's obstacles) and times ctrl_step and its parts; `make bench-host` runs
# it after the QP table. Its sources span host/ctrl's HOST_CORE_SRCS (lazy, and completed by
# fragments read after this one), host/app's scenario-to-settings code, host/config and the
# scenario loader. This fragment is read before the modules' own (host/bench sorts before
# host/canrx, host/impedance, host/kin, ...), whose source lists the programs need, so every
# program rule here is evaluated after every fragment (DEFERRED).

# What every benchmark program links: bc_timing (clock, SCHED_FIFO, median / p99 / max of a
# sample) and common/pctl, the one percentile.
BENCH_TIMING_SRCS = host/bench/bc_timing.c $(PCTL_SRCS)

BENCH_CYCLE_SRCS = host/bench/bench_cycle_main.c host/bench/bc_replay.c host/bench/bc_scene.c \
                   $(BENCH_TIMING_SRCS) host/app/compose_config.c host/app/rt_pace.c firmware/node/fw_cfg.c \
                   sim/scenario/scen.c sim/scenario/scen_file.c sim/sensors/sens.c sim/sensors/sens_dist.c \
                   $(XRNG_SRCS) $(HOST_CONFIG_SRCS) $(HOST_CONFIG_CTRL_SRCS) $(HOST_CORE_SRCS)

# The controller's unit test (host/ctrl: trajectory and ctrl_step).
TEST_CTRL_SRCS = tests/unit/ctrl/test_ctrl.c $(HOST_CORE_SRCS)

# The module benchmarks (native; tools, not timed tests):
#   qp-bench     records the controller's own QPs (kinematics + perception + reactive builder
#                in closed loop) and times our solver; tools/bench-qp adds daqp, osqp, quadprog
#   imp-bench    median and p99 of one imp_process() cycle, per damping method
#   perc-bench   the geometry part of the control cycle: median and p99 per function
#   canrx-bench  median and p99 per received frame and per SYNC cycle
QP_BENCH_SRCS     = host/bench/qp_bench.c $(BENCH_TIMING_SRCS) $(RX_SRCS) $(QP_JSON_SRCS) $(KIN_SRCS) $(PERC_SRCS) \
                    $(XRNG_SRCS)
IMP_BENCH_SRCS    = host/bench/imp_bench.c $(BENCH_TIMING_SRCS) $(IMP_SRCS) $(XRNG_SRCS)
PERC_BENCH_SRCS   = host/bench/perc_bench.c $(BENCH_TIMING_SRCS) $(SAFECFG_SRCS) $(PERC_SRCS) $(KIN_SRCS) $(XRNG_SRCS)
CANRX_BENCH_SRCS  = host/bench/canrx_bench.c $(BENCH_TIMING_SRCS) $(CANRX_SRCS) $(BUILD)/gen/cuff_fw.c

define bench_rules
$(call c_program,bench-cycle,$(sort $(BENCH_CYCLE_SRCS)),$(MUJOCO_LIBS) -linih)
$(call c_unit_test,test_ctrl,$(sort $(TEST_CTRL_SRCS)),)
$(call c_program,qp-bench,$(sort $(QP_BENCH_SRCS)),-lcjson)
$(call c_program,imp-bench,$(sort $(IMP_BENCH_SRCS)),)
$(call c_program,perc-bench,$(sort $(PERC_BENCH_SRCS)),)
$(call c_program,canrx-bench,$(sort $(CANRX_BENCH_SRCS)),)
endef
DEFERRED += bench_rules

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

# bench-host is the whole host benchmark: the QP table (bench-qp, docs/qp.md), then the cycle
# figures (bench-cycle-run, docs/benchmarks.md). When bench-host is asked for, the cycle part
# waits for bench-qp: the tables come out in that order, and never overlap under -j, where
# they would also slow each other down.
.PHONY: bench-qp bench-host
bench-qp: $(BUILD)/bin/qp-bench
	@$(PY) tools/bench-qp

bench-host: bench-qp bench-cycle-run
ifneq ($(filter bench-host,$(MAKECMDGOALS)),)
bench-cycle-run: | bench-qp
endif
