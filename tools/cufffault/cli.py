"""Fault injection on the cuff bus and the stimulus bus (python-can, cantools, autosar-e2e).

usage: tools/cuff-fault [--seed N] [--log FILE] SUBCOMMAND [options]   (SUBCOMMAND -h for more)

additive faults on a bus (default options in brackets):
  replay     --bus B --file CANDUMP_LOG [--node N] [--speed 1] [--loop 1] [--count N]
  spoof      --bus B --node N [--msg hb|prox|diag|cfg_rsp|all] [--e2e valid|bad|none]
             [--counter next|fixed|random] (--count N | --duration S) [--rate-hz 100]
  flood      --bus B [--id 0x000] [--dlc 8] (--count N | --duration S) [--rate-hz 0 = max]
  dlc        --bus B --node N [--msg all] [--sweep] (--count N | --duration S)
  random     --bus B [--ids contract|any] (--count N | --duration S)
faulty link (node side vcan2 <-> host side vcan0, both directions forwarded):
  gateway    --node N [--node-bus vcan2] [--host-bus vcan0] [--direction up|down|both]
             [--drop P] [--corrupt P] [--dup P] [--delay P --delay-ms 20] [--reorder P]
             [--duration S | --count N | until SIGTERM]
sensor faults through the stimulus bus (vcan1):
  stuck-tof  --node N [--module M|all] [--mm 500] [--follow] (--count N | --duration S)
  stuck-cap  --node N [--module M|all] [--counts 5000000] [--follow] (...)
  noise      --node N [--module M|all] [--burst-ms 100 --every-ms 500] (...)

Every injected action is appended to --log as a JSON line with t_mono (CLOCK_MONOTONIC)
and t_wall (Unix time), between a "start" and an "end" record, so detection latency can be
computed afterwards. --seed fixes every random choice.

An interface going down and up (ip link set IF down; ... up) does not end any of them: the
socket is kept (or reopened, if the interface was deleted and created again), what is due
meanwhile is lost and counted, and the log gets one "bus_down" record (bus, errno, error)
when the tool first sees the gap and one "bus_up" record (bus, gap_s, lost) at the first frame
through after it; "end" carries gaps, lost and down_s (the gateway's per bus, in "buses").
--count counts frames due: sent + lost. SIGTERM or SIGINT (Ctrl-C) ends any of them early,
with its "end" record.

Exit status: 0 done, 1 run-time error (bus missing at the start, send failed for another
reason than the interface being down), 2 usage error.
"""
from __future__ import annotations

import argparse
import functools
import random
import signal
import sys
import threading

from . import additive, contract, gateway, sensor
from .actionlog import ActionLog
from .busio import Stop, ToolError


def _prob(s):
    try:
        v = float(s)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not a probability: '{s}'") from None
    if not 0.0 <= v <= 1.0:
        raise argparse.ArgumentTypeError(f"probability must be in [0, 1], got {s}")
    return v


def _nonneg(kind):
    def conv(s):
        try:
            v = kind(s, 0) if kind is int else kind(s)
        except ValueError:
            raise argparse.ArgumentTypeError(f"not a number: '{s}'") from None
        if v < 0:
            raise argparse.ArgumentTypeError(f"must be >= 0, got {s}")
        return v
    return conv


def _positive(kind):
    def conv(s):
        v = _nonneg(kind)(s)
        if v == 0:
            raise argparse.ArgumentTypeError(f"must be > 0, got {s}")
        return v
    return conv


def _node(s):
    try:
        n = int(s, 0)
    except ValueError:
        raise argparse.ArgumentTypeError(f"not a node id: '{s}'") from None
    ids = contract.node_ids()
    if n not in ids:
        raise argparse.ArgumentTypeError(f"node {n} is not a configured cuff node "
                                         f"(proto/cuffs.json has {ids})")
    return n


def _can_id(s):
    v = _nonneg(int)(s)
    if v > 0x7FF:
        raise argparse.ArgumentTypeError(f"11-bit id wanted (0..0x7FF), got {s}")
    return v


def _plant_window(text):
    try:
        a, b = (float(x) for x in text.split(","))
    except ValueError:
        raise argparse.ArgumentTypeError(f"want FROM,UNTIL in plant seconds, got '{text}'") from None
    if not 0 <= a < b:
        raise argparse.ArgumentTypeError(f"want 0 <= FROM < UNTIL, got '{text}'")
    return int(a * 1e6), int(b * 1e6)


def _amount(p, rate_default):
    p.add_argument("--count", type=_nonneg(int), help="stop after this many frames")
    p.add_argument("--duration", type=_positive(float), help="stop after this many seconds")
    p.add_argument("--rate-hz", type=_nonneg(float), default=rate_default,
                   help=f"frames per second, 0 = as fast as possible (default {rate_default:g})")


def build_parser(prog, description):
    ap = argparse.ArgumentParser(prog=prog, description=description,
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--seed", type=_nonneg(int), default=1,
                    help="seed of every random choice (default 1): same seed, same faults")
    ap.add_argument("--log", metavar="FILE", help="append every injected action as JSON lines")
    sub = ap.add_subparsers(dest="cmd", metavar="SUBCOMMAND", required=True)

    p = sub.add_parser("replay", help="replay captured frames (candump -L log)")
    p.add_argument("--bus", required=True)
    p.add_argument("--file", required=True, help="candump -L log")
    p.add_argument("--node", type=_node, help="replay only this node's frames")
    p.add_argument("--speed", type=_nonneg(float), default=1.0,
                   help="time scale of the recorded spacing; 0 = back to back (default 1)")
    p.add_argument("--loop", type=_positive(int), default=1, help="times through the log")
    p.add_argument("--count", type=_nonneg(int), help="stop after this many frames")
    p.set_defaults(func=_run_injector, inject=additive.replay)

    p = sub.add_parser("spoof", help="frames at a node's ids (cantools-encoded)")
    p.add_argument("--bus", required=True)
    p.add_argument("--node", type=_node, required=True)
    p.add_argument("--msg", choices=additive.SPOOF_KINDS, default="hb")
    p.add_argument("--e2e", choices=("valid", "bad", "none"), default="valid",
                   help="valid: correct CRC; bad: CRC off by one; none: CRC byte 0")
    p.add_argument("--counter", choices=("fixed", "next", "random"), default="next",
                   help="alive counter per frame: fixed, incrementing, or random")
    p.add_argument("--counter-start", type=_prob_counter, help="first counter (default: random)")
    p.add_argument("--state", type=int, choices=range(4), default=2, help="HB state (default 2)")
    p.add_argument("--range-mm", type=int, default=1000,
                   help="PROX range of every module (default 1000: nothing near)")
    p.add_argument("--cycle", type=_nonneg(int), default=0, help="PROX cycle number")
    _amount(p, 100.0)
    p.set_defaults(func=_run_injector, inject=additive.spoof, check=_check_spoof)

    p = sub.add_parser("flood", help="high-priority frames as fast as possible")
    p.add_argument("--bus", required=True)
    p.add_argument("--id", type=_can_id, default=0, help="11-bit id (default 0x000)")
    p.add_argument("--dlc", type=int, choices=range(9), default=8)
    p.add_argument("--random-payload", action="store_true")
    p.add_argument("--plant-clock", metavar="IF",
                   help="pace on the emulated plant's time (STIM_TIME on IF) instead of the wall "
                        "clock: --per-plant-ms frames per plant millisecond")
    p.add_argument("--per-plant-ms", type=_positive(int), default=20,
                   help="with --plant-clock: frames per plant millisecond (default 20)")
    p.add_argument("--plant-window", type=_plant_window, metavar="FROM,UNTIL",
                   help="with --plant-clock: flood only while the plant time is in [FROM, UNTIL) s")
    _amount(p, 0.0)
    p.set_defaults(func=_run_injector, inject=additive.flood, check=_check_flood)

    p = sub.add_parser("dlc", help="frames at a node's ids with wrong DLCs")
    p.add_argument("--bus", required=True)
    p.add_argument("--node", type=_node, required=True)
    p.add_argument("--msg", choices=("hb", "prox", "diag", "cfg_rsp", "all"), default="all")
    p.add_argument("--sweep", action="store_true",
                   help="every wrong DLC in turn instead of random ones")
    _amount(p, 100.0)
    p.set_defaults(func=_run_injector, inject=additive.dlc, check=_need_amount)

    p = sub.add_parser("random", help="random ids, DLCs and payloads")
    p.add_argument("--bus", required=True)
    p.add_argument("--ids", choices=("contract", "any"), default="contract",
                   help="ids of cuff.dbc only, or any 11-bit id")
    _amount(p, 100.0)
    p.set_defaults(func=_run_injector, inject=additive.random_frames, check=_need_amount)

    p = sub.add_parser("gateway", help="faulty link node-side bus <-> host-side bus")
    p.add_argument("--node-bus", default="vcan2")
    p.add_argument("--host-bus", default="vcan0")
    p.add_argument("--node", type=_node, required=True, help="the node whose frames suffer")
    p.add_argument("--direction", choices=("up", "down", "both"), default="up",
                   help="up: node -> host frames (default); down: host -> node commands")
    p.add_argument("--drop", type=_prob, default=0.0)
    p.add_argument("--corrupt", type=_prob, default=0.0)
    p.add_argument("--dup", type=_prob, default=0.0)
    p.add_argument("--delay", type=_prob, default=0.0)
    p.add_argument("--delay-ms", type=_nonneg(float), default=20.0)
    p.add_argument("--reorder", type=_prob, default=0.0)
    p.add_argument("--hold-ms", type=_positive(float), default=50.0,
                   help="longest a reordered frame is held back (default 50)")
    p.add_argument("--duration", type=_positive(float), help="seconds (default: until SIGTERM)")
    p.add_argument("--count", type=_nonneg(int), help="stop after this many target frames")
    p.add_argument("--down-ids", choices=("all", "node"), default="all",
                   help="host -> node: forward every frame (default) or only SYNC and the node's own")
    p.add_argument("--plant-clock", metavar="IF",
                   help="stimulus bus whose STIM_TIME frames give the plant time (with --plant-window)")
    p.add_argument("--plant-window", type=_plant_window, metavar="FROM,UNTIL",
                   help="apply the faults only while the plant time is in [FROM, UNTIL) s")
    p.set_defaults(func=_run_gateway, check=_check_gateway)

    p = _sensor_parser(sub, "stuck-tof", "ToF of a module stuck at a range",
                       [("mm", "tof_mm"), ("status", "tof_status")])
    p.add_argument("--mm", type=int, default=500, help="the stuck range (default 500)")
    p.add_argument("--status", type=int, default=0, help="VL53L1X status (default 0)")

    p = _sensor_parser(sub, "stuck-cap", "capacitive channel of a module stuck on",
                       [("counts", "cap_counts")])
    p.add_argument("--counts", type=int, default=5_000_000,
                   help="the stuck raw count (default 5e6 aF: far above any baseline)")

    p = _sensor_parser(sub, "noise", "bursts of random readings",
                       [("max_mm", "tof_mm"), ("max_counts", "cap_counts")], check=_check_noise)
    p.add_argument("--burst-ms", type=_positive(float), default=100.0)
    p.add_argument("--every-ms", type=_positive(float), default=500.0)
    p.add_argument("--max-mm", type=int, default=1300)
    p.add_argument("--max-counts", type=int, default=2_000_000)
    return ap


def _sensor_parser(sub, name, hlp, limits, check=None):
    """A sensor-fault subcommand (sensor.run with its name) with the options all three share;
    limits: (option, stimulus.dbc signal) pairs whose values check (_check_sensor by default)
    range-checks."""
    p = sub.add_parser(name, help=hlp)
    p.add_argument("--stim", default="vcan1", help="stimulus bus (default vcan1)")
    p.add_argument("--node", type=_node, required=True)
    p.add_argument("--module", default="0", type=_module, help="module index or 'all'")
    p.add_argument("--follow", action="store_true",
                   help="also answer every true reading of the module at once")
    p.add_argument("--per-sample", type=_positive(int), default=2,
                   help="frames sent per true reading with --follow (default 2)")
    _amount(p, 500.0)
    p.set_defaults(func=_run_injector, inject=functools.partial(sensor.run, name),
                   check=functools.partial(check or _check_sensor, limits))
    return p


def _prob_counter(s):
    v = _nonneg(int)(s)
    if v > 14:
        raise argparse.ArgumentTypeError(f"alive counter runs 0..14, got {s}")
    return v


def _module(s):
    if s == "all":
        return s
    v = _nonneg(int)(s)
    return str(v)


# Cross-field checks argparse cannot express, one per subcommand (set_defaults(check=...));
# parser.error exits 2.

def _need_amount(ap, args):
    if args.count is None and args.duration is None:
        ap.error(f"{args.cmd}: give --count or --duration")


def _check_spoof(ap, args):
    _need_amount(ap, args)
    lo, hi = 0, 1023
    if not lo <= args.range_mm <= hi:
        ap.error(f"spoof: --range-mm must be in {lo}..{hi} (PROX mX_range), got {args.range_mm}")


def _check_flood(ap, args):
    _need_amount(ap, args)
    if args.plant_window is not None and args.plant_clock is None:
        ap.error("flood: --plant-window needs --plant-clock")


def _check_gateway(ap, args):
    if args.node_bus == args.host_bus:
        ap.error("gateway: --node-bus and --host-bus must differ")
    if (args.plant_window is None) != (args.plant_clock is None):
        ap.error("gateway: --plant-window and --plant-clock go together")


def _check_sensor(limits, ap, args):
    _need_amount(ap, args)
    if args.rate_hz <= 0:
        ap.error(f"{args.cmd}: --rate-hz must be > 0")
    msg = contract.stim_db().get_message_by_name(f"STIM_N{args.node}")
    top = int(msg.get_signal_by_name("module").maximum)
    if args.module != "all" and int(args.module) > top:
        ap.error(f"{args.cmd}: node {args.node} has modules 0..{top}, got --module {args.module}")
    for opt, name in limits:
        sig = msg.get_signal_by_name(name)
        lo, hi = int(sig.minimum), int(sig.maximum)
        v = getattr(args, opt)
        if not lo <= v <= hi:
            ap.error(f"{args.cmd}: --{opt.replace('_', '-')} must be in {lo}..{hi} "
                     f"({name} of stimulus.dbc), got {v}")


def _check_noise(limits, ap, args):
    _check_sensor(limits, ap, args)
    if args.burst_ms > args.every_ms:
        ap.error("noise: --burst-ms must not exceed --every-ms")
    if getattr(args, "burst_ms", 0) > getattr(args, "every_ms", 0):
        ap.error("noise: --burst-ms must not exceed --every-ms")


def parse(argv, prog="cuff-fault", description=None):
    """Parsed and cross-checked arguments (usage errors exit 2)."""
    ap = build_parser(prog, description)
    args = ap.parse_args(argv)
    if hasattr(args, "check"):
        args.check(ap, args)
    # Every subcommand's loop ends early, with its "end" record, once this is set: by
    # SIGTERM/SIGINT in main(), or by a caller that runs the tool in a thread (signals reach
    # only the main thread).
    args.stop = Stop()
    return args


def inject(args, log, rng):
    """Run the injector of a subcommand (any but gateway, which writes its own "end"); returns
    the totals its "end" record carries: frames (sent), lost, gaps, down_s (busio.Link)."""
    return args.inject(args, log, rng)


def _run_injector(args, log, rng, prog):
    t = inject(args, log, rng)
    log.write("end", **t)
    bus = getattr(args, "bus", None) or args.stim
    lost = f", {t['lost']} lost while {bus} was down ({t['gaps']} gaps)" if t["gaps"] else ""
    print(f"{prog} {args.cmd}: {t['frames']} frames sent{lost}", file=sys.stderr)


def _run_gateway(args, log, rng, prog):
    t = gateway.run(args, log, rng)
    print(f"{prog} gateway: " + ", ".join(f"{k} {v}" for k, v in t.items()), file=sys.stderr)


def main(argv=None, prog="cuff-fault", description=__doc__, stop=None):
    """The command line (console script cuff-fault, tools/cuff-fault); returns the exit status.
    stop: an object with set/is_set/wait (a busio.Stop, or a threading.Event for a caller that
    runs this in a thread and sets it from another one) that ends the run early when set; in the
    main thread SIGTERM and SIGINT set args.stop, a busio.Stop (a signal must not take a lock)."""
    argv = sys.argv[1:] if argv is None else argv
    args = parse(argv, prog, description)
    if stop is not None:
        args.stop = stop
    rng = random.Random(args.seed)
    log = ActionLog(args.log, args.cmd)
    log.write("start", argv=list(argv), seed=args.seed)
    before = {}
    if threading.current_thread() is threading.main_thread():
        for sig in (signal.SIGTERM, signal.SIGINT):
            before[sig] = signal.signal(sig, lambda *_: args.stop.set())
    try:
        args.func(args, log, rng, prog)
        return 0
    except ToolError as e:
        log.write("error", message=str(e))
        print(f"{prog}: error: {e}", file=sys.stderr)
        return 1
    finally:
        for sig, handler in before.items():     # a caller's own handlers (pytest's) come back
            signal.signal(sig, handler)
        log.close()
