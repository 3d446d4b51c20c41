"""campaign.warm_up, run on every worker before the samples: it says whether the worker reads
logs with the C index (build/lib/liblcmlog_index.so), which tools/campaign warns about when a
worker lacks it."""
from cufftools import campaign
from telemetry import fastlog


def test_warm_up_reports_the_log_index(monkeypatch):
    assert campaign.warm_up() is True, f"{fastlog.INDEX_LIBRARY} is missing: run make"
    monkeypatch.setattr(fastlog, "index_library", lambda: None)
    assert campaign.warm_up() is False
