# host/safecfg: safe joint configuration term (section V, Appendix I). Links with
# $(KIN_SRCS) and $(PERC_SRCS) (included earlier: fragments are included in sorted order).

SC_SRCS := host/safecfg/sc.c

$(eval $(call c_unit_test,test_safecfg,tests/unit/safecfg/test_safecfg.c $(SC_SRCS) $(PERC_SRCS) $(KIN_SRCS),))
