#!/usr/bin/env python3
"""Write proto/cuff.dbc and proto/stimulus.dbc from proto/cuffs.json (the one cuff description).

The DBC files are committed (other parts read them and generate code from them), and
tests/py/firmware/test_dbc.py checks that they equal this script's output for the current
proto/cuffs.json, so a cuff changed in the description cannot silently disagree with the bus.
The id layout, rates and encodings are documented in the comment block written at the top
of each file and in docs/can-bus.md.

usage: tools/gen_dbc.py [--check] [CUFFS_JSON] [OUT_DIR]
    --check   do not write; exit 1 naming the file that differs from what would be written
"""
from __future__ import annotations

import pathlib
import sys
from collections import OrderedDict

try:
    import cuffdesc  # proto/cuffdesc.py, installed with the tools (pyproject.toml)
    from cantools.database.can import Database, Message, Node, Signal
    from cantools.database.conversion import BaseConversion
except ImportError as exc:
    sys.exit(f"gen_dbc: {exc}: run it with the project venv's Python (.venv/bin/python tools/gen_dbc.py) "
             f"after 'make deps'")

ROOT = pathlib.Path(__file__).resolve().parent.parent

# ---- the id layout (11-bit standard ids; lower id wins arbitration) ----------------------
ID_SYNC = 0x080                 # host -> all nodes, one per sensor cycle
ID_CMD_BASE = 0x0A0             # + node id: host -> node state command
ID_PROX_BASE = 0x200            # + 16 * node id + pair: node -> host proximity, 2 modules each
ID_CFG_REQ_BASE = 0x300         # + node id: host -> node configuration read/write
ID_CFG_RSP_BASE = 0x380         # + node id: node -> host configuration acknowledge/read-back
ID_DIAG_RX_BASE = 0x480         # + node id: receive error counters
ID_DIAG_SEQ_BASE = 0x490        # + node id: E2E sequence counters
ID_DIAG_HW_BASE = 0x4A0         # + node id: sensor faults and flood counter
ID_HB_BASE = 0x700              # + node id: heartbeat with node state
ID_STIM_TIME = 0x010            # stimulus bus: plant time
ID_STIM_BASE = 0x100            # stimulus bus: + node id, raw readings of one module

MODULES_PER_PROX = 2
NODE_ID_MAX = 7                 # the layout leaves room for node ids 1..7
MODULES_MAX = 16                # 8 proximity frames of 2 modules per node

SYNC_PERIOD_MS = 10             # 100 Hz sensor cycle, the host's SYNC
HB_PERIOD_MS = 100
DIAG_PERIOD_MS = 500

PROX_STATUS = OrderedDict([
    (0, "VALID"), (1, "TOO_CLOSE"), (2, "NO_TARGET"), (3, "SENSOR_ERROR"),
    (4, "STUCK"), (5, "NO_DATA"), (6, "NOT_FITTED"), (7, "STARTING")])
NODE_STATE = OrderedDict([(0, "BOOT"), (1, "PRE_OPERATIONAL"), (2, "OPERATIONAL"), (3, "FAULT")])
FAULT = OrderedDict([(0, "NONE"), (1, "SYNC_TIMEOUT"), (2, "ALL_SENSORS_FAILED"),
                     (3, "TX_FAILED")])
TIME_BASE = OrderedDict([(0, "OWN"), (1, "PLANT")])
CMD = OrderedDict([(1, "START"), (2, "STOP"), (3, "RESET"), (4, "CLEAR_FAULT")])
CFG_OP = OrderedDict([(0, "READ"), (1, "WRITE")])
CFG_RESULT = OrderedDict([(0, "OK"), (1, "BAD_PARAM"), (2, "BAD_INDEX"), (3, "OUT_OF_RANGE"),
                          (4, "WRONG_STATE"), (5, "BAD_OP")])
# Configuration parameters: id -> (name, comment). Defaults and ranges live in the firmware
# (firmware/node/fw_cfg.c) and are reported back by a READ.
CFG_PARAM = OrderedDict([
    (1, ("CAP_ON_COUNTS", "capacitive on threshold above baseline, counts (1 count = 1 aF)")),
    (2, ("CAP_OFF_COUNTS", "capacitive off threshold (hysteresis, < on), counts")),
    (3, ("CAP_DEBOUNCE", "consecutive samples needed to change the capacitive flag")),
    (4, ("CAP_BASE_SHIFT", "baseline tracking: alpha = 2^-shift per sample while nothing is near")),
    (5, ("TOF_MIN_MM", "blind zone: closer calibrated ranges are TOO_CLOSE")),
    (6, ("TOF_MAX_MM", "farthest valid calibrated range, mm")),
    (7, ("TOF_ALPHA_Q8", "ToF low-pass coefficient, /256 (256 = no smoothing)")),
    (8, ("TOF_OFFSET_MM", "per-module calibration offset, mm (index = module)")),
    (9, ("HB_PERIOD_MS", "heartbeat period, ms")),
    (10, ("DIAG_PERIOD_MS", "diagnostics period, ms")),
    (11, ("STUCK_SAMPLES", "identical raw samples that mark a sensor stuck (0 = off)")),
    (12, ("SYNC_TIMEOUT_MS", "OPERATIONAL without SYNC this long -> FAULT (0 = off)")),
    (13, ("DATA_TIMEOUT_MS", "no sample from a sensor this long -> NO_DATA")),
    (14, ("TOF_RATE_HZ", "ToF ranging rate handed to the sensor driver, Hz")),
    (15, ("CAP_RATE_SPS", "capacitive sample rate handed to the sensor driver, S/s")),
])


def sig(name, start, length, receivers, *, signed=False, scale=1, offset=0, choices=None,
        unit=None, minimum=None, maximum=None, comment=None):
    conv = BaseConversion.factory(scale=scale, offset=offset, choices=choices)
    if minimum is None and not signed:
        minimum = offset
    if maximum is None and not signed and choices is None:
        maximum = offset + scale * ((1 << length) - 1)
    return Signal(name, start, length, "little_endian", signed, conversion=conv,
                  minimum=minimum, maximum=maximum, unit=unit, receivers=list(receivers),
                  comment=comment)


def e2e_header(rx):
    """AUTOSAR E2E Profile 11, variant 11A: CRC in byte 0, alive counter in bits 8..11."""
    return [sig("crc", 0, 8, rx, comment="E2E P11 CRC-8/SAE-J1850 over data ID (= CAN id, "
                                           "both bytes) and bytes 1..DLC-1"),
            sig("counter", 8, 4, rx, maximum=14, comment="E2E P11 alive counter 0..14")]


def msg(frame_id, name, length, signals, sender, comment, cycle_ms=None):
    return Message(frame_id, name, length, signals, senders=[sender], comment=comment,
                   cycle_time=cycle_ms, strict=True)


def cuff_bus(cuffs):
    nodes = [Node("HOST", comment="robot-host controller")]
    nodes += [Node(f"CUFF{c.node_id}", comment=f"cuff {c.cuff} on link {c.link}, "
                   f"{len(c.modules)} modules") for c in cuffs]
    all_cuffs = [f"CUFF{c.node_id}" for c in cuffs]
    host = ["HOST"]
    msgs = [msg(ID_SYNC, "SYNC", 4, e2e_header(all_cuffs) + [
        sig("cycle", 16, 16, all_cuffs, comment="sensor cycle number, wraps")],
        "HOST", "start of a sensor cycle: every OPERATIONAL node answers with its PROX "
        "frames", SYNC_PERIOD_MS)]
    for c in cuffs:
        n = c.node_id
        me = [f"CUFF{n}"]
        if not 1 <= n <= NODE_ID_MAX or len(c.modules) > MODULES_MAX:
            raise SystemExit(f"gen_dbc: cuff {c.cuff}: node id {n} or {len(c.modules)} "
                             f"modules does not fit the id layout")
        msgs.append(msg(ID_CMD_BASE + n, f"CMD_N{n}", 3, e2e_header(me) + [
            sig("cmd", 16, 8, me, choices=CMD, minimum=1, maximum=4)],
            "HOST", f"state command to node {n}"))
        pairs = (len(c.modules) + MODULES_PER_PROX - 1) // MODULES_PER_PROX
        for p in range(pairs):
            s = e2e_header(host) + [sig("cycle", 12, 4, host,
                                        comment="low 4 bits of the SYNC cycle answered")]
            for j in range(MODULES_PER_PROX):
                b = 16 + 22 * j
                s += [sig(f"m{j}_range", b, 10, host, unit="mm",
                          comment=f"module {MODULES_PER_PROX * p + j}: filtered calibrated "
                          "ToF range; meaningful when status is VALID, else 1023"),
                      sig(f"m{j}_status", b + 10, 3, host, choices=PROX_STATUS),
                      sig(f"m{j}_cap", b + 13, 1, host, comment="capacitive near flag"),
                      sig(f"m{j}_cap_strength", b + 14, 8, host, scale=4096, unit="aF",
                          comment="capacitance above baseline, saturated")]
            msgs.append(msg(ID_PROX_BASE + 16 * n + p, f"PROX_N{n}_P{p}", 8, s, f"CUFF{n}",
                            f"node {n} modules {2 * p} and {2 * p + 1}, sent after each "
                            "SYNC in OPERATIONAL", SYNC_PERIOD_MS))
        cfg = [sig("param", 16, 8, me, comment="; ".join(
                   f"{k} {v[0]}: {v[1]}" for k, v in CFG_PARAM.items())),
               sig("index", 24, 8, me, comment="module index for per-module parameters"),
               sig("value", 32, 32, me, signed=True)]
        msgs.append(msg(ID_CFG_REQ_BASE + n, f"CFG_REQ_N{n}", 8, e2e_header(me) + [
            sig("op", 12, 4, me, choices=CFG_OP, maximum=1)] + cfg, "HOST",
            f"read or write one configuration parameter of node {n}"))
        rsp = [sig(s.name, s.start, s.length, host, signed=s.is_signed, comment=s.comment)
               for s in cfg]
        msgs.append(msg(ID_CFG_RSP_BASE + n, f"CFG_RSP_N{n}", 8, e2e_header(host) + [
            sig("result", 12, 4, host, choices=CFG_RESULT, maximum=5)] + rsp, f"CUFF{n}",
            f"node {n}: acknowledge of a CFG_REQ with the value now in effect"))
        cnt = lambda names: [sig(nm, 16 + 16 * i, 16, host, comment=cm)  # noqa: E731
                             for i, (nm, cm) in enumerate(names)]
        msgs.append(msg(ID_DIAG_RX_BASE + n, f"DIAG_RX_N{n}", 8, e2e_header(host) + cnt([
            ("wrong_dlc", "received frames with a wrong DLC, wraps"),
            ("bad_crc", "received frames failing the E2E CRC, wraps"),
            ("unknown_id", "received frames at an id in the node's range that is not one "
             "of its messages, wraps")]), f"CUFF{n}", f"node {n} receive errors",
            DIAG_PERIOD_MS))
        msgs.append(msg(ID_DIAG_SEQ_BASE + n, f"DIAG_SEQ_N{n}", 8, e2e_header(host) + cnt([
            ("repeated", "E2E REPEATED frames (dropped), wraps"),
            ("wrong_seq", "E2E WRONGSEQUENCE frames (dropped), wraps"),
            ("lost", "frames lost according to E2E OKSOMELOST, wraps")]), f"CUFF{n}",
            f"node {n} E2E sequence errors", DIAG_PERIOD_MS))
        msgs.append(msg(ID_DIAG_HW_BASE + n, f"DIAG_HW_N{n}", 8, e2e_header(host) + cnt([
            ("stuck_mask", "bit m: module m has a stuck sensor"),
            ("invalid_mask", "bit m: module m reports errors or no data"),
            ("flood", "received frames dropped (driver overrun or per-cycle budget), "
             "wraps")]), f"CUFF{n}", f"node {n} sensor faults and flood", DIAG_PERIOD_MS))
        msgs.append(msg(ID_HB_BASE + n, f"HB_N{n}", 8, e2e_header(host) + [
            sig("state", 12, 4, host, choices=NODE_STATE, maximum=3),
            sig("fault", 16, 4, host, choices=FAULT, maximum=3),
            sig("time_base", 20, 1, host, choices=TIME_BASE, maximum=1,
                comment="what the node's timeouts and periods run on: OWN (its own timer, as "
                "every real node) or PLANT (the emulated plant's STIM_TIME frames, "
                "cuff-node --clock plant); robot-host --lockstep needs PLANT"),
            sig("uptime", 24, 32, host, unit="ms", comment="time since boot, wraps"),
            sig("cfg_gen", 56, 8, host, comment="count of accepted configuration writes")],
            f"CUFF{n}", f"node {n} heartbeat", HB_PERIOD_MS))
    return Database(messages=msgs, nodes=nodes, strict=True)


def stimulus_bus(cuffs):
    nodes = [Node("PLANT", comment="the MuJoCo plant's sensor physics")]
    nodes += [Node(f"CUFF{c.node_id}") for c in cuffs]
    all_cuffs = [f"CUFF{c.node_id}" for c in cuffs]
    msgs = [msg(ID_STIM_TIME, "STIM_TIME", 8, [
        sig("time", 0, 64, all_cuffs, unit="us", comment="plant time since reset")],
        "PLANT", "plant time, once per plant step that produced stimulus")]
    for c in cuffs:
        n = c.node_id
        me = [f"CUFF{n}"]
        msgs.append(msg(ID_STIM_BASE + n, f"STIM_N{n}", 8, [
            sig("module", 0, 4, me, maximum=len(c.modules) - 1),
            sig("tof_new", 4, 1, me, comment="1: tof_status and tof_mm are a new ranging"),
            sig("cap_new", 5, 1, me, comment="1: cap_counts is a new conversion"),
            sig("tof_status", 8, 8, me, comment="VL53L1X range status: 0 valid, 2 signal "
                "fail (nothing in view), 4 out of bounds, other values errors"),
            sig("tof_mm", 16, 16, me, unit="mm", comment="raw range, uncalibrated"),
            sig("cap_counts", 32, 24, me, comment="raw capacitance, 1 count = 1 aF"),
            sig("seq", 56, 8, me, comment="per-node stimulus sequence number, wraps")],
            "PLANT", f"raw readings of one module of node {n}"))
    return Database(messages=msgs, nodes=nodes, strict=True)


CUFF_DOC = """\
// proto/cuff.dbc: the cuff bus (robot-host <-> cuff nodes), classical CAN 2.0A at 1 Mbit/s.
// GENERATED from proto/cuffs.json by tools/gen_dbc.py; do not edit, rerun the script.
//
// Rates: the host sends SYNC (0x080) every 10 ms (100 Hz sensor cycle); each OPERATIONAL
// node answers with its PROX frames for that cycle (2 modules per frame). ToF ranges at
// 50 Hz (VL53L1X 20 ms timing budget; the frame carries the latest filtered range), the
// capacitive channel samples at 200 S/s (FDC1004 class) and is debounced between SYNCs.
// Heartbeat every 100 ms, the three diagnostics frames every 500 ms (both configurable).
//
// Id layout (n = node id 1..7, p = module pair 0..7):
//   0x080        SYNC            host -> all
//   0x0A0 + n    CMD_Nn          host -> node: START, STOP, RESET, CLEAR_FAULT
//   0x200+16n+p  PROX_Nn_Pp      node -> host: modules 2p, 2p+1
//   0x300 + n    CFG_REQ_Nn      host -> node: read/write one parameter
//   0x380 + n    CFG_RSP_Nn      node -> host: result and value in effect
//   0x480 + n    DIAG_RX_Nn      node -> host: wrong DLC, bad CRC, unknown id counters
//   0x490 + n    DIAG_SEQ_Nn     node -> host: E2E repeated / wrong sequence / lost
//   0x4A0 + n    DIAG_HW_Nn      node -> host: stuck and invalid module masks, flood
//   0x700 + n    HB_Nn           node -> host: state, fault, uptime
// Every message is E2E protected: AUTOSAR Profile 11 variant 11A, CRC-8/SAE-J1850 (0x1D)
// in byte 0 over the data ID (= the CAN id, both bytes) and bytes 1..DLC-1, alive counter
// 0..14 in bits 8..11. The DLC is fixed per message; other DLCs are errors.
// All nodes' messages of one kind have the same layout (checked by tests/py/firmware).
"""

STIM_DOC = """\
// proto/stimulus.dbc: the stimulus bus (plant -> cuff nodes, vcan1 in HIL mode).
// GENERATED from proto/cuffs.json by tools/gen_dbc.py; do not edit, rerun the script.
//
// Raw sensor readings as the parts would report them, before any processing: one STIM_Nn
// frame (0x100 + node id) per module and reading, with flags saying which of the ToF and
// capacitive values are new; STIM_TIME (0x010) carries the plant time. The plant sends a
// new ToF reading per module at the ToF rate (50 Hz) and a new capacitance at the
// capacitive rate (200 S/s). A virtual bus only: it does not exist on a real robot,
// where the same readings come from the sensors' I2C buses (see firmware/hal/fw_hal.h).
// Nothing in view: tof_status 2 (signal fail) or a range above 1000 mm.
"""


def _lf(text):
    return text.replace("\r\n", "\n")


def render(cuffs):
    return {"cuff.dbc": CUFF_DOC + "\n" + _lf(cuff_bus(cuffs).as_dbc_string()),
            "stimulus.dbc": STIM_DOC + "\n" + _lf(stimulus_bus(cuffs).as_dbc_string())}


def main(argv):
    args = [a for a in argv[1:] if a != "--check"]
    check = "--check" in argv[1:]
    if len(args) > 2 or any(a.startswith("-") for a in args):
        print(__doc__.strip().splitlines()[-2], file=sys.stderr)
        return 2
    src = args[0] if args else ROOT / "proto" / "cuffs.json"
    out = pathlib.Path(args[1]) if len(args) > 1 else ROOT / "proto"
    try:
        cuffs = cuffdesc.load(src)
    except cuffdesc.CuffDescError as exc:
        print(f"gen_dbc: {exc}", file=sys.stderr)
        return 1
    bad = 0
    for name, text in render(cuffs).items():
        path = out / name
        if check:
            if not path.exists() or path.read_text() != text:
                print(f"gen_dbc: {path} differs from what {src} gives; run tools/gen_dbc.py",
                      file=sys.stderr)
                bad = 1
        else:
            path.write_text(text)
    return bad


if __name__ == "__main__":
    sys.exit(main(sys.argv))
