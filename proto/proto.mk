# proto/: the wire contracts and the cuff description. Everything generated from them
# lands in build/gen/ and is listed in GENERATED.

CUFF_DESC_HEADERS := $(BUILD)/gen/cuff_desc.h $(BUILD)/gen/cuff_geom.h
$(CUFF_DESC_HEADERS) &: proto/cuffs.json proto/cuffdesc.py proto/gen_cuff_desc.py | $(PY)
	@echo "  GEN $(CUFF_DESC_HEADERS)"
	@$(PY) proto/gen_cuff_desc.py $< $(BUILD)/gen
GENERATED += $(CUFF_DESC_HEADERS)

# The ISO/TS 15066 body regions (one table for plant, controller and report).
BODY_REGIONS_HEADER := $(BUILD)/gen/body_regions.h
$(BODY_REGIONS_HEADER): proto/body_regions.json proto/bodyregions.py proto/gen_body_regions.py | $(PY)
	@echo "  GEN $@"
	@$(PY) proto/gen_body_regions.py $< $@
GENERATED += $(BODY_REGIONS_HEADER)
