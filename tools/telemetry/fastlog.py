"""read_log_fast: logread.read_log's Log of a well-formed log, made several times faster, for
programs that reduce many logs (tools/campaign's workers).

read_log decodes every message into a Python object with the generated LCM decoder (about 50 000
of them for 8 plant seconds: most of the time a report takes). Here nothing is done per message
in Python (but for channels of fewer than MIN_COLUMNAR messages, decoded one by one):

Framing, by C (tools/telemetry/lcmlog_index.c, loaded with ctypes): one walk along the chain of
events from offset 0 over the bytes read, which records each event's payload offset and length
and its channel (a Python pass over 50 000 headers, or numpy's search of the whole file for the
sync word, cost more than all the rest). The events are then grouped by channel, in log order.
Without the library (a checkout where `make` has not run), every log is read by read_log.

Decoding, a channel at a time: the messages of a channel that have the same length have the same
layout (LCM encodes big-endian, in field order; a variable array's or a string's length is in
the message, so equal lengths mean equal layouts for these types, and that is checked, with the
fingerprint, for every message), so each such group is gathered out of the file by one fancy
index and viewed with a structured dtype built from the generated type's __slots__,
__typenames__ and __dimensions__. The channel is then a Columns sequence: a field's array in
native byte order is made the first time it is asked for (a report reads about a third of the
fields), series.field reads those arrays directly, and indexing gives a row whose attributes
are what the generated decoder would have given (scalars as Python numbers, booleans as bool,
arrays as lists, strings as str).

Anything irregular (no event at offset 0, a chain of events that does not end at the end of the
file, a channel length lcm's reader refuses, a negative data length, a channel name that is not
UTF-8, more than MAX_CHANNELS channels, a payload that does not match its type's layout or
fingerprint, an empty log, no telemetry) is not judged here: the log is read again with
read_log, whose LogError names the file and offset as always. So read_log_fast(p) is
read_log(p) for every log, only faster for good ones (the tests compare both on real logs, on
logs with the sync word inside payloads, and on broken ones).
"""
import collections
import ctypes
import functools
import math
import mmap
import os
import pathlib
import struct

import numpy as np

from .channels import CHANNELS
from .logread import Log, read_log

# build/lib/liblcmlog_index.so of this checkout (tools/telemetry/lcmlog_index.c)
INDEX_LIBRARY = pathlib.Path(__file__).resolve().parents[2] / "build" / "lib" / "liblcmlog_index.so"
MAX_CHANNELS = 256  # a log of more channels is read by read_log
_PRIM = {"int8_t": "i1", "int16_t": ">i2", "int32_t": ">i4", "int64_t": ">i8", "float": ">f4",
         "double": ">f8", "boolean": "i1", "byte": "u1"}
# a channel with fewer messages than this is decoded message by message (events, run records)
MIN_COLUMNAR = 64


class _Irregular(Exception):
    """Not for this reader: read the log with read_log instead."""


class _Row:
    """One message of a Columns: its fields as the generated decoder gives them."""
    __slots__ = ("_c", "_i")

    def __init__(self, c, i):
        self._c, self._i = c, i

    def __getattr__(self, name):
        try:
            return self._c.value(name, self._i)
        except KeyError:
            raise AttributeError(name) from None


class Columns:
    """A channel's messages as arrays: field(name) -> array over the messages (n, *shape);
    len(), truth, indexing and iteration give rows. A field's array is made from the file's
    bytes the first time it is asked for (a report reads a third of the fields)."""

    def __init__(self, n, make, typenames):
        self._n, self._make, self._types, self._cols = n, make, typenames, {}

    def __len__(self):
        return self._n

    def __bool__(self):
        return self._n > 0

    def __getitem__(self, i):
        i = int(i)
        if i < 0:
            i += self._n
        if not 0 <= i < self._n:
            raise IndexError(i)
        return _Row(self, i)

    def __iter__(self):
        return (_Row(self, i) for i in range(self._n))

    def field(self, name):
        try:
            return self._cols[name]
        except KeyError:
            if name not in self._types:
                raise
        col = self._cols[name] = self._make(name)
        return col

    def value(self, name, i):
        v = self.field(name)[i]
        if isinstance(v, str):
            return v
        if isinstance(v, np.ndarray) and v.ndim:
            return v.tolist()
        v = v.item() if hasattr(v, "item") else v
        return bool(v) if self._types[name] == "boolean" else v


class _Ragged:
    """A variable array's column (its length differs between messages): each message's array,
    made when asked for (a report reads none of them). parts: [(message indices, their arrays
    (k, length))], one per layout group."""

    def __init__(self, n, parts):
        self._n, self._where, self._parts = n, None, parts

    def __len__(self):
        return self._n

    def __getitem__(self, i):
        if self._where is None:   # message -> (group, index in it)
            self._where = np.empty((self._n, 2), dtype=np.int64)
            for g, (idx, _) in enumerate(self._parts):
                self._where[idx, 0], self._where[idx, 1] = g, np.arange(len(idx))
        i = int(i)
        g, k = self._where[i + self._n if i < 0 else i].tolist()
        v = self._parts[g][1][k]
        return np.asarray(v, dtype=v.dtype.newbyteorder("="))

    def __iter__(self):
        return (self[i] for i in range(self._n))


def _layout(lcm_type, payload):
    """The structured dtype of one payload of lcm_type (its 8-byte fingerprint first) and the
    values that fix its layout (variable dimensions, string lengths)."""
    fields, fixes, values, off = [("_fingerprint", ">u8")], [], {}, 8
    for name, tn, dims in zip(lcm_type.__slots__, lcm_type.__typenames__, lcm_type.__dimensions__):
        if tn == "string":
            if dims or off + 4 > len(payload):
                raise _Irregular
            (n,) = struct.unpack_from(">I", payload, off)
            if n < 1:
                raise _Irregular
            fields += [(f"_len_{name}", ">u4"), (name, f"S{n}")]
            fixes.append((f"_len_{name}", n))
            off += 4 + n
            continue
        if tn not in _PRIM:
            raise _Irregular   # a nested type: not in our telemetry
        shape = ()
        if dims:
            shape = tuple(d if isinstance(d, int) else values[d] for d in dims)
            if any(s < 0 for s in shape):
                raise _Irregular
            fixes += [(d, values[d]) for d in dims if not isinstance(d, int)]
        dt = np.dtype(_PRIM[tn])
        size = dt.itemsize * math.prod(shape)
        if off + size > len(payload):
            raise _Irregular
        if not shape:
            values[name] = np.frombuffer(payload, dt, 1, off)[0].item()
        fields.append((name, dt, shape) if shape else (name, dt))
        off += size
    if off != len(payload):
        raise _Irregular
    return np.dtype(fields), sorted(set(fixes))


def _window(data, itemsize):
    """data as a read-only array of itemsize-byte records, one at every byte offset (a stride of
    one byte): _window(data, n)[starts] gathers the n bytes at each of those offsets into one
    contiguous array in a single fancy index (a structured dtype is then a view of it: gathering
    with that dtype directly is several times slower)."""
    return np.ndarray((len(data) - itemsize + 1,), dtype=f"V{itemsize}", buffer=data, strides=(1,))


def _groups(keys):
    """The distinct values of keys, ascending, and for each the indices where it occurs, in
    order."""
    if (keys == keys[0]).all():
        return keys[:1], [np.arange(len(keys))]
    distinct, inverse = np.unique(keys, return_inverse=True)
    order = np.argsort(inverse.reshape(-1), kind="stable")
    return distinct, np.split(order, np.cumsum(np.bincount(inverse.reshape(-1)))[:-1])


def _columns(lcm_type, data, starts, lengths):
    """Columns of a channel's payloads (data[s:s + n] for s, n in zip(starts, lengths)), one
    layout per group of equal lengths. Each group's payloads are gathered out of the file by one
    fancy index (one pass over the messages: gathering field by field took twice as long, each
    pass missing the cache on every message) and checked, for every message: the fingerprint
    and the values that fix the layout (else _Irregular). A field's array in native byte order
    is made the first time it is asked for."""
    n = len(starts)
    fingerprint = int.from_bytes(lcm_type._get_packed_fingerprint(), "big")
    groups = []   # (message indices, their payloads as the layout's records)
    for size, idx in zip(*_groups(lengths)):
        first, size = int(starts[idx[0]]), int(size)
        dt, fixes = _layout(lcm_type, data[first:first + size])
        arr = _window(data, size)[starts[idx]].view(dt)
        if (arr["_fingerprint"] != fingerprint).any():
            raise _Irregular
        for f, v in fixes:
            if (arr[f] != v).any():
                raise _Irregular
        groups.append((idx, arr))
    typenames = dict(zip(lcm_type.__slots__, lcm_type.__typenames__))

    def make(name):
        if typenames[name] == "string":
            out = np.empty(n, dtype=object)
            for idx, arr in groups:
                for b, where in zip(*_groups(arr[name])):
                    out[idx[where]] = b.decode("utf-8", "replace")
            return out.tolist()
        parts = [(idx, arr[name]) for idx, arr in groups]
        native = parts[0][1].dtype.newbyteorder("=")
        if len(parts) == 1:
            return parts[0][1].astype(native)
        if len({col.shape[1:] for _, col in parts}) > 1:   # a variable array whose length varies
            return _Ragged(n, parts)
        out = np.empty((n,) + parts[0][1].shape[1:], dtype=native)
        for idx, col in parts:
            out[idx] = col
        return out

    return Columns(n, make, typenames)


class _Events(ctypes.Structure):   # lcmlog_index.h: lli_events
    _fields_ = [("max_events", ctypes.c_int64), ("payload_off", ctypes.c_void_p),
                ("payload_len", ctypes.c_void_p), ("channel", ctypes.c_void_p)]


class _Channels(ctypes.Structure):   # lcmlog_index.h: lli_channels
    _fields_ = [("max_channels", ctypes.c_int32), ("name_off", ctypes.c_void_p),
                ("name_len", ctypes.c_void_p)]


_IndexLibrary = collections.namedtuple("_IndexLibrary", "index max_events")


@functools.cache
def index_library():
    """lli_index and lli_max_events from build/lib/liblcmlog_index.so (built by `make`), or None
    when it is not built, or is an older build without them: then read_log_fast is read_log."""
    try:
        lib = ctypes.CDLL(str(INDEX_LIBRARY))
        index, max_events = lib.lli_index, lib.lli_max_events
    except (OSError, AttributeError):
        return None
    index.argtypes = [ctypes.c_void_p, ctypes.c_int64, ctypes.POINTER(_Events), ctypes.POINTER(_Channels),
                      ctypes.POINTER(ctypes.c_int64), ctypes.POINTER(ctypes.c_int32)]
    index.restype = ctypes.c_int
    max_events.argtypes, max_events.restype = [ctypes.c_int64], ctypes.c_int64
    return _IndexLibrary(index, max_events)


def _frame(data):
    """The events of data: {channel: (payload offsets, payload lengths)} in log order, and the
    number of events; _Irregular where the framing is not exactly LCM's (read_log then says
    where) or the index library is not built."""
    lib = index_library()
    if lib is None:
        raise _Irregular
    buf = np.frombuffer(data, np.uint8)
    m = lib.max_events(len(data))
    off, lens, chan = np.empty(m, np.int64), np.empty(m, np.int32), np.empty(m, np.int32)
    name_off, name_len = np.empty(MAX_CHANNELS, np.int64), np.empty(MAX_CHANNELS, np.int32)
    ev = _Events(m, off.ctypes.data, lens.ctypes.data, chan.ctypes.data)
    ch = _Channels(MAX_CHANNELS, name_off.ctypes.data, name_len.ctypes.data)
    n, nch = ctypes.c_int64(), ctypes.c_int32()
    if lib.index(buf.ctypes.data, len(data), ctypes.byref(ev), ctypes.byref(ch), ctypes.byref(n), ctypes.byref(nch)):
        raise _Irregular   # irregular, or more than MAX_CHANNELS channels
    n, nch = n.value, nch.value
    off, lens, chan = off[:n], lens[:n], chan[:n]
    by_channel = {}
    try:
        for c in range(nch):
            idx = np.flatnonzero(chan == c)   # its events, in log order
            name = data[name_off[c]:name_off[c] + name_len[c]].decode()
            by_channel[name] = (off[idx], lens[idx].astype(np.int64))
    except UnicodeDecodeError:
        raise _Irregular from None   # read_log's reader refuses it in its own way
    return by_channel, n


def _contents(path, mapped):
    """The file's bytes: read, or (mapped) its page-cache pages mapped read-only, which saves
    copying them (a fifth of reading an 8-plant-second log)."""
    with open(path, "rb") as f:
        size = os.fstat(f.fileno()).st_size
        if not mapped or size == 0:
            return f.read()
        return mmap.mmap(f.fileno(), size, flags=mmap.MAP_PRIVATE | getattr(mmap, "MAP_POPULATE", 0),
                         prot=mmap.PROT_READ)


def read_log_fast(path, mapped=False):
    """logread.read_log(path), decoded a channel at a time (module docstring). mapped: map the
    file instead of reading it, only for a file that nobody truncates meanwhile (the process
    would die of SIGBUS reading past its new end), as a campaign worker's own log."""
    path = os.fspath(path)
    try:
        data = _contents(path, mapped)
        by_channel, n_events = _frame(data)
        none = (np.zeros(0, dtype=np.int64),) * 2
        frames = {ch: by_channel.get(ch, none) for ch in CHANNELS}
        unknown = {ch: len(starts) for ch, (starts, _) in by_channel.items() if ch not in CHANNELS}
        if not any(len(starts) for starts, _ in frames.values()):
            raise _Irregular
        messages = {}
        for ch, (starts, lengths) in frames.items():
            t = CHANNELS[ch]
            if len(starts) < MIN_COLUMNAR:
                try:
                    messages[ch] = [t.decode(data[s:s + n])
                                    for s, n in zip(starts.tolist(), lengths.tolist())]
                except Exception:
                    raise _Irregular from None
            else:
                messages[ch] = _columns(t, data, starts, lengths)
    except (_Irregular, OSError):
        return read_log(path)
    return Log(path=path, size_bytes=len(data), n_events=n_events, messages=messages,
               counts={ch: len(starts) for ch, (starts, _) in frames.items()}, unknown_channels=unknown)
