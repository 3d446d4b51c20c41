# Toolchain, flags and locations shared by every part.

BUILD    := build
VENV     := .venv
PY       := $(VENV)/bin/python

CC       := gcc
CSTD     := -std=c11
WARN     := -Wall -Wextra -Werror -Wshadow -Wstrict-prototypes -Wmissing-prototypes
# -O3, not -O2: GCC 12 at -O2 vectorises only loops that need no scalar epilogue, and the
# controller's 7-joint loops all need one; -O3 vectorises them (without reassociating floating
# point, so results are unchanged) and takes a quarter off the control cycle (docs/benchmarks.md).
OPT      := -O3 -g
CPPFLAGS  = -D_POSIX_C_SOURCE=200809L -I. -I$(BUILD)/gen -I$(BUILD)/gen/lcm/c $(LCM_CFLAGS)
CFLAGS   := $(CSTD) $(WARN) $(OPT)
LDFLAGS  :=
LDLIBS   := -lm

# Sanitizer flavour used by the unit tests: AddressSanitizer + UndefinedBehaviorSanitizer,
# any UB report is fatal.
SANFLAGS := -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer
TSANFLAGS := -fsanitize=thread -fno-omit-frame-pointer

# LCM 1.5.3: C library, headers, lcm-gen and lcm.jar all come from the venv's lcm wheel.
# (Lazy '=' so that a tree without a venv can still run `make deps`.)
SITE_PACKAGES = $(firstword $(wildcard $(VENV)/lib/python3*/site-packages))
LCM_PREFIX    = $(SITE_PACKAGES)
LCM_CFLAGS    = $(if $(LCM_PREFIX),-isystem $(LCM_PREFIX)/include)
LCM_LIBS      = -L$(abspath $(LCM_PREFIX))/lib -Wl,-rpath,$(abspath $(LCM_PREFIX))/lib -llcm
LCM_GEN       = $(VENV)/bin/lcm-gen
LCM_JAR       = $(LCM_PREFIX)/share/java/lcm.jar
CANTOOLS      = $(VENV)/bin/cantools

# MuJoCo 2.2.2 from Debian's libmujoco-dev.
MUJOCO_CFLAGS :=
MUJOCO_LIBS   := -lmujoco

CMOCKA_LIBS   := -lcmocka
