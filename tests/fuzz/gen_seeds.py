#!/usr/bin/env python3
"""Seed corpora for the fuzz harnesses, from valid frames: encoded with cantools from
proto/cuff.dbc and E2E-protected with the autosar-e2e package, in the record format of
tests/fuzz/fuzz_input.h (16 bytes per event).

usage: gen_seeds.py OUT_DIR      (writes OUT_DIR/{canrx,e2e,fw_rx}/seed-*)

canrx: heartbeats (OPERATIONAL), then SYNC + every node's PROX frames for a few cycles,
       diagnostics and a configuration response; variants with a repeated frame, a gap,
       a wrong DLC, a late frame, a flood burst.
fw_rx: START for the node, SYNCs with elapsed time between, configuration reads/writes,
       raw ToF/capacitive samples.
e2e:   protected frames of every length 2..8 and both variants.
"""
import pathlib
import random
import struct
import sys

import cantools
from e2e.p11 import E2E_P11_DATAID_BOTH, e2e_p11_protect

ROOT = pathlib.Path(__file__).resolve().parents[2]
DB = cantools.database.load_file(str(ROOT / "proto" / "cuff.dbc"))
OP_FRAME, OP_SYNC = 0, 3                      # canrx ops
FW_FRAME, FW_PROCESS, FW_SAMPLE = 0, 5, 6     # fw_rx ops


def rec(op, arg=0, fid=0, flags=0, data=b"", dlc=None, spare=0):
    """One event: op, arg (dt in 10 µs units), id, flags, DLC, payload, spare."""
    dlc = len(data) if dlc is None else dlc
    return struct.pack("<BHHBB8sB", op, arg & 0xFFFF, fid, flags, dlc, bytes(data).ljust(8, b"\0")[:8], spare)


def frec(op, arg, frame, **kw):
    fid, data = frame
    return rec(op, arg, fid, 0, data, **kw)


class Tx:
    """A sender of the contract's messages with one alive counter per id."""

    def __init__(self):
        self.ctr = {}

    def frame(self, name, **sig):
        m = DB.get_message_by_name(name)
        full = {s.name: 0 for s in m.signals}
        full.update(sig)
        c = self.ctr.get(m.frame_id, 0)
        self.ctr[m.frame_id] = (c + 1) % 15
        full["counter"] = c
        data = bytearray(m.encode(full, strict=True))
        e2e_p11_protect(data, m.frame_id, increment_counter=False, data_id_mode=E2E_P11_DATAID_BOTH)
        return m.frame_id, bytes(data)


def prox_names(n):
    return sorted(m.name for m in DB.messages if m.name.startswith(f"PROX_N{n}_"))


def canrx_seeds(rng):
    nodes = (1, 2, 3)
    seeds = {}
    tx = Tx()
    base = [frec(OP_FRAME, 10, tx.frame(f"HB_N{n}", state=2, uptime=1000 * n)) for n in nodes]
    for cyc in range(3):
        base.append(rec(OP_SYNC, 1000, fid=cyc))          # SYNC cycle in the id field
        for n in nodes:
            for name in prox_names(n):
                sig = {"cycle": cyc}
                for j in (0, 1):
                    sig.update({f"m{j}_range": rng.randrange(40, 1001), f"m{j}_status": 0,
                                f"m{j}_cap": rng.randrange(2), f"m{j}_cap_strength": 4096 * rng.randrange(256)})
                base.append(frec(OP_FRAME, 20, tx.frame(name, **sig)))
    base.append(frec(OP_FRAME, 10, tx.frame("DIAG_RX_N1", wrong_dlc=1, bad_crc=2, unknown_id=3)))
    base.append(frec(OP_FRAME, 10, tx.frame("DIAG_SEQ_N2", repeated=1, wrong_seq=2, lost=3)))
    base.append(frec(OP_FRAME, 10, tx.frame("DIAG_HW_N3", stuck_mask=1, invalid_mask=2, flood=3)))
    base.append(frec(OP_FRAME, 10, tx.frame("CFG_RSP_N2", result=0, param=8, index=3, value=-4)))
    seeds["clean"] = b"".join(base)
    seeds["repeat"] = b"".join(base + [base[5], base[5]])
    seeds["gap"] = b"".join(base[:6] + base[7:])
    bad = bytearray(base[6])
    bad[6] = 7
    seeds["dlc"] = b"".join(base[:6] + [bytes(bad)])
    late = bytearray(base[-1])
    late[1:3] = struct.pack("<H", 60000)
    seeds["late"] = b"".join(base + [bytes(late)])
    seeds["flood"] = b"".join(base[:4] + [rec(OP_FRAME, 0, 0x000, 0, bytes(8))] * 80)
    return seeds


def fw_seeds(rng):
    seeds = {}
    for n in (1, 2, 3):
        tx = Tx()
        ev = [rec(FW_PROCESS, 100, spare=n - 1)]
        ev.append(frec(FW_FRAME, 0, tx.frame(f"CMD_N{n}", cmd=1)))
        for k in range(12):
            ev.append(rec(FW_SAMPLE, 0, flags=0, data=bytes([0, 200 + k, 0]), spare=k % 8))
            ev.append(rec(FW_SAMPLE, 0, flags=1, data=bytes([0, 0, 0, 0x40, 0x42, 0x0F]), spare=k % 8))
        for cyc in range(4):
            ev.append(frec(FW_FRAME, 0, tx.frame("SYNC", cycle=cyc)))
            ev.append(rec(FW_PROCESS, 1000))
        ev.append(frec(FW_FRAME, 0, tx.frame(f"CFG_REQ_N{n}", op=1, param=9, index=0, value=50)))
        ev.append(frec(FW_FRAME, 0, tx.frame(f"CFG_REQ_N{n}", op=0, param=1, index=0, value=0)))
        ev.append(rec(FW_PROCESS, 10000))
        ev.append(frec(FW_FRAME, 0, tx.frame(f"CMD_N{n}", cmd=2)))
        ev.append(rec(FW_PROCESS, 100))
        seeds[f"node{n}"] = b"".join(ev)
    return seeds


def e2e_seeds(rng):
    seeds = {}
    for mode in (0, 1):
        ev = []
        for length in range(2, 9):
            data = bytes(rng.randrange(256) for _ in range(8))
            ev.append(rec(mode | (2 << 1), rng.randrange(15), 0x210 + length, 0, data, dlc=length,
                          spare=rng.randrange(256)))
        seeds[f"mode{mode}"] = b"".join(ev)
    return seeds


def main():
    if len(sys.argv) != 2:
        print("usage: gen_seeds.py OUT_DIR", file=sys.stderr)
        return 2
    out = pathlib.Path(sys.argv[1])
    rng = random.Random(20210530)
    for harness, seeds in (("canrx", canrx_seeds(rng)), ("fw_rx", fw_seeds(rng)), ("e2e", e2e_seeds(rng))):
        d = out / harness
        d.mkdir(parents=True, exist_ok=True)
        for name, blob in seeds.items():
            (d / f"seed-{name}").write_bytes(blob)
    return 0


if __name__ == "__main__":
    sys.exit(main())
