# host/kin: robot model constants, forward kinematics, Jacobians, g(q), M(q) of the iiwa 7.
# Other parts link these sources: $(KIN_SRCS).

KIN_SRCS := host/kin/kin_model.c host/kin/kin_fk.c host/kin/kin_dyn.c $(CHOL_SRCS)

$(eval $(call c_unit_test,test_kin,tests/unit/kin/test_kin.c $(KIN_SRCS) $(XRNG_SRCS),))
$(eval $(call c_unit_test,test_kin_golden,tests/unit/kin/test_kin_golden.c $(KIN_SRCS),))

# Golden data from the numpy oracle (tests/py/kin), only the golden test waits for it.
KIN_GOLDEN := $(BUILD)/gen/kin_golden.h
$(KIN_GOLDEN): tests/py/kin/gen_golden.py tests/py/kin/iiwa_oracle.py | $(PY)
	@echo "  GEN $@"
	@$(PY) tests/py/kin/gen_golden.py $@
$(call objs,san,tests/unit/kin/test_kin_golden.c): $(KIN_GOLDEN)
