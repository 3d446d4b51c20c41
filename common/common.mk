# common/: code the host and the simulation share that belongs to neither (no dependency on
# host/ or sim/). Read before every other part's fragment.

# Table-driven INI keys: the host's configuration and the simulated world each own sections
# of one scenario file (host/config, sim/scenario).
INI_KEYS_SRCS := common/ini_keys.c

# The one seeded PRNG (xoshiro256** seeded by splitmix64): the plant's noise streams, the
# benchmark's sensor model, the unit tests' random inputs.
XRNG_SRCS := common/xrng.c
