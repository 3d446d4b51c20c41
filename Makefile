# Top-level build of the proximity-aware impedance control system.
#
#   make            build every program and library (nothing to do when nothing changed)
#   make deps       install Debian packages and the project venv (idempotent)
#   make test       deps, build, then every test suite (C unit, Python, MCU, CAN on vcan)
#   make demo       deps, build, then the main job
#
# Each part of the product has its own fragment (<part>/<part>.mk) that adds its
# programs and tests with the macros of mk/rules.mk; this file only wires them up.

.DEFAULT_GOAL := all
SHELL := /bin/bash

include mk/config.mk
include mk/rules.mk

# Parts: proto/ first (it generates code the others include), then every fragment of the
# other parts, one per module folder (common/common.mk, firmware/firmware.mk, host/qp/qp.mk, ...),
# and docs/docs.mk (the figures of docs/).
include proto/proto.mk
include $(sort $(filter-out proto/proto.mk,$(wildcard proto/*.mk)) $(wildcard common/*.mk firmware/*.mk firmware/*/*.mk host/*.mk host/*/*.mk \
                         sim/*.mk sim/*/*.mk tests/*.mk tests/*/*.mk tests/*/*/*.mk tools/*.mk docs/*.mk))

# Rules whose sources span several parts (e.g. robot-host) are evaluated once every fragment
# has defined its source lists: a fragment appends the name of a `define` block to DEFERRED.
$(foreach d,$(DEFERRED),$(eval $(call $(d))))

.PHONY: all deps test test-c test-py test-can test-mcu test-fuzz demo clean help

all: $(GENERATED) $(ALL_PROGRAMS) $(ALL_LIBS)

deps:
	@tools/deps/install

# Build the sanitizer-instrumented unit tests and the programs, then run every suite.
# tools/run-tests runs each suite even when an earlier one failed and exits non-zero
# if any did.
test: deps
	@$(MAKE) -j2 --no-print-directory all unit-tests
	@tools/run-tests

test-c: unit-tests
	@tools/run-tests c

test-py: all
	@tools/run-tests py

test-can: all
	@tools/run-tests can

test-mcu:
	@tools/run-tests mcu

test-fuzz:
	@tools/run-tests fuzz

unit-tests: $(UNIT_TESTS)

demo: deps
	@$(MAKE) -j2 --no-print-directory all
	@tools/demo

clean:
	rm -rf $(BUILD)

help:
	@sed -n '3,8p' Makefile

# Every object waits for the generated code (the list is complete only here, after the parts).
.PHONY: generated
generated: $(GENERATED)

# Header dependencies recorded by -MMD.
-include $(ALL_OBJS:.o=.d)
