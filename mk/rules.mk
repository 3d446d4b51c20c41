# Build macros every part uses. A part's fragment says *what* to build; this file says *how*.
#
#   $(eval $(call add_variant,NAME,EXTRA_CFLAGS))
#       a compile flavour: objects of SRC.c go to build/obj/NAME/SRC.o.
#       Predefined: native (the product) and san (ASan + UBSan, for tests).
#   $(eval $(call c_program,NAME,SRCS,LIBS[,VARIANT]))
#       build/bin/NAME from SRCS compiled in VARIANT (default native); part of `make`.
#   $(eval $(call c_shared_lib,NAME,SRCS,LIBS))
#       build/lib/libNAME.so from SRCS compiled in the pic variant (the native flags and
#       -fPIC), for the Python tools that load C with ctypes; part of `make`.
#   $(eval $(call c_unit_test,NAME,SRCS,LIBS[,VARIANT]))
#       build/tests/NAME, a cmocka test compiled in VARIANT (default san), run by `make test`.
#       VARIANT tsan: ThreadSanitizer instead of ASan + UBSan (the two cannot be combined), for a
#       second build of the tests of code that runs on two threads.
#   $(call objs,VARIANT,SRCS)
#       the object files of SRCS in VARIANT.
#
# Files `make` builds that are neither programs nor libraries (e.g. the plant's compiled models)
# are appended to ALL_DATA. Generated headers/sources are appended to GENERATED; every object waits for them
# (order-only), and -MMD dependency files track them afterwards.

ALL_PROGRAMS :=
ALL_LIBS     :=
ALL_DATA     :=
UNIT_TESTS   :=
ALL_OBJS     :=
GENERATED    :=
VARIANTS     :=
DEFERRED     :=

objs = $(patsubst %.c,$(BUILD)/obj/$(1)/%.o,$(2))

# Each variant's compile flags are kept in build/obj/VARIANT/.flags, rewritten (at parse
# time) only when they change; its objects depend on that file, so `make OPT=-O0` or a new
# warning flag rebuilds what it affects, and an unchanged build stays "nothing to be done".
flags_stamp = $(shell mkdir -p $(BUILD)/obj/$(1) && printf '%s\n' '$(2)' | cmp -s - $(BUILD)/obj/$(1)/.flags || printf '%s\n' '$(2)' > $(BUILD)/obj/$(1)/.flags)

define add_variant
VARIANTS += $(1)
VCFLAGS_$(1) := $(2)
$$(call flags_stamp,$(1),$$(CC) $$(CFLAGS) $$(VCFLAGS_$(1)))
$(BUILD)/obj/$(1)/%.o: %.c $(BUILD)/obj/$(1)/.flags | generated
	@mkdir -p $$(@D)
	@echo "  CC [$(1)] $$<"
	@$$(CC) $$(CPPFLAGS) $$(CFLAGS) $$(VCFLAGS_$(1)) -MMD -MP -c $$< -o $$@
endef

define c_program
ALL_PROGRAMS += $(BUILD)/bin/$(1)
ALL_OBJS += $(call objs,$(or $(4),native),$(2))
$(BUILD)/bin/$(1): $(call objs,$(or $(4),native),$(2))
	@mkdir -p $$(@D)
	@echo "  LD $$@"
	@$$(CC) $$(LDFLAGS) $$(VCFLAGS_$(or $(4),native)) $$^ -o $$@ $(3) $$(LDLIBS)
endef

define c_shared_lib
ALL_LIBS += $(BUILD)/lib/lib$(1).so
ALL_OBJS += $(call objs,pic,$(2))
$(BUILD)/lib/lib$(1).so: $(call objs,pic,$(2))
	@mkdir -p $$(@D)
	@echo "  LD $$@"
	@$$(CC) -shared $$(LDFLAGS) $$^ -o $$@ $(3) $$(LDLIBS)
endef

define c_unit_test
UNIT_TESTS += $(BUILD)/tests/$(1)
ALL_OBJS += $(call objs,$(or $(4),san),$(2))
$(BUILD)/tests/$(1): $(call objs,$(or $(4),san),$(2))
	@mkdir -p $$(@D)
	@echo "  LD $$@"
	@$$(CC) $$(if $$(filter tsan,$(4)),$$(TSANFLAGS),$$(SANFLAGS)) $$(LDFLAGS) $$^ -o $$@ $(3) $$(CMOCKA_LIBS) $$(LDLIBS)
endef

$(eval $(call add_variant,native,))
$(eval $(call add_variant,san,$(SANFLAGS)))
$(eval $(call add_variant,tsan,$(TSANFLAGS)))
$(eval $(call add_variant,pic,-fPIC))

# The venv's generators: a clear word instead of "No rule to make target".
$(VENV)/bin/%:
	@echo "error: $@ is missing; run 'make deps' first to install the project venv" >&2
	@false
