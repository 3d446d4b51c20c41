"""Sensor faults through the stimulus bus (vcan1): raw readings a broken sensor would give,
encoded with cantools from proto/stimulus.dbc as STIM_Nn frames.

stuck-tof  the ToF of a module reports one range (status 0, valid) over and over
stuck-cap  the capacitive channel of a module reports one (high) count: stuck "near"
noise      bursts of random ToF ranges (0..--max-mm, status 0) and capacitance counts, on
           for --burst-ms every --every-ms

The fault is additive: the plant keeps sending the module's true readings on the same bus.
So the injected readings come at --rate-hz (default 500 Hz, 10x the plant's 50 Hz ToF rate)
and, with --follow, also right after every true reading of that module (--per-sample
copies), so the node sees the fault in almost every sample it takes. The frames carry
their own stimulus sequence numbers (seq), starting at a seeded random value.

The stimulus bus going down and up does not end a run (busio.Link): frames due in the gap
are lost and counted, the log has the gap, and the fault goes on once the bus is back.
"""
from __future__ import annotations

import time

import can

from . import contract
from .busio import Link


def _stim_msg(node):
    return contract.stim_db().get_message_by_name(f"STIM_N{node}")


def _frame(msg, module, seq, tof=None, cap=None):
    sig = {"module": module, "seq": seq % 256, "tof_new": 0, "cap_new": 0, "tof_status": 0,
           "tof_mm": 0, "cap_counts": 0}
    if tof is not None:
        sig.update(tof_new=1, tof_mm=tof[0], tof_status=tof[1])
    if cap is not None:
        sig.update(cap_new=1, cap_counts=cap)
    data = msg.encode(sig, strict=True)
    return can.Message(arbitration_id=msg.frame_id, data=data, is_extended_id=False)


def _modules(args):
    msg = _stim_msg(args.node)
    top = int(msg.get_signal_by_name("module").maximum)
    return msg, (list(range(top + 1)) if args.module == "all" else [int(args.module)])


def _reading(kind, args, rng, t_rel):
    if kind == "stuck-tof":
        return (args.mm, args.status), None
    if kind == "stuck-cap":
        return None, args.counts
    on = (t_rel * 1000.0) % args.every_ms < args.burst_ms
    if not on:
        return None
    return (rng.randrange(args.max_mm + 1), 0), rng.randrange(args.max_counts + 1)


def run(kind, args, log, rng):
    """Returns the "end" totals: frames (sent), lost (due while the stimulus bus was down:
    counted against --count like sent ones), gaps, down_s."""
    msg, modules = _modules(args)
    link = Link(args.stim, log)
    seq = rng.randrange(256)
    n = 0
    period = 1.0 / args.rate_hz
    start = time.monotonic()
    next_t = start
    i = 0

    def done():
        return args.count is not None and n + link.lost >= args.count

    def emit(module, rd, **fields):
        nonlocal seq, n
        out = _frame(msg, module, seq, *rd)
        seq += 1
        t_sent = link.send(out)
        if t_sent is not None:
            log.frame("send", args.stim, out, t_mono=t_sent, node=args.node, module=module,
                      fault=kind, tof=rd[0], cap=rd[1], **fields)
            n += 1

    try:
        while True:
            now = time.monotonic()
            if done() or args.stop.is_set():
                break
            if args.duration is not None and now - start >= args.duration:
                break
            if now >= next_t:
                rd = _reading(kind, args, rng, now - start)
                if rd is not None:
                    for mod in modules:
                        if done():
                            break
                        emit(mod, rd)
                i += 1
                next_t = start + i * period
            wait = max(0.0, next_t - time.monotonic())
            if not args.follow:
                args.stop.wait(wait)
                continue
            true = link.recv(timeout=wait)
            if true is None or true.arbitration_id != msg.frame_id or true.is_extended_id:
                continue
            try:
                sig = msg.decode(bytes(true.data))
            except Exception:
                continue
            if sig["module"] not in modules:
                continue
            rd = _reading(kind, args, rng, time.monotonic() - start)
            if rd is None:
                continue
            for _ in range(args.per_sample):
                if done():
                    break
                emit(int(sig["module"]), rd, follows=int(true.data[7]))
    finally:
        link.shutdown()
    return {"frames": n, **link.totals()}
