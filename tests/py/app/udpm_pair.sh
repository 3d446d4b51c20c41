#!/usr/bin/env bash
# Inside a private network namespace (tools/netns-run): lcm-logger records what robot-host
# publishes on LCM's default transport (udpm, ttl=0). usage: udpm_pair.sh LOG ROBOT_HOST_ARGS...
set -euo pipefail
log=$1; shift
# A large receive buffer: UDP multicast has no flow control, and this machine may be busy.
lcm-logger --lcm-url "udpm://239.255.76.67:7667?ttl=0&recv_buf_size=8388608" -f "$log" &
logger=$!
sleep 0.5
"$@"
sleep 0.5
# The venv's lcm-logger is a Python wrapper around the real binary: stop both (with TERM:
# background jobs of a script ignore SIGINT).
pkill -TERM -P "$logger" || true
kill -TERM "$logger" 2>/dev/null || true
wait "$logger" || true
