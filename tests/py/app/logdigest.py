"""A robot-host LCM log reduced to what must not change when the code is only reorganised:
every message's decoded fields, bit for bit (floats by their exact repr), except the fields
that measure wall-clock time, hashed per channel in blocks of BLOCK messages (so a difference
is located to a block, and the golden files stay small).

usage: python tests/py/app/logdigest.py LOG OUT.json   (record a golden file from a log)

Wall-clock fields (left out): cycle_t mono_us, cycle_us, compute_us, jitter_us,
sensor_to_torque_us; event_t mono_us; qp_t solve_us (measured, wall time). Also left out: the
scenario file's path in run_t.settings_json (where the clone is, not what ran). The golden files in
tests/golden/logdigest/ were recorded before the boundary change of issue 12, from the
SIL lockstep runs tests/py/app/test_determinism.py makes."""
import hashlib
import json
import sys

import lcm
from cuffsafe import (cycle_t, event_t, impedance_t, manip_t, node_health_t, proximity_t, qp_t,
                      robot_state_t, run_t, world_stats_t)

BLOCK = 500
TYPES = {"CUFF_ROBOT_STATE": robot_state_t, "CUFF_PROXIMITY": proximity_t, "CUFF_IMPEDANCE": impedance_t,
         "CUFF_QP": qp_t, "CUFF_MANIP": manip_t, "CUFF_NODE_HEALTH": node_health_t, "CUFF_CYCLE": cycle_t,
         "CUFF_EVENT": event_t, "CUFF_RUN": run_t, "CUFF_WORLD_STATS": world_stats_t}
WALL = {"CUFF_CYCLE": {"mono_us", "cycle_us", "compute_us", "jitter_us", "sensor_to_torque_us"},
        "CUFF_EVENT": {"mono_us"}, "CUFF_QP": {"solve_us"}}


def fields(ch, msg):
    """The message's fields, wall-clock ones left out, in the type's own order."""
    skip = WALL.get(ch, set())
    out = []
    for name in msg.__slots__:
        if name in skip:
            continue
        v = getattr(msg, name)
        if ch == "CUFF_RUN" and name == "settings_json":
            v = json.dumps({k: x for k, x in json.loads(v).items() if k != "scenario_file"})
        out.append((name, [repr(x) for x in v] if isinstance(v, (list, tuple)) else repr(v)))
    return out


def digest(log):
    """{channel: {"count": N, "blocks": [sha256 of each BLOCK messages' fields]}} for the log."""
    acc = {}
    for ev in lcm.EventLog(str(log), "r"):
        t = TYPES.get(ev.channel)
        rec = json.dumps(fields(ev.channel, t.decode(ev.data)) if t else ev.data.hex())
        a = acc.setdefault(ev.channel, {"count": 0, "blocks": [], "h": hashlib.sha256()})
        a["h"].update(rec.encode() + b"\n")
        a["count"] += 1
        if a["count"] % BLOCK == 0:
            a["blocks"].append(a["h"].hexdigest()[:16])
            a["h"] = hashlib.sha256()
    out = {}
    for ch, a in sorted(acc.items()):
        if a["count"] % BLOCK:
            a["blocks"].append(a["h"].hexdigest()[:16])
        out[ch] = {"count": a["count"], "blocks": a["blocks"]}
    return out


def first_difference(golden, got):
    """None, or the first difference as text: a channel missing or extra, a count, a block."""
    for ch in sorted(set(golden) | set(got)):
        if ch not in got:
            return f"channel {ch} missing from the log"
        if ch not in golden:
            return f"channel {ch} not in the golden log"
        g, h = golden[ch], got[ch]
        if g["count"] != h["count"]:
            return f"{ch}: {h['count']} messages, the golden log has {g['count']}"
        for i, (a, b) in enumerate(zip(g["blocks"], h["blocks"])):
            if a != b:
                return f"{ch}: messages {i * BLOCK}..{min((i + 1) * BLOCK, g['count']) - 1} differ"
    return None


if __name__ == "__main__":
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    with open(sys.argv[2], "w") as f:
        json.dump(digest(sys.argv[1]), f, indent=1)
        f.write("\n")
