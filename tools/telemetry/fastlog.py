"""read_log_fast: logread.read_log's Log of a well-formed log, made several times faster, for
programs that reduce many logs (tools/campaign's workers).

read_log decodes every message into a Python object with the generated LCM decoder (about 50 000
of them for 8 plant seconds: most of the time a report takes). Here nothing is done per message
in Python (but for channels of fewer than MIN_COLUMNAR messages, decoded one by one):

Framing, by numpy over the whole file. Every offset where the sync word stands and a header
fits is a candidate event start; each candidate's channel and data lengths give where its event
would end. Normally each candidate ends where the next begins and the last at the end of the
file: those are the events. Otherwise (the sync word inside a payload, or a broken log) the
events are the candidates on the path from offset 0, each to the candidate where it ends, made by
pointer doubling in about log2(events) vectorised steps; the path must end exactly at the end
of the file. The events are then grouped by channel, one vectorised comparison of the channel
names of one length per channel.

Decoding, a channel at a time: the messages of a channel that have the same length have the same
layout (LCM encodes big-endian, in field order; a variable array's or a string's length is in
the message, so equal lengths mean equal layouts for these types, and that is checked), so each
such group is gathered out of the file by one fancy index and viewed with a structured dtype
built from the generated type's __slots__, __typenames__ and __dimensions__. The channel is then
a Columns sequence: series.field reads its arrays directly, and indexing gives a row whose
attributes are what the generated decoder would have given (scalars as Python numbers, booleans
as bool, arrays as lists, strings as str).

Anything irregular (no event at offset 0, a path of events that does not end at the end of the
file, a channel length lcm's reader refuses, a negative data length, a channel name that is not
UTF-8, more than MAX_CHANNELS channels, a payload that does not match its type's layout or
fingerprint, an empty log, no telemetry) is not judged here: the log is read again with
read_log, whose LogError names the file and offset as always. So read_log_fast(p) is
read_log(p) for every log, only faster for good ones (the tests compare both on real logs, on
logs with the sync word inside payloads, and on broken ones).
"""
import math
import os
import struct

import numpy as np

from .channels import CHANNELS
from .logread import EVENT_HEADER_BYTES, Log, read_log

SYNC = 0xEDA1DA01
CHANNEL_MAX = 999   # the longest channel name lcm's reader accepts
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
    len(), truth, indexing and iteration give rows."""

    def __init__(self, n, cols, typenames):
        self._n, self._cols, self._types = n, cols, typenames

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
        return self._cols[name]

    def value(self, name, i):
        v = self._cols[name][i]
        if isinstance(v, str):
            return v
        if isinstance(v, np.ndarray) and v.ndim:
            return v.tolist()
        v = v.item() if hasattr(v, "item") else v
        return bool(v) if self._types[name] == "boolean" else v


class _Ragged:
    """A variable array's column (its length differs between messages): each message's array,
    made when asked for (a report reads none of them)."""

    def __init__(self, n, name, decoded):
        self._n, self._where = n, None
        self._name, self._decoded = name, decoded

    def __len__(self):
        return self._n

    def __getitem__(self, i):
        if self._where is None:   # message -> (group, index in it)
            self._where = np.empty((self._n, 2), dtype=np.int64)
            for g, (idx, _) in enumerate(self._decoded):
                self._where[idx, 0], self._where[idx, 1] = g, np.arange(len(idx))
        i = int(i)
        g, k = self._where[i + self._n if i < 0 else i].tolist()
        v = self._decoded[g][1][self._name][k]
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
    """Columns of a channel's payloads (data[s:s + n] for s, n in zip(starts, lengths)),
    decoded one layout group at a time."""
    n = len(starts)
    fingerprint = int.from_bytes(lcm_type._get_packed_fingerprint(), "big")
    decoded = []
    for size, idx in zip(*_groups(lengths)):
        first, size = int(starts[idx[0]]), int(size)
        dt, fixes = _layout(lcm_type, data[first:first + size])
        arr = _window(data, size)[starts[idx]].view(dt)
        if (arr["_fingerprint"] != fingerprint).any():
            raise _Irregular
        for f, v in fixes:
            if (arr[f] != v).any():
                raise _Irregular
        decoded.append((idx, arr))
    cols = {}
    typenames = dict(zip(lcm_type.__slots__, lcm_type.__typenames__))
    for name, tn in typenames.items():
        if tn == "string":
            out = np.empty(n, dtype=object)
            for idx, arr in decoded:
                for b, where in zip(*_groups(arr[name])):
                    out[idx[where]] = b.decode("utf-8", "replace")
            cols[name] = out.tolist()
            continue
        shapes = {arr.dtype[name].shape for _, arr in decoded}
        if len(decoded) == 1:
            out = decoded[0][1][name]
            out = out.astype(out.dtype.newbyteorder("="))
        elif len(shapes) == 1:
            sub = decoded[0][1].dtype[name]
            out = np.empty((n,) + sub.shape, dtype=sub.base.newbyteorder("="))
            for idx, arr in decoded:
                out[idx] = arr[name]
        else:   # a variable array whose length differs between messages
            out = _Ragged(n, name, decoded)
        cols[name] = out
    return Columns(n, cols, typenames)


def _candidates(data):
    """Every offset of data where the sync word is and an event header fits, ascending."""
    last = len(data) - EVENT_HEADER_BYTES
    sync = int.from_bytes(SYNC.to_bytes(4, "big"), "little")
    return np.sort(np.concatenate([   # the offsets 4i + k, one aligned view per k
        np.flatnonzero(np.frombuffer(data, "<u4", (last - k) // 4 + 1, k) == sync) * 4 + k
        for k in range(4)]), kind="stable")


def _chain(succ):
    """The path from candidate 0 to the end of the file, as candidate indices in order; succ[i]
    is the candidate where candidate i's event ends, m = len(succ) where it ends at the end of
    the file, m + 1 where neither (_Irregular if the path meets one). Each candidate's next
    lies after it, so the path is 0, succ[0], succ[succ[0]], ... up to m, made by pointer
    doubling: from the first 2^k nodes of the path and every node's 2^k-th successor, one gather
    gives the next 2^k nodes and another every node's 2^(k+1)-th successor, so about
    log2(events) vectorised steps."""
    m = len(succ)
    jump = np.concatenate([succ, [m, m + 1]])   # the end and none lead to themselves
    path = np.zeros(1, dtype=jump.dtype)
    while path[-1] < m:
        path = np.concatenate([path, jump[path]])
        jump = jump[jump]
    if path[-1] != m:
        raise _Irregular
    return path[:np.searchsorted(path, m)]


def _channels(data, cs, clen):
    """[(channel bytes, indices of its events in log order)] in order of first appearance, for
    the events whose channel names are data[cs:cs + clen]: one pass over the events of the same
    channel length per channel."""
    out, left, by_len = [], np.ones(len(cs), dtype=bool), {}
    i = 0
    while left[i]:
        n = int(clen[i])
        if n not in by_len:
            same = np.flatnonzero(clen == n)
            by_len[n] = same, _window(data, n)[cs[same]].view(f"S{n}")
        same, names = by_len[n]
        ev = same[names == names[np.searchsorted(same, i)]]   # same length: equal bytes
        out.append((data[cs[i]:cs[i] + n], ev))
        if len(out) > MAX_CHANNELS:
            raise _Irregular
        left[ev] = False
        i = int(np.argmax(left))
    return out


def _frame(data):
    """The events of data: {channel: (payload offsets, payload lengths)} in log order, and the
    number of events; _Irregular where the framing is not exactly LCM's (read_log then says
    where)."""
    size, head = len(data), EVENT_HEADER_BYTES
    if size < head:
        raise _Irregular
    cand = _candidates(data)
    if not len(cand) or cand[0] != 0:
        raise _Irregular
    lens = _window(data, 8)[cand + head - 8].view([("c", ">i4"), ("d", ">i4")])   # the header's end
    clen, dlen = lens["c"].astype(np.int64), lens["d"].astype(np.int64)
    nxt = cand + head + clen + dlen
    bad = (clen < 1) | (clen > CHANNEL_MAX) | (dlen < 0)   # lcm's reader refuses these
    if bad.any() or nxt[-1] != size or (nxt[:-1] != cand[1:]).any():
        # sync words inside payloads, or a broken log: follow the events from offset 0
        m = len(cand)
        succ = np.searchsorted(cand, nxt)
        succ[cand[np.minimum(succ, m - 1)] != nxt] = m + 1
        succ[nxt == size] = m
        succ[bad] = m + 1
        events = _chain(succ)
        cand, clen, dlen = cand[events], clen[events], dlen[events]
    cs = cand + head
    try:
        by_channel = {ch.decode(): (cs[ev] + clen[ev], dlen[ev])
                      for ch, ev in _channels(data, cs, clen)}
    except UnicodeDecodeError:
        raise _Irregular from None   # read_log's reader refuses it in its own way
    return by_channel, len(cs)


def read_log_fast(path):
    """logread.read_log(path), decoded a channel at a time (module docstring)."""
    path = os.fspath(path)
    try:
        with open(path, "rb") as f:
            data = f.read()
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
