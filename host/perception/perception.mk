# host/perception: cuff module poses, ToF/capacitive point cloud, closest points to link capsules.
# Other parts link $(PERC_SRCS) together with $(KIN_SRCS).

PERC_SRCS := host/perception/perc_model.c host/perception/perc_cloud.c host/perception/perc_closest.c

$(eval $(call c_unit_test,test_perc,tests/unit/perception/test_perc.c $(PERC_SRCS) $(KIN_SRCS) $(XRNG_SRCS),))
$(eval $(call c_unit_test,test_perc_golden,tests/unit/perception/test_perc_golden.c $(PERC_SRCS) $(KIN_SRCS),))

# Golden data from numpy and proto/cuffdesc.py; only the golden test waits for it.
PERC_GOLDEN := $(BUILD)/gen/perc_golden.h
$(PERC_GOLDEN): tests/py/kin/gen_perc_golden.py tests/py/kin/iiwa_oracle.py proto/cuffdesc.py proto/cuffs.json | $(PY)
	@echo "  GEN $@"
	@$(PY) tests/py/kin/gen_perc_golden.py $@
$(call objs,san,tests/unit/perception/test_perc_golden.c): $(PERC_GOLDEN)
