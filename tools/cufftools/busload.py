"""Worst-case load of the cuff bus from its DBC and the design rates.

usage: tools/busload [--dbc FILE] [--bitrate BPS] [--event-period-ms MS]
                     [--period PREFIX=MS ...] [--limit PCT] [--json]

Every message of the DBC is counted at its GenMsgCycleTime (ms). Messages without one are
event-driven (commands, configuration request and response): they are counted at
--event-period-ms, by default once per sensor cycle (10 ms, the SYNC period), which bounds
what the host sends (at most one command and one configuration request per node per cycle,
each request answered by one response). --period PREFIX=MS overrides the period of every
message whose name starts with PREFIX, e.g. the fastest heartbeat and diagnostics the node
accepts: --period HB_=10 --period DIAG_=50.

Frame length is the worst case with bit stuffing for classical CAN (Davis, Burns, Bril and
Lukkien, "Controller Area Network (CAN) schedulability analysis: Refuted, revisited and
revised", Real-Time Systems 35, 2007, eq. 2): 8s + g + 13 + floor((g + 8s - 1) / 4) bits for
s data bytes, g = 34 for 11-bit ids and 54 for 29-bit ids, including the 3-bit interframe
space. An 8-byte 11-bit frame is at most 135 bits (7,407 frames/s at 1 Mbit/s); this equals
can-utils canbusload's worst-case estimate (55 + 10 s for 11-bit ids).

Exit status: 0 if the load is at most --limit percent (default 50), 1 if above, 2 for bad
arguments or a DBC that cannot be read.
"""
from __future__ import annotations

import argparse
import json
import pathlib
import sys

from . import ROOT

DEFAULT_DBC = ROOT / "proto" / "cuff.dbc"
DEFAULT_BITRATE = 1_000_000      # classical CAN 2.0A, the cuff bus (docs/can-bus.md)
DEFAULT_EVENT_PERIOD_MS = 10.0   # one per SYNC cycle
DEFAULT_LIMIT_PCT = 50.0


def worst_case_bits(dlc: int, extended: bool) -> int:
    """Stuffed length in bits of a classical CAN data frame with `dlc` bytes, incl. IFS."""
    if not 0 <= dlc <= 8:
        raise ValueError(f"classical CAN carries 0..8 data bytes, not {dlc}")
    g = 54 if extended else 34
    return 8 * dlc + g + 13 + (g + 8 * dlc - 1) // 4


def load_db(path: pathlib.Path):
    import cantools  # imported here: --help does not wait for it

    try:
        return cantools.database.load_file(str(path), strict=True)
    except FileNotFoundError:
        raise SystemExit(f"busload: DBC file not found: {path}") from None
    except Exception as e:  # cantools raises several parse error types
        raise SystemExit(f"busload: cannot read DBC {path}: {e}") from None


def message_rows(db, event_period_ms: float, overrides: list[tuple[str, float]]):
    rows = []
    for m in sorted(db.messages, key=lambda m: m.frame_id):
        if m.is_fd:
            raise SystemExit(f"busload: {m.name} is a CAN FD frame; this bus and this "
                             "calculation are classical CAN only")
        period = m.cycle_time if m.cycle_time else None
        source = "GenMsgCycleTime" if period else "event"
        if period is None:
            period = event_period_ms
        for prefix, ms in overrides:
            if m.name.startswith(prefix):
                period, source = ms, f"--period {prefix}"
        bits = worst_case_bits(m.length, m.is_extended_frame)
        rate = 1000.0 / period
        rows.append({"name": m.name, "id": m.frame_id, "dlc": m.length,
                     "extended": m.is_extended_frame, "period_ms": period, "source": source,
                     "frame_bits": bits, "rate_hz": rate, "bits_per_s": bits * rate,
                     "senders": list(m.senders)})
    return rows


def parse_args(argv):
    p = argparse.ArgumentParser(prog="busload", description=__doc__.split("\n")[0])
    p.add_argument("--dbc", type=pathlib.Path, default=DEFAULT_DBC)
    p.add_argument("--bitrate", type=int, default=DEFAULT_BITRATE, help="bit/s")
    p.add_argument("--event-period-ms", type=float, default=DEFAULT_EVENT_PERIOD_MS)
    p.add_argument("--period", action="append", default=[], metavar="PREFIX=MS")
    p.add_argument("--limit", type=float, default=DEFAULT_LIMIT_PCT, help="percent")
    p.add_argument("--json", action="store_true", help="machine-readable result on stdout")
    a = p.parse_args(argv)
    if a.bitrate <= 0:
        p.error(f"--bitrate must be positive, got {a.bitrate}")
    if a.event_period_ms <= 0:
        p.error(f"--event-period-ms must be positive, got {a.event_period_ms}")
    overrides = []
    for item in a.period:
        prefix, sep, ms = item.partition("=")
        try:
            value = float(ms)
        except ValueError:
            value = -1.0
        if not sep or not prefix or value <= 0:
            p.error(f"--period wants PREFIX=MS with MS > 0, got '{item}'")
        overrides.append((prefix, value))
    a.overrides = overrides
    return a


def main(argv=None) -> int:
    a = parse_args(sys.argv[1:] if argv is None else argv)
    try:
        db = load_db(a.dbc)
        rows = message_rows(db, a.event_period_ms, a.overrides)
    except SystemExit as e:
        print(e, file=sys.stderr)
        return 2
    for prefix, _ in a.overrides:
        if not any(r["name"].startswith(prefix) for r in rows):
            print(f"busload: --period {prefix}=...: no message name starts with '{prefix}'",
                  file=sys.stderr)
            return 2
    total = sum(r["bits_per_s"] for r in rows)
    frames = sum(r["rate_hz"] for r in rows)
    load_pct = 100.0 * total / a.bitrate
    ok = load_pct <= a.limit
    if a.json:
        json.dump({"dbc": str(a.dbc), "bitrate": a.bitrate, "frames_per_s": frames,
                   "bits_per_s": total, "load_pct": load_pct, "limit_pct": a.limit, "ok": ok,
                   "messages": rows}, sys.stdout, indent=1)
        print()
    else:
        print(f"{'message':<14} {'id':>5} {'dlc':>3} {'bits':>4} {'period ms':>9} "
              f"{'frames/s':>8} {'bit/s':>9}  period from")
        for r in rows:
            print(f"{r['name']:<14} 0x{r['id']:03X} {r['dlc']:>3} {r['frame_bits']:>4} "
                  f"{r['period_ms']:>9g} {r['rate_hz']:>8.1f} {r['bits_per_s']:>9.0f}  {r['source']}")
        print(f"total: {len(rows)} messages, {frames:.0f} frames/s, {total:.0f} bit/s worst case "
              f"(stuffed) at {a.bitrate} bit/s classical CAN")
        print(f"busload: {load_pct:.1f} % worst case, limit {a.limit:g} % -> "
              f"{'OK' if ok else 'OVER LIMIT'}")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
