# common/: code the host and the simulation share that belongs to neither (no dependency on
# host/, sim/ or firmware/; the firmware's Linux-side bench uses it too). Read before every
# other part's fragment.

# Table-driven INI keys: the host's configuration and the simulated world each own sections
# of one scenario file (host/config, sim/scenario).
INI_KEYS_SRCS := common/ini_keys.c

# The one seeded PRNG (xoshiro256** seeded by splitmix64): the plant's noise streams, the
# benchmarks' inputs and sensor model, the unit tests' random inputs. XRNG_CORE_SRCS is the
# generator and its integer draws alone, free of floating point, for the fixed-point
# firmware's bench (compiled with -mgeneral-regs-only).
XRNG_CORE_SRCS := common/xrng.c
XRNG_SRCS      := $(XRNG_CORE_SRCS) common/xrng_real.c

# The one percentile of the benchmarks (nearest rank; integer arithmetic but for the sort of
# doubles, so the fixed-point firmware's bench links it too).
PCTL_SRCS := common/pctl.c

# The one Cholesky factorisation and solve (M(q): the modal damping, the effective mass).
CHOL_SRCS := common/chol.c

$(eval $(call c_unit_test,test_chol,tests/unit/common/test_chol.c $(CHOL_SRCS) $(XRNG_SRCS),))
$(eval $(call c_unit_test,test_xrng,tests/unit/common/test_xrng.c $(XRNG_SRCS),))
$(eval $(call c_unit_test,test_pctl,tests/unit/common/test_pctl.c $(PCTL_SRCS) $(XRNG_SRCS),))
