"""The wire contracts as the fault tools see them: proto/cuff.dbc and proto/stimulus.dbc
loaded with cantools, node ids from proto/cuffs.json, E2E Profile 11 from autosar-e2e.

Nothing about ids or layouts is written down here: which ids belong to a node comes from
the DBC's senders and receivers (node n is the ECU "CUFF<n>").
"""
from __future__ import annotations

import pathlib

# cantools and autosar-e2e are imported where first needed: a flood or a replay does not
# pay for them (that start-up time counts in the software-emulated CAN VM).

ROOT = pathlib.Path(__file__).resolve().parents[2]
CUFF_DBC = ROOT / "proto" / "cuff.dbc"
STIM_DBC = ROOT / "proto" / "stimulus.dbc"

_cache: dict = {}


def cuff_db():
    if "cuff" not in _cache:
        import cantools
        _cache["cuff"] = cantools.database.load_file(str(CUFF_DBC))
    return _cache["cuff"]


def stim_db():
    if "stim" not in _cache:
        import cantools
        _cache["stim"] = cantools.database.load_file(str(STIM_DBC))
    return _cache["stim"]


def node_ids() -> list[int]:
    """Node ids of the configured cuffs (proto/cuffs.json through proto/cuffdesc.py)."""
    import cuffdesc  # proto/cuffdesc.py, installed with the tools (pyproject.toml)
    return sorted(c.node_id for c in cuffdesc.load())


def node_tx_messages(node: int):
    """Messages node `node` sends (node -> host), in id order."""
    ecu = f"CUFF{node}"
    return sorted((m for m in cuff_db().messages if m.senders == [ecu]), key=lambda m: m.frame_id)


def node_rx_messages(node: int):
    """Messages addressed to node `node` alone (host -> node: CMD, CFG_REQ)."""
    ecu = f"CUFF{node}"
    return sorted((m for m in cuff_db().messages if m.receivers == {ecu}),
                  key=lambda m: m.frame_id)


def node_message(node: int, kind: str):
    """The message of `kind` (HB, PROX_P0.., DIAG_RX, CFG_RSP, CMD, CFG_REQ) of a node."""
    if kind.startswith("PROX_"):
        name = f"PROX_N{node}_{kind[5:]}"
    else:
        name = f"{kind}_N{node}"
    return cuff_db().get_message_by_name(name)


def protect(frame_id: int, data: bytes, counter: int) -> bytes:
    """E2E P11 (11A, data ID = CAN id): counter into bits 8..11, CRC into byte 0."""
    from e2e.p11 import E2E_P11_DATAID_BOTH, e2e_p11_protect
    buf = bytearray(data)
    buf[1] = (buf[1] & 0xF0) | (counter & 0x0F)
    e2e_p11_protect(buf, frame_id, increment_counter=False, length=len(buf),
                    data_id_mode=E2E_P11_DATAID_BOTH)
    return bytes(buf)


def crc_ok(frame_id: int, data: bytes) -> bool:
    from e2e.p11 import E2E_P11_DATAID_BOTH, e2e_p11_check
    return len(data) >= 2 and e2e_p11_check(bytearray(data), frame_id, length=len(data),
                                            data_id_mode=E2E_P11_DATAID_BOTH)


def encode(msg, signals: dict, counter: int, e2e: str = "valid") -> bytes:
    """Encode with cantools (strict: out-of-range values raise), then protect.
    e2e: valid (correct CRC, as a well-informed attacker would), bad (CRC off by one),
    none (CRC byte 0)."""
    full = {s.name: 0 for s in msg.signals}
    full.update(signals)
    full["counter"] = counter % 15
    full["crc"] = 0
    data = msg.encode(full, strict=True)
    if e2e == "none":
        return data
    data = protect(msg.frame_id, data, counter % 15)
    if e2e == "bad":
        data = bytes([(data[0] + 1) & 0xFF]) + data[1:]
    return data
