# host/safecfg: safe joint configuration term (section V, Appendix I). Links with
# $(KIN_SRCS) and $(PERC_SRCS) (included earlier: fragments are included in sorted order).
# sc_result.f_lin is the -J_mc^T w2 that host/reactive takes as f_extra.

SAFECFG_SRCS := host/safecfg/sc.c
SC_SRCS := $(SAFECFG_SRCS)

$(eval $(call c_unit_test,test_safecfg,tests/unit/safecfg/test_safecfg.c $(SAFECFG_SRCS) $(PERC_SRCS) $(KIN_SRCS) $(XRNG_SRCS),))
