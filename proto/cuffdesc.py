"""Load proto/cuffs.json, the one description of the cuffs, and derive module poses.

Used by the C header generator (proto/gen_cuff_desc.py) and by every Python tool, so
that module counts, node ids and geometry have a single source.
"""
from __future__ import annotations

import json
import math
import pathlib
from dataclasses import dataclass

DEFAULT_PATH = pathlib.Path(__file__).with_name("cuffs.json")


class CuffDescError(ValueError):
    """The description file is malformed; the message names the file and the field."""


@dataclass(frozen=True)
class Module:
    index: int            # module index within its cuff, 0-based
    pos_m: tuple          # (3,) position in the link frame
    dir: tuple            # (3,) unit viewing direction in the link frame


@dataclass(frozen=True)
class Cuff:
    cuff: int             # 1..3
    node_id: int
    link: int             # 1..7
    radius_m: float
    modules: tuple        # of Module


def _field(obj, key, kind, where):
    if key not in obj:
        raise CuffDescError(f"{where}: missing field '{key}'")
    val = obj[key]
    if kind is float and isinstance(val, int) and not isinstance(val, bool):
        val = float(val)
    if not isinstance(val, kind) or isinstance(val, bool):
        raise CuffDescError(f"{where}: field '{key}' must be {kind.__name__}, got {val!r}")
    return val


def load(path: str | pathlib.Path = DEFAULT_PATH) -> list[Cuff]:
    path = pathlib.Path(path)
    try:
        doc = json.loads(path.read_text())
    except (OSError, json.JSONDecodeError) as exc:
        raise CuffDescError(f"{path}: {exc}") from exc
    cuffs = []
    for n, c in enumerate(_field(doc, "cuffs", list, str(path))):
        where = f"{path}: cuffs[{n}]"
        cuff = _field(c, "cuff", int, where)
        link = _field(c, "link", int, where)
        if not 1 <= link <= 7:
            raise CuffDescError(f"{where}: link {link} is not 1..7")
        radius = _field(c, "radius_m", float, where)
        mods = []
        for r, ring in enumerate(_field(c, "rings", list, where)):
            rw = f"{where}.rings[{r}]"
            z = _field(ring, "z_m", float, rw)
            count = _field(ring, "count", int, rw)
            phase = math.radians(_field(ring, "phase_deg", float, rw))
            for k in range(count):
                a = phase + 2.0 * math.pi * k / count
                d = (math.cos(a), math.sin(a), 0.0)
                mods.append(Module(len(mods), (radius * d[0], radius * d[1], z), d))
        cuffs.append(Cuff(cuff, _field(c, "node_id", int, where), link, radius, tuple(mods)))
    if [c.cuff for c in cuffs] != list(range(1, len(cuffs) + 1)):
        raise CuffDescError(f"{path}: cuffs must be numbered 1..N in order")
    return cuffs
