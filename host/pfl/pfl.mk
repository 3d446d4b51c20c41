# host/pfl: power and force limiting, ISO/TS 15066 Annex A.3's two-body model (pure arithmetic).
# The controller (host/ctrl) bounds each closest point's approach speed with it.

PFL_SRCS := host/pfl/pfl.c

$(eval $(call c_unit_test,test_pfl,tests/unit/pfl/test_pfl.c $(PFL_SRCS),))
