# sim/: the MuJoCo 2.2 plant (model, plant interface, sensor physics, scenarios) and its tools.

SIM_MODEL := $(BUILD)/gen/sim/iiwa7_cuffs.xml
$(SIM_MODEL): sim/models/iiwa7.xml proto/cuffs.json sim/models/gen_model.py proto/cuffdesc.py | $(PY)
	@echo "  GEN $@"
	@$(PY) sim/models/gen_model.py sim/models/iiwa7.xml proto/cuffs.json $@
# The same with a body-region surrogate per obstacle slot, loaded by the plant only for a
# scenario with a body-region obstacle; and the plain-mass test rig of test_sim_body_region.
SIM_MODEL_BODY := $(BUILD)/gen/sim/iiwa7_cuffs_body.xml
$(SIM_MODEL_BODY): sim/models/iiwa7.xml proto/cuffs.json sim/models/gen_model.py proto/cuffdesc.py | $(PY)
	@echo "  GEN $@"
	@$(PY) sim/models/gen_model.py --body-regions sim/models/iiwa7.xml proto/cuffs.json $@
SIM_STRIKER := $(BUILD)/gen/sim/body_region_striker.xml
$(SIM_STRIKER): sim/models/gen_model.py | $(PY)
	@echo "  GEN $@"
	@$(PY) sim/models/gen_model.py --striker $@
GENERATED += $(SIM_MODEL) $(SIM_MODEL_BODY) $(SIM_STRIKER)
# The plant's two models compiled to MuJoCo's binary format (MJB) beside their XML: the plant
# loads X.mjb for X.xml when it is at least as new (sim/plant/plant_mujoco.c), in 0.02 ms where
# parsing and compiling the XML took 1-5 ms per model and run.
SIM_MJB := $(patsubst %.xml,%.mjb,$(SIM_MODEL) $(SIM_MODEL_BODY))
$(BUILD)/gen/sim/%.mjb: $(BUILD)/gen/sim/%.xml $(BUILD)/bin/model-compile
	@echo "  MJB $@"
	@$(BUILD)/bin/model-compile $< $@
ALL_DATA += $(SIM_MJB)
$(eval $(call c_program,model-compile,sim/tools/model_compile.c,$(MUJOCO_LIBS)))

# build/gen/stimulus.c: cantools' packers for proto/stimulus.dbc (proto/can.mk makes it).
# A scenario file's controller sections are host/config's (HOST_CONFIG_SRCS: the key reader
# alone, not the controller).
SIM_SRCS := $(XRNG_SRCS) sim/sensors/sens_dist.c sim/sensors/sens.c sim/sensors/stim_enc.c \
            sim/scenario/scen.c sim/scenario/scen_file.c $(HOST_CONFIG_SRCS) \
            sim/plant/plant_mujoco.c sim/plant/plant_cull.c sim/plant/plant_body.c \
            $(BUILD)/gen/stimulus.c
SIM_LIBS := $(MUJOCO_LIBS) -linih
# The simulated rig around the plant (sim/rig): the plant as robot-host's world, the stimulus
# path to the nodes (SocketCAN, or the nodes' firmware in-process). Linked by robot-host only
# (sil_nodes needs the firmware's sources, FW_SRCS).
SIM_RIG_SRCS := sim/rig/rig_world.c sim/rig/plant_thread.c sim/rig/sil_nodes.c sim/rig/stim_socketcan.c common/socketcan.c

$(eval $(call c_program,plant-run,sim/tools/plant_run.c sim/tools/pd_hold.c $(SIM_SRCS),$(SIM_LIBS)))
# bench-plant --replay reads robot-host's LCM log (sim/tools/torque_log.c): LCM and its C types.
$(eval $(call c_program,bench-plant,sim/tools/bench_plant.c sim/tools/pd_hold.c sim/tools/torque_log.c $(PCTL_SRCS) $(SIM_SRCS),$(SIM_LIBS) $(LCM_LIBS)))
$(BUILD)/bin/bench-plant: $(call objs,gen,$(LCM_C_SRCS))

$(eval $(call c_unit_test,test_sim_model,tests/unit/sim/test_model.c $(SIM_SRCS),$(SIM_LIBS)))
$(eval $(call c_unit_test,test_sim_scen,tests/unit/sim/test_scen.c $(SIM_SRCS),$(SIM_LIBS)))
$(eval $(call c_unit_test,test_sim_sens,tests/unit/sim/test_sens.c $(SIM_SRCS),$(SIM_LIBS)))
$(eval $(call c_unit_test,test_sim_stim,tests/unit/sim/test_stim.c $(BUILD)/gen/stimulus_fw.c $(SIM_SRCS),$(SIM_LIBS)))
$(eval $(call c_unit_test,test_sim_body_region,tests/unit/sim/test_body_region.c sim/plant/plant_body.c,$(MUJOCO_LIBS)))
$(eval $(call c_unit_test,test_sim_plant,tests/unit/sim/test_plant.c sim/tools/pd_hold.c $(SIM_SRCS),$(SIM_LIBS)))
$(BUILD)/tests/test_sim_plant: | $(SIM_MJB)   # it checks the plant loads them
$(eval $(call c_unit_test,test_sim_plant_thread,tests/unit/sim/test_plant_thread.c sim/rig/plant_thread.c sim/tools/pd_hold.c $(SIM_SRCS),$(SIM_LIBS)))
# and under ThreadSanitizer: a part read before the plant thread is done with it is a race
$(eval $(call c_unit_test,test_sim_plant_thread_tsan,tests/unit/sim/test_plant_thread.c sim/rig/plant_thread.c sim/tools/pd_hold.c $(SIM_SRCS),$(SIM_LIBS),tsan))

# The host's kinematics (host/kin, KIN_SRCS) against MuJoCo: FK to 1e-6 m, gravity.
ifneq ($(KIN_SRCS),)
$(eval $(call c_unit_test,test_sim_kin,tests/unit/sim/test_kin_vs_mujoco.c $(XRNG_SRCS) $(KIN_SRCS),$(MUJOCO_LIBS)))
# The robot itself against the two-body closed form of ISO/TS 15066 Annex A (issue 13 item 2).
$(eval $(call c_unit_test,test_sim_body_region_robot,tests/unit/sim/test_body_region_robot.c $(SIM_SRCS) $(KIN_SRCS),$(SIM_LIBS)))
SIM_KIN_TEST := $(BUILD)/tests/test_sim_kin $(BUILD)/tests/test_sim_body_region_robot
endif

.PHONY: bench-plant sim
# Native timing of one control step (physics + 32 rays + capacitive model) and the real-time factor.
bench-plant: $(BUILD)/bin/bench-plant $(SIM_MODEL)
	@$(BUILD)/bin/bench-plant --model $(SIM_MODEL)

sim: $(SIM_MODEL) $(BUILD)/bin/plant-run $(BUILD)/bin/bench-plant \
     $(addprefix $(BUILD)/tests/,test_sim_model test_sim_scen test_sim_sens test_sim_stim test_sim_plant \
                                test_sim_body_region) \
     $(SIM_KIN_TEST)
