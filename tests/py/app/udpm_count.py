"""Count what reaches an LCM subscriber on the default transport, per channel, losing nothing
LCM's receive thread took off the socket: the subscription's queue is unbounded
(set_queue_capacity(0); LCM's default of 30 drops silently when the handler falls behind a
burst, which lcm-logger keeps). usage: udpm_count.py URL OUT.json; SIGTERM ends it and writes
{"channels": {CHANNEL: count}}."""
import collections
import json
import select
import signal
import sys

import lcm


def main(url, out):
    counts = collections.Counter()
    stop = []
    signal.signal(signal.SIGTERM, lambda *_: stop.append(1))
    lc = lcm.LCM(url)
    sub = lc.subscribe(".*", lambda ch, _data: counts.update([ch]))
    sub.set_queue_capacity(0)
    # select, not handle_timeout: Python retries an interrupted select after the handler ran
    # (PEP 475), where LCM's own select would fail with EINTR.
    while not stop:
        if select.select([lc.fileno()], [], [], 0.05)[0]:
            lc.handle()
    while select.select([lc.fileno()], [], [], 0)[0]:   # what is queued already
        lc.handle()
    with open(out, "w") as f:
        json.dump({"channels": counts}, f)


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2])
