"""campaign_worker.keep_heap: a worker keeps freed memory for the next sample's log instead of
mapping fresh pages (and faulting on each) every time, even started as Dask's nanny starts it
(MALLOC_TRIM_THRESHOLD_=65536)."""
import os
import subprocess
import sys

from camphelp import ROOT

PROBE = """
import ctypes, sys
import numpy as np
from cufftools.campaign_worker import keep_heap
class Mallinfo2(ctypes.Structure):
    _fields_ = [(n, ctypes.c_size_t) for n in ("arena", "ordblks", "smblks", "hblks", "hblkhd", "usmblks",
                                               "fsmblks", "uordblks", "fordblks", "keepcost")]
mallinfo2 = ctypes.CDLL(None).mallinfo2
mallinfo2.restype = Mallinfo2
if sys.argv[1] == "keep":
    assert keep_heap(), "glibc refused the settings"
# the size of one 8-plant-second log's bytes: allocated and written, then freed
a = np.ones(12 << 17)
mapped = mallinfo2().hblkhd
del a
print(mapped, mallinfo2().fordblks)
"""


def heap_after(mode):
    """(bytes in mmapped blocks while the 12 MiB array lives, free bytes kept in the heap after
    it is freed) in a fresh interpreter."""
    env = dict(os.environ, MALLOC_TRIM_THRESHOLD_="65536", PYTHONPATH=str(ROOT / "tools"))
    r = subprocess.run([sys.executable, "-c", PROBE, mode], capture_output=True, text=True, env=env, timeout=60)
    assert r.returncode == 0, r.stderr
    mapped, kept = r.stdout.split()
    return int(mapped), int(kept)


def test_keep_heap_takes_log_sized_blocks_from_the_heap_and_keeps_them():
    mib = 1 << 20
    mapped, kept = heap_after("none")
    # the default: the block is its own mapping, unmapped when freed (the next sample maps again)
    assert mapped >= 12 * mib and kept < 12 * mib, (mapped, kept)
    mapped, kept = heap_after("keep")
    assert mapped < mib and kept >= 12 * mib, (mapped, kept)
