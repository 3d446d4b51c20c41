"""Additive faults on a bus: frames are added, nothing is taken away.

replay  frames of a candump -L log, at their recorded spacing (scaled by --speed)
spoof   frames at a node's ids, encoded with cantools, E2E valid / bad / none, with a
        chosen alive-counter behaviour (the attacker knows the CRC but not the counter)
flood   one high-priority id as fast as possible (or at --rate-hz)
dlc     frames at a node's ids with every DLC but the contract's
random  random ids (the contract's ranges or any 11-bit id), DLCs and payloads

Every one survives its interface going down and up (busio.Link): a frame due in the gap is
lost and counted, the run goes on, and the log has the gap. --count counts frames due, so
frames sent + lost = --count.
"""
from __future__ import annotations

import time

import can

from . import contract
from .busio import Link, Pacer, ToolError
from .plantclock import PlantClock

DOWN_PAUSE_S = 0.01   # an unpaced run tries a bus that is down this often, not in a spin


def _msg(frame_id, data, ext=False, rtr=False, dlc=None):
    return can.Message(arbitration_id=frame_id, data=bytes(data), is_extended_id=ext,
                       is_remote_frame=rtr, dlc=len(data) if dlc is None else dlc)


def inject(bus_name, log, frames, stop, pause_s=0.0):
    """Send each (message, log fields) that `frames` yields on bus_name, logging each sent one,
    until `frames` ends or `stop` (a threading.Event: SIGTERM/SIGINT, or a caller running the
    tool in a thread) is set. A frame due while the interface is down is lost (counted;
    busio.Link logs the gap) and the run goes on; pause_s: how long an unpaced run (rate 0)
    waits after a lost frame instead of spinning on a dead bus. Returns the "end" totals:
    frames (sent), lost, gaps, down_s."""
    link = Link(bus_name, log)
    n = 0
    try:
        for msg, fields in frames:
            if stop.is_set():
                break
            t_sent = link.send(msg)
            if t_sent is None:
                time.sleep(pause_s)
                continue
            log.frame("send", bus_name, msg, t_mono=t_sent, **fields)
            n += 1
    finally:
        link.shutdown()
    return {"frames": n, **link.totals()}


def _unpaced(rate):
    return DOWN_PAUSE_S if rate <= 0 else 0.0


def replay(args, log, rng):
    try:
        frames = list(can.CanutilsLogReader(args.file))
    except (OSError, ValueError) as e:
        raise ToolError(f"replay: cannot read candump -L log '{args.file}': {e}") from e
    if args.node is not None:
        ids = {m.frame_id for m in contract.node_tx_messages(args.node)}
        frames = [f for f in frames if f.arbitration_id in ids and not f.is_extended_id]
    if not frames:
        raise ToolError(f"replay: no frames to replay in '{args.file}'"
                        + (f" for node {args.node}" if args.node is not None else ""))

    def due():
        n = 0
        for loop in range(args.loop):
            t0_log = frames[0].timestamp
            t0 = time.monotonic()
            for f in frames:
                if args.count is not None and n >= args.count:
                    return
                if args.speed > 0:
                    at = t0 + (f.timestamp - t0_log) / args.speed
                    if at > time.monotonic() and args.stop.wait(at - time.monotonic()):
                        return
                n += 1
                yield _msg(f.arbitration_id, f.data, f.is_extended_id, f.is_remote_frame, f.dlc), \
                    {"loop": loop}

    return inject(args.bus, log, due(), args.stop, _unpaced(args.speed))


SPOOF_KINDS = ("hb", "prox", "diag", "cfg_rsp", "all")


def _spoof_signals(msg, args):
    name = msg.name
    if name.startswith("HB_"):
        return {"state": args.state, "fault": 0, "time_base": 0, "uptime": 0, "cfg_gen": 0}
    if name.startswith("PROX_"):
        sig = {"cycle": args.cycle % 16}
        for j in (0, 1):
            sig.update({f"m{j}_range": args.range_mm, f"m{j}_status": 0, f"m{j}_cap": 0,
                        f"m{j}_cap_strength": 0})
        return sig
    return {}


def spoof(args, log, rng):
    msgs = contract.node_tx_messages(args.node)
    pick = {"hb": "HB_", "prox": "PROX_", "diag": "DIAG_", "cfg_rsp": "CFG_RSP_", "all": ""}[args.msg]
    msgs = [m for m in msgs if m.name.startswith(pick)]
    counters = {m.frame_id: (args.counter_start if args.counter_start is not None
                             else rng.randrange(15)) for m in msgs}

    def due():
        for i in Pacer(args.rate_hz, args.count, args.duration, args.stop):
            m = msgs[i % len(msgs)]
            c = counters[m.frame_id]
            data = contract.encode(m, _spoof_signals(m, args), c, args.e2e)
            if args.counter == "next":
                counters[m.frame_id] = (c + 1) % 15
            elif args.counter == "random":
                counters[m.frame_id] = rng.randrange(15)
            yield _msg(m.frame_id, data), {"node": args.node, "message": m.name, "counter": c,
                                           "e2e": args.e2e}

    return inject(args.bus, log, due(), args.stop, _unpaced(args.rate_hz))


def flood(args, log, rng):
    def frame():
        data = bytes(rng.randrange(256) for _ in range(args.dlc)) if args.random_payload \
            else bytes(args.dlc)
        return _msg(args.id, data), {}

    def due():
        for _ in Pacer(args.rate_hz, args.count, args.duration, args.stop):
            yield frame()

    if args.plant_clock:
        return inject(args.bus, log, _per_plant_ms(args, frame), args.stop, 0.0)
    return inject(args.bus, log, due(), args.stop, _unpaced(args.rate_hz))


def _per_plant_ms(args, frame):
    """--per-plant-ms frames for every millisecond of plant time STIM_TIME shows passing (a
    backlog goes out at once, so the count per plant interval holds however far the tool lags),
    within --plant-window if given (it waits for FROM and ends at UNTIL: started early, the
    flood covers exactly that stretch of plant time, whatever a start-up costs), until --count
    frames, --duration wall seconds or args.stop (checked at every batch)."""
    clock = PlantClock(args.plant_clock)
    window = args.plant_window
    t0 = time.monotonic()
    last = None
    n = 0
    try:
        while not args.stop.is_set() and (args.duration is None or time.monotonic() - t0 < args.duration):
            t = clock.poll(0.05)
            if t < 0 or (window is not None and t < window[0]):
                continue
            if window is not None and t >= window[1]:
                t = window[1] - 1   # the window's last millisecond is its end
            if last is None:        # the millisecond we are in counts (the window's first)
                last = (window[0] if window is not None else t) - 1000
            ms = (t - last) // 1000
            last += ms * 1000
            for _ in range(ms * args.per_plant_ms):
                if args.count is not None and n >= args.count:
                    return
                n += 1
                yield frame()
            if window is not None and clock.t_us >= window[1]:
                return
    finally:
        clock.close()


def dlc(args, log, rng):
    msgs = contract.node_tx_messages(args.node)
    if args.msg != "all":
        pick = {"hb": "HB_", "prox": "PROX_", "diag": "DIAG_", "cfg_rsp": "CFG_RSP_"}[args.msg]
        msgs = [m for m in msgs if m.name.startswith(pick)]

    def due():
        for i in Pacer(args.rate_hz, args.count, args.duration, args.stop):
            m = msgs[i % len(msgs)]
            wrong = [d for d in range(9) if d != m.length]
            d = wrong[(i // len(msgs)) % len(wrong)] if args.sweep else rng.choice(wrong)
            # A payload that would be valid at the right length: only the DLC is wrong.
            good = contract.encode(m, {}, rng.randrange(15), "valid")
            yield _msg(m.frame_id, (good + bytes(8))[:d]), {"node": args.node, "message": m.name,
                                                            "contract_dlc": m.length}

    return inject(args.bus, log, due(), args.stop, _unpaced(args.rate_hz))


def random_frames(args, log, rng):
    ids = sorted(m.frame_id for m in contract.cuff_db().messages)

    def due():
        for _ in Pacer(args.rate_hz, args.count, args.duration, args.stop):
            fid = rng.choice(ids) if args.ids == "contract" else rng.randrange(0x800)
            d = rng.randrange(9)
            yield _msg(fid, bytes(rng.randrange(256) for _ in range(d))), {}

    return inject(args.bus, log, due(), args.stop, _unpaced(args.rate_hz))
