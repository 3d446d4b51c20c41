#!/usr/bin/env bash
# Inside a private network namespace (tools/netns-run): lcm-logger records what robot-host
# publishes on LCM's default transport (udpm, ttl=0). usage: udpm_pair.sh LOG ROBOT_HOST_ARGS...
set -euo pipefail
log=$1; shift
# A large receive buffer: UDP multicast has no flow control, and this machine may be busy.
url="udpm://239.255.76.67:7667?ttl=0&recv_buf_size=8388608"
lcm-logger --lcm-url "$url" -f "$log" &
logger=$!
# Beside the logger, a subscriber that loses nothing LCM's receive thread read (udpm_count.py):
# lcm-logger keeps LCM's per-subscription queue of 30 messages, which drops silently when a
# burst outruns the logger's handler (seen: 3 of 6305 messages missing from its log, with
# /proc/net/snmp showing no UDP receive error).
python "$(dirname "$0")/udpm_count.py" "$url" "$log.counts.json" &
counter=$!
# robot-host starts once both listen: two UDP sockets on port 7667 (0x1DF3), which LCM opens,
# binds and joins to the group before it reads. A fixed sleep lost the whole run when the
# venv's Python wrapper took longer than it to start (seen at load 2-4: an empty log).
listening() { [[ $(grep -c ':1DF3 ' /proc/net/udp) -ge 2 ]]; }
for _ in $(seq 300); do
    listening && break
    kill -0 "$logger" 2>/dev/null || { echo "udpm_pair: lcm-logger exited before listening" >&2; exit 1; }
    kill -0 "$counter" 2>/dev/null || { echo "udpm_pair: udpm_count.py exited before listening" >&2; exit 1; }
    sleep 0.1
done
listening || { echo "udpm_pair: lcm-logger and udpm_count.py not listening on udp 7667 after 30 s" >&2; exit 1; }
"$@"
# Stop the logger once it has written what robot-host sent: the log stops growing for 0.5 s
# (bounded, 30 s), not after a fixed sleep.
prev=-1
for _ in $(seq 60); do
    size=$(stat -c %s "$log" 2>/dev/null || echo 0)
    [[ $size == "$prev" ]] && break
    prev=$size
    sleep 0.5
done
# The venv's lcm-logger is a Python wrapper around the real binary: stop both (with TERM:
# background jobs of a script ignore SIGINT).
pkill -TERM -P "$logger" || true
kill -TERM "$logger" 2>/dev/null || true
wait "$logger" || true
kill -TERM "$counter"
wait "$counter"
grep Udp: /proc/net/snmp >&2   # the kernel's UDP counters in this namespace (receive errors)
