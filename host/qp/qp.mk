# host/qp: the dense QP solver, its JSON-lines CLI, its unit tests and its benchmark.

QP_SRCS      := host/qp/qp.c
QP_JSON_SRCS := host/qp/qp_json.c

$(eval $(call c_program,qp-solve,host/qp/qp_solve_main.c $(QP_SRCS) $(QP_JSON_SRCS),-lcjson))
$(eval $(call c_unit_test,test_qp,tests/unit/qp/test_qp.c $(QP_SRCS),))
$(eval $(call c_unit_test,test_qp_json,tests/unit/qp/test_qp_json.c $(QP_SRCS) $(QP_JSON_SRCS),-lcjson))

# Benchmark: qp-bench records the controller's own QPs (kinematics + perception + reactive
# builder in closed loop) and times our solver; tools/bench-qp adds daqp, osqp, quadprog.
# bench-host is the whole host benchmark: the full-cycle part hangs further prerequisites
# on it (bench-host: bench-cycle) from its own fragment.
$(eval $(call c_program,qp-bench,host/qp/qp_bench.c $(QP_SRCS) $(QP_JSON_SRCS) host/reactive/reactive.c $(KIN_SRCS) $(PERC_SRCS),-lcjson))

.PHONY: bench-qp bench-host
bench-qp: $(BUILD)/bin/qp-bench
	@$(PY) tools/bench-qp

bench-host: bench-qp
