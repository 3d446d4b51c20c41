# LCM telemetry types (proto/*.lcm): lcm-gen from the venv's lcm wheel makes C and Python code
# under build/gen/lcm/. A stamp stands for each language's set of outputs.

LCM_TYPES     := $(wildcard proto/*.lcm)
LCM_GEN_DIR   := $(BUILD)/gen/lcm
LCM_C_STAMP   := $(LCM_GEN_DIR)/c.stamp
LCM_PY_STAMP  := $(LCM_GEN_DIR)/python.stamp

$(LCM_C_STAMP): $(LCM_TYPES) | $(LCM_GEN)
	@echo "  LCM-GEN C $(LCM_TYPES)"
	@rm -rf $(LCM_GEN_DIR)/c && mkdir -p $(LCM_GEN_DIR)/c
	@$(LCM_GEN) --c --c-cpath $(LCM_GEN_DIR)/c --c-hpath $(LCM_GEN_DIR)/c $(LCM_TYPES)
	@touch $@

$(LCM_PY_STAMP): $(LCM_TYPES) | $(LCM_GEN)
	@echo "  LCM-GEN Python $(LCM_TYPES)"
	@rm -rf $(LCM_GEN_DIR)/python && mkdir -p $(LCM_GEN_DIR)/python
	@$(LCM_GEN) --python --ppath $(LCM_GEN_DIR)/python $(LCM_TYPES)
	@touch $@

GENERATED += $(LCM_C_STAMP) $(LCM_PY_STAMP)
# The generated C sources, for programs that publish telemetry.
LCM_C_SRCS = $(wildcard $(LCM_GEN_DIR)/c/*.c)
