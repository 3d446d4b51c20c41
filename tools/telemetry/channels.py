"""The telemetry channels and their LCM types (proto/telemetry.lcm, listed at its top).

The types are the package cuffsafe that lcm-gen writes to build/gen/lcm/python/ (proto/lcm.mk);
the venv finds it there through the .pth file `make deps` writes (tools/deps/install)."""
try:
    from cuffsafe import (cycle_t, event_t, impedance_t, manip_t, node_health_t, proximity_t,
                          qp_t, robot_state_t, run_t, world_stats_t)
except ImportError as exc:  # the generated code is a build product, not part of the tree
    raise SystemExit(f"error: the generated LCM Python types (package cuffsafe) are missing: {exc}; "
                     f"run 'make build/gen/lcm/python.stamp' first (and 'make deps' for the venv "
                     f"to find them)") from exc

# One channel per type; robot-host publishes exactly these names.
CHANNELS = {
    "CUFF_ROBOT_STATE": robot_state_t,
    "CUFF_PROXIMITY": proximity_t,
    "CUFF_IMPEDANCE": impedance_t,
    "CUFF_QP": qp_t,
    "CUFF_MANIP": manip_t,
    "CUFF_NODE_HEALTH": node_health_t,
    "CUFF_CYCLE": cycle_t,
    "CUFF_EVENT": event_t,
    "CUFF_RUN": run_t,
    "CUFF_WORLD_STATS": world_stats_t,
}
