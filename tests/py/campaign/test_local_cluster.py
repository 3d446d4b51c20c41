"""The LocalCluster tools/campaign starts: its worker processes run with the dashboard's
housekeeping made rarer (campaign.QUIET_CLUSTER), and the client's own settings are left as they were."""
import dask
import distributed  # noqa: F401  (loads its config defaults)

from cufftools.campaign import QUIET_CLUSTER, _client


def _worker_config():
    import dask
    return {k: dask.config.get(k) for k in ("distributed.worker.profile.enabled",
                                            "distributed.worker.memory.monitor-interval",
                                            "distributed.admin.system-monitor.interval",
                                            "distributed.admin.tick.interval")}


def test_workers_run_with_the_quiet_settings():
    before = _worker_config()
    client, cluster, where = _client(2, None)
    try:
        seen = client.run(_worker_config)
    finally:
        client.close()
        cluster.close()
    assert "LocalCluster of 2 worker processes" in where
    assert len(seen) == 2
    for cfg in seen.values():
        assert cfg == {k: QUIET_CLUSTER[k] for k in cfg}, cfg
    assert QUIET_CLUSTER["distributed.worker.profile.enabled"] is False
    assert _worker_config() == before   # the client process's config is untouched
    assert dask.config.get("distributed.worker.profile.enabled") is True
