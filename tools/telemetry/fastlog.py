"""read_log_fast: logread.read_log's Log of a well-formed log, made several times faster, for
programs that reduce many logs (tools/campaign's workers).

read_log decodes every message into a Python object with the generated LCM decoder (about 50 000
of them for 8 plant seconds: most of the time a report takes). Here the file is framed with
struct over its bytes, and each channel's payloads are decoded at once by numpy: the messages of
a channel that have the same length have the same layout (LCM encodes big-endian, in field
order; a variable array's or a string's length is in the message, so equal lengths mean equal
layouts for these types, and that is checked), so each such group is one np.frombuffer with a
structured dtype built from the generated type's __slots__, __typenames__ and __dimensions__.
The channel is then a Columns sequence: series.field reads its arrays directly, and indexing
gives a row whose attributes are what the generated decoder would have given (scalars as
Python numbers, booleans as bool, arrays as lists, strings as str).

Anything irregular (a bad sync word, an event running past the end of the file, a payload that
does not match its type's layout or fingerprint, an empty log, no telemetry) is not judged here:
the log is read again with read_log, whose LogError names the file and offset as always. So
read_log_fast(p) is read_log(p) for every log, only faster for good ones (the tests compare
both on real logs and on broken ones).
"""
import math
import os
import struct

import numpy as np

from .channels import CHANNELS
from .logread import EVENT_HEADER_BYTES, Log, read_log

SYNC = 0xEDA1DA01
_HEADER = struct.Struct(">Iqqii")   # sync, event number, timestamp, channel length, data length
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


def _columns(lcm_type, payloads):
    """Columns of a channel's payloads, decoded one layout group at a time."""
    n = len(payloads)
    fingerprint = int.from_bytes(lcm_type._get_packed_fingerprint(), "big")
    lengths = np.fromiter(map(len, payloads), dtype=np.int64, count=n)
    if (lengths == lengths[0]).all():
        groups = [np.arange(n)]
    else:
        _, inverse = np.unique(lengths, return_inverse=True)
        order = np.argsort(inverse, kind="stable")
        groups = np.split(order, np.flatnonzero(np.diff(inverse[order])) + 1)
    decoded = []
    for idx in groups:
        dt, fixes = _layout(lcm_type, payloads[idx[0]])
        data = b"".join(payloads) if len(idx) == n else b"".join([payloads[i] for i in idx.tolist()])
        arr = np.frombuffer(data, dtype=dt)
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
                distinct, inverse = np.unique(arr[name], return_inverse=True)
                text = np.array([b.decode("utf-8", "replace") for b in distinct.tolist()], dtype=object)
                out[idx] = text[inverse.reshape(-1)]
            cols[name] = out.tolist()
            continue
        shapes = {arr.dtype[name].shape for _, arr in decoded}
        if len(shapes) == 1:
            sub = decoded[0][1].dtype[name]
            out = np.empty((n,) + sub.shape, dtype=sub.base.newbyteorder("="))
            for idx, arr in decoded:
                out[idx] = arr[name]
        else:   # a variable array whose length differs between messages
            out = _Ragged(n, name, decoded)
        cols[name] = out
    return Columns(n, cols, typenames)


def _frame(data):
    """{channel: [payload, ...]} in log order and the number of events, or _Irregular where
    the framing is not exactly LCM's (read_log then says where)."""
    by_channel, off, size, n = {}, 0, len(data), 0
    view = memoryview(data)
    unpack, head = _HEADER.unpack_from, EVENT_HEADER_BYTES
    while off < size:
        if off + head > size:
            raise _Irregular
        sync, _, _, clen, dlen = unpack(data, off)
        start = off + head + clen
        end = start + dlen
        if sync != SYNC or clen < 0 or dlen < 0 or end > size:
            raise _Irregular
        ch = data[off + head:start]
        lst = by_channel.get(ch)
        if lst is None:
            lst = by_channel[ch] = []
        lst.append(view[start:end])
        off = end
        n += 1
    return {ch.decode("utf-8", "replace"): ps for ch, ps in by_channel.items()}, n


def read_log_fast(path):
    """logread.read_log(path), decoded a channel at a time (module docstring)."""
    path = os.fspath(path)
    try:
        with open(path, "rb") as f:
            data = f.read()
        by_channel, n_events = _frame(data)
        if not n_events:
            raise _Irregular
        payloads = {ch: by_channel.get(ch, []) for ch in CHANNELS}
        unknown = {ch: len(ps) for ch, ps in by_channel.items() if ch not in CHANNELS}
        if not any(payloads.values()):
            raise _Irregular
        messages = {}
        for ch, ps in payloads.items():
            t = CHANNELS[ch]
            if len(ps) < MIN_COLUMNAR:
                try:
                    messages[ch] = [t.decode(bytes(p)) for p in ps]
                except Exception:
                    raise _Irregular from None
            else:
                messages[ch] = _columns(t, ps)
    except (_Irregular, OSError):
        return read_log(path)
    return Log(path=path, size_bytes=len(data), n_events=n_events, messages=messages,
               counts={ch: len(ps) for ch, ps in payloads.items()}, unknown_channels=unknown)
