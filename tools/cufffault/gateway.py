"""A faulty link between the node-side bus (vcan2, where the cuff nodes sit) and the
host-side bus (vcan0, where robot-host listens): every frame is forwarded in both
directions; frames of one chosen node (its own ids from cuff.dbc: node -> host for
--direction up, the host's commands to it for down) suffer faults at given rates.

Per target frame, independent draws in this order (one seeded random.Random):
  drop     (p --drop)     not forwarded
  corrupt  (p --corrupt)  one random bit of the payload flipped (any byte: the E2E CRC-8
                          detects every single-bit error)
  dup      (p --dup)      forwarded twice
  delay    (p --delay)    forwarded --delay-ms later (others overtake it)
  reorder  (p --reorder)  held until the next target frame has gone (or --hold-ms passed)
Every fault is logged (actionlog); forwarded clean frames are only counted (in "end").
The gateway never sees its own frames (python-can opens the sockets without
receive_own_messages), so nothing loops.

--down-ids node forwards, host -> node, only what the host sends that node (SYNC, its CMD and
CFG_REQ), filtered in the kernel: a node bus that holds one node needs nothing else, and a
flood or the other nodes' traffic on the host bus then costs the gateway nothing and cannot
delay the node's SYNC. --plant-clock IF --plant-window FROM,UNTIL applies the faults only
while the emulated plant's time (STIM_TIME on IF) is in [FROM, UNTIL) seconds; outside it
every frame goes through clean. A fault campaign in lockstep is then the same in plant time
however fast the machine runs the plant.

Either interface going down and up (ip link set IF down / up) does not stop it: it keeps its
sockets (busio.Link), loses what it cannot carry meanwhile, logs the gap once per bus
("bus_down", then "bus_up" with gap_s and lost) and forwards again, both ways, once frames go
through. "end" carries lost, gaps and per bus (buses) gaps, lost and down_s.
"""
from __future__ import annotations

import heapq
import selectors
import time

import can

from . import contract
from .busio import Link, ToolError
from .plantclock import PlantClock


def _copy(m, data=None):
    return can.Message(arbitration_id=m.arbitration_id, is_extended_id=m.is_extended_id,
                       is_remote_frame=m.is_remote_frame, dlc=m.dlc,
                       data=bytes(m.data) if data is None else data)


def run(args, log, rng):
    """Forward until --duration, --count target frames, or args.stop is set (SIGTERM/SIGINT
    by cli.main, or a caller that runs the gateway in a thread)."""
    up_ids = {m.frame_id for m in contract.node_tx_messages(args.node)}
    down_ids = {m.frame_id for m in contract.node_rx_messages(args.node)}
    target = {"up": (up_ids, set()), "down": (set(), down_ids), "both": (up_ids, down_ids)}[args.direction]
    node = Link(args.node_bus, log)
    down_filter = None
    if getattr(args, "down_ids", "all") == "node":
        sync = contract.cuff_db().get_message_by_name("SYNC").frame_id
        down_filter = [{"can_id": i, "can_mask": 0x7FF, "extended": False} for i in sorted(down_ids | {sync})]
    try:
        host = Link(args.host_bus, log, can_filters=down_filter)
        clock = PlantClock(args.plant_clock) if getattr(args, "plant_clock", None) else None
    except (ToolError, OSError, can.CanError) as e:
        node.shutdown()
        raise ToolError(f"gateway: {e}") from e
    window = getattr(args, "plant_window", None)   # (from_us, until_us) or None
    links = {"up": (node, host), "down": (host, node)}   # direction -> (from, to)
    sel = selectors.DefaultSelector()
    watched = {}     # direction -> (python-can bus, fd) whose socket sel watches
    totals = {"forwarded": 0, "target": 0, "drop": 0, "corrupt": 0, "dup": 0, "delay": 0,
              "reorder": 0}
    pending = []     # heap of (due_mono, seq, direction, msg)
    held = {}        # direction -> (deadline, msg): the frame a reorder holds back
    seq = 0
    t_end = time.monotonic() + args.duration if args.duration else None

    def watch():
        # Select on each link's socket; a link reopens its socket after its interface was
        # deleted and created again, and the new one must be watched instead (the old one is
        # closed by then: unregister it by the fd it had).
        for d, (src, _) in links.items():
            src.poll()
            if d not in watched or watched[d][0] is not src.bus:
                if d in watched:
                    sel.unregister(watched[d][1])
                sel.register(src.fileno(), selectors.EVENT_READ, d)
                watched[d] = (src.bus, src.fileno())

    def out(direction, msg):
        # A link that is down loses what it cannot carry, like a real gateway's (counted per
        # bus, the gap logged once by busio.Link); forwarding goes on once it is up.
        if links[direction][1].send(msg) is not None:
            totals["forwarded"] += 1

    def release_held(direction):
        if direction in held:
            _, m = held.pop(direction)
            out(direction, m)

    def faulty():
        # Outside the plant-time window (if one is set) every frame is clean.
        return window is None or window[0] <= clock.t_us < window[1]

    watch()
    if clock is not None:
        sel.register(clock.bus.fileno(), selectors.EVENT_READ, "clock")
    log.write("ready", node_bus=args.node_bus, host_bus=args.host_bus, node=args.node,
              down_ids=getattr(args, "down_ids", "all"), plant_window=window)
    try:
        while not args.stop.is_set():
            now = time.monotonic()
            if t_end is not None and now >= t_end:
                break
            if args.count is not None and totals["target"] >= args.count and not pending and not held:
                break
            while pending and pending[0][0] <= now:
                _, _, d, m = heapq.heappop(pending)
                out(d, m)
            for d in list(held):
                if held[d][0] <= now:
                    release_held(d)
            watch()
            waits = [0.05]
            if pending:
                waits.append(pending[0][0] - now)
            waits += [h[0] - now for h in held.values()]
            for key, _ in sel.select(timeout=max(0.0, min(waits))):
                direction = key.data
                if direction == "clock":
                    clock.poll(0.0)
                    continue
                src = links[direction][0]
                # Readable also when the interface went down: the kernel sets the socket's
                # pending error (raw_notify, NETDEV_DOWN: sk_err = ENETDOWN), epoll reports
                # it, and python-can's recv raises it once ("Error receiving: Network is
                # down"); uncaught before b906c63, the other way the gateway died. Link.recv
                # takes it, logs the gap and returns None; the socket stays bound and
                # delivers again once the interface is up.
                m = src.recv(timeout=0.0)
                while m is not None:
                    if not m.is_error_frame:
                        seq = _handle(direction, m, target if faulty() else (set(), set()), args, rng, log,
                                      totals, pending, held, out, release_held, links, seq)
                    m = src.recv(timeout=0.0)
        # Let what is still in flight out before going.
        for d in list(held):
            release_held(d)
        while pending:
            due, _, d, m = heapq.heappop(pending)
            if due > time.monotonic():
                time.sleep(due - time.monotonic())
            out(d, m)
    finally:
        per_bus = {link.channel: link.totals() for link in (node, host)}
        totals.update(lost=node.lost + host.lost, gaps=node.gaps + host.gaps, buses=per_bus)
        log.write("end", **totals)
        sel.close()
        node.shutdown()
        host.shutdown()
        if clock is not None:
            clock.close()
    return totals


def _handle(direction, m, target, args, rng, log, totals, pending, held, out, release_held,
            links, seq):
    ids = target[0] if direction == "up" else target[1]
    bus_name = links[direction][1].channel
    if m.is_extended_id or m.arbitration_id not in ids:
        out(direction, _copy(m))
        return seq
    totals["target"] += 1
    if rng.random() < args.drop:
        totals["drop"] += 1
        log.frame("drop", bus_name, m, direction=direction)
        return seq
    fwd = _copy(m)
    if args.corrupt and rng.random() < args.corrupt and m.dlc > 0:
        bit = rng.randrange(8 * m.dlc)
        data = bytearray(m.data)
        data[bit // 8] ^= 1 << (bit % 8)
        fwd = _copy(m, bytes(data))
        totals["corrupt"] += 1
        log.frame("corrupt", bus_name, fwd, direction=direction, bit=bit,
                  original=bytes(m.data).hex())
    copies = 1
    if args.dup and rng.random() < args.dup:
        copies = 2
        totals["dup"] += 1
        log.frame("dup", bus_name, fwd, direction=direction)
    if args.delay and rng.random() < args.delay:
        totals["delay"] += 1
        log.frame("delay", bus_name, fwd, direction=direction, delay_ms=args.delay_ms)
        for _ in range(copies):
            seq += 1
            heapq.heappush(pending, (time.monotonic() + args.delay_ms / 1000.0, seq, direction,
                                     _copy(fwd)))
        return seq
    if args.reorder and direction not in held and rng.random() < args.reorder:
        totals["reorder"] += 1
        log.frame("reorder", bus_name, fwd, direction=direction)
        held[direction] = (time.monotonic() + args.hold_ms / 1000.0, fwd)
        for _ in range(copies - 1):
            out(direction, _copy(fwd))
        return seq
    for _ in range(copies):
        out(direction, _copy(fwd))
    release_held(direction)   # a held frame goes right after the one that overtook it
    return seq
