# proto/: the wire contracts and the cuff description. Everything generated from them
# lands in build/gen/ and is listed in GENERATED.

CUFF_DESC_HEADERS := $(BUILD)/gen/cuff_desc.h $(BUILD)/gen/cuff_geom.h
$(CUFF_DESC_HEADERS) &: proto/cuffs.json proto/cuffdesc.py proto/gen_cuff_desc.py | $(PY)
	@echo "  GEN $(CUFF_DESC_HEADERS)"
	@$(PY) proto/gen_cuff_desc.py $< $(BUILD)/gen
GENERATED += $(CUFF_DESC_HEADERS)
