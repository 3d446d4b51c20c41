# host/impedance/: variable joint impedance (paper (5), Fig. 4/5) with energy tank ((7)-(9)).
# Pure logic, no I/O, no heap: linked into the controller by whoever builds robot-host
# (sources: $(IMP_SRCS)).

IMP_SRCS := host/impedance/imp.c host/impedance/imp_kmap.c host/impedance/imp_damping.c \
            host/impedance/imp_tank.c host/impedance/imp_kronander.c host/impedance/imp_ttc.c $(CHOL_SRCS)

# Unit tests share a small exact-ZOH mass-spring-damper plant, and draw from common/xrng.
IMP_TEST_SIM := tests/unit/impedance/imp_testsim.c $(XRNG_SRCS)
IMP_TESTS := test_imp_kmap test_imp_damping test_imp_tank test_imp_law test_imp_fig8 test_imp_energy \
             test_imp_kronander test_imp_ttc

$(foreach t,$(IMP_TESTS),$(eval $(call c_unit_test,$(t),tests/unit/impedance/$(t).c $(IMP_TEST_SIM) $(IMP_SRCS),)))

# imp-step: the controller on scripted JSON-line inputs (oracle tests in tests/py/impedance/, plots).
$(eval $(call c_program,imp-step,host/impedance/imp_step_main.c $(IMP_SRCS),-lcjson))
