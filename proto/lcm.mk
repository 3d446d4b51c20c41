# LCM telemetry types (proto/*.lcm): lcm-gen from the venv's lcm wheel makes C, Python and Java
# code under build/gen/lcm/. A stamp stands for each language's set of outputs.

LCM_TYPES     := $(wildcard proto/*.lcm)
LCM_STRUCTS   := $(shell sed -n 's/^struct[[:space:]]\{1,\}\([a-z0-9_]\{1,\}\).*/\1/p' $(LCM_TYPES))
LCM_GEN_DIR   := $(BUILD)/gen/lcm
LCM_C_STAMP   := $(LCM_GEN_DIR)/c.stamp
LCM_PY_STAMP  := $(LCM_GEN_DIR)/python.stamp
LCM_TYPES_JAR := $(LCM_GEN_DIR)/cuffsafe-types.jar

# The generated C sources, for programs that publish telemetry (compile them in the `gen` variant).
LCM_C_SRCS := $(patsubst %,$(LCM_GEN_DIR)/c/cuffsafe_%.c,$(LCM_STRUCTS))
$(LCM_C_SRCS): $(LCM_C_STAMP) ;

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

# Java types for lcm-spy (tools/lcm-spy puts this jar on its classpath).
$(LCM_TYPES_JAR): $(LCM_TYPES) | $(LCM_GEN)
	@echo "  LCM-GEN Java $(LCM_TYPES) -> $@"
	@rm -rf $(LCM_GEN_DIR)/java && mkdir -p $(LCM_GEN_DIR)/java/classes
	@$(LCM_GEN) --java --jpath $(LCM_GEN_DIR)/java/src $(LCM_TYPES)
	@javac -nowarn -cp $(LCM_JAR) -d $(LCM_GEN_DIR)/java/classes $$(find $(LCM_GEN_DIR)/java/src -name '*.java')
	@jar cf $@ -C $(LCM_GEN_DIR)/java/classes .

GENERATED += $(LCM_C_STAMP) $(LCM_PY_STAMP)
ALL_LIBS  += $(LCM_TYPES_JAR)
