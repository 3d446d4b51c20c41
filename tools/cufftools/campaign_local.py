"""What a worker process of tools/campaign's own LocalCluster does as it starts (a Dask preload,
LOCAL_WORKER_PRELOAD): it leaves Ctrl-C to the campaign's client.

A Ctrl-C at a terminal is a SIGINT to every process of the foreground process group: the
client, the LocalCluster's worker processes and the robot-host runs they started. The client
owns the interrupt: it stops collecting, says what is cached and closes the cluster, whose
nannies then stop the workers. A worker process that took the SIGINT too died of it, printing
a KeyboardInterrupt traceback per worker over the client's message. So these processes ignore
SIGINT. Their robot-host runs do not (robot-host sets its own handler): they stop, exit 130,
and their samples are lost, not cached (campaign_worker.SampleInterrupted).

A Ctrl-C in the half second in which the LocalCluster starts still reaches its worker
processes as they import, before this runs, and each prints its KeyboardInterrupt; the
campaign stops all the same (130). Ignoring SIGINT in the client for that time, so that they
inherit it, would lose a Ctrl-C that came then: numpy's BLAS threads, which no one can make
block it, take it and drop it.

The workers of a cluster someone started by hand (`dask worker`, --scheduler) keep their
SIGINT: it is how their owner stops them. Only tools/campaign's LocalCluster loads this.
"""
import signal

LOCAL_WORKER_PRELOAD = __name__


def dask_setup(worker):  # noqa: ARG001  (Dask's preload hook; runs on the worker's main thread)
    signal.signal(signal.SIGINT, signal.SIG_IGN)
