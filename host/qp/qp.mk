# host/qp: the dense QP solver, its JSON-lines CLI and its unit tests (its benchmark,
# qp-bench, is host/bench's).

QP_SRCS      := host/qp/qp.c
QP_JSON_SRCS := host/qp/qp_json.c

$(eval $(call c_program,qp-solve,host/qp/qp_solve_main.c $(QP_SRCS) $(QP_JSON_SRCS),-lcjson))
$(eval $(call c_unit_test,test_qp,tests/unit/qp/test_qp.c $(QP_SRCS) $(XRNG_SRCS),))
$(eval $(call c_unit_test,test_qp_json,tests/unit/qp/test_qp_json.c $(QP_SRCS) $(QP_JSON_SRCS) $(XRNG_SRCS),-lcjson))
