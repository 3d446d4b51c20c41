# Validation campaigns (issue 16, docs/campaigns.md): tools/campaign runs a campaigns/*.toml
# file's samples on Dask (a LocalCluster of one worker process per core by default).
#
#   make campaign         the smoke campaign: the first CAMPAIGN_SAMPLES (200) samples of
#                         CAMPAIGN (campaigns/pfl_hand.toml) -> build/campaigns/pfl_hand/; cached,
#                         so a second run redoes nothing (CAMPAIGN_FLAGS='--no-cache' redoes all)
#   make bench-campaign   samples/s and plant-s per wall-s with 1 and 2 workers against the
#                         single-run SIL factor (tools/bench-campaign; a tool, not a test)
CAMPAIGN ?= campaigns/pfl_hand.toml
CAMPAIGN_SAMPLES ?= 200

.PHONY: campaign bench-campaign
campaign: deps
	@$(MAKE) -j2 --no-print-directory all
	@$(PY) tools/campaign run $(CAMPAIGN) --samples $(CAMPAIGN_SAMPLES) $(CAMPAIGN_FLAGS)

bench-campaign: $(BUILD)/bin/robot-host $(GENERATED)
	@$(PY) tools/bench-campaign $(BENCH_CAMPAIGN_FLAGS)
