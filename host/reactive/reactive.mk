# host/reactive: the reactive-motion QP (1)-(4) on top of host/qp.

RX_SRCS := host/reactive/reactive.c host/qp/qp.c

$(eval $(call c_unit_test,test_reactive,tests/unit/reactive/test_reactive.c $(RX_SRCS) $(XRNG_SRCS),))
