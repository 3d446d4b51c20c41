"""Load proto/body_regions.json, the one table of ISO/TS 15066 body regions.

Plant (sim/, through the generated build/gen/body_regions.h), controller (host/, the same
header) and the report (tools/telemetry/iso15066.py) take their values from it.
"""
from __future__ import annotations

import json
import pathlib
import re
from dataclasses import dataclass

DEFAULT_PATH = pathlib.Path(__file__).with_name("body_regions.json")
_NAME = re.compile(r"^[a-z][a-z0-9_]{0,23}$")


class BodyRegionError(ValueError):
    """The table is malformed; the message names the file and the field."""


@dataclass(frozen=True)
class Region:
    name: str                        # scenario key value, e.g. "hand"
    description: str                 # the TS's wording, e.g. "hands and fingers"
    quasi_static_force_n: float      # Table A.2
    effective_mass_kg: float         # Table A.3, m_H
    spring_constant_n_per_mm: float  # Table A.3, K


@dataclass(frozen=True)
class Table:
    source: str
    transient_factor: float          # A.3.2: transient contact may reach this x quasi-static
    regions: tuple                   # of Region, in file order


def _num(obj, key, where):
    val = obj.get(key)
    if isinstance(val, bool) or not isinstance(val, (int, float)) or not val > 0:
        raise BodyRegionError(f"{where}: '{key}' must be a positive number, got {val!r}")
    return float(val)


def load(path=DEFAULT_PATH):
    path = pathlib.Path(path)
    try:
        doc = json.loads(path.read_text())
    except (OSError, json.JSONDecodeError) as exc:
        raise BodyRegionError(f"{path}: {exc}") from exc
    if not isinstance(doc.get("source"), str) or not isinstance(doc.get("regions"), list):
        raise BodyRegionError(f"{path}: needs 'source' (text) and 'regions' (list)")
    regions, seen = [], set()
    for i, r in enumerate(doc["regions"]):
        where = f"{path}: regions[{i}]"
        name = r.get("name")
        if not isinstance(name, str) or not _NAME.match(name) or name in seen or name == "none":
            raise BodyRegionError(f"{where}: 'name' must be a new lower_case identifier, got {name!r}")
        if not isinstance(r.get("description"), str):
            raise BodyRegionError(f"{where}: missing 'description'")
        seen.add(name)
        regions.append(Region(name, r["description"], _num(r, "quasi_static_force_n", where),
                              _num(r, "effective_mass_kg", where),
                              _num(r, "spring_constant_n_per_mm", where)))
    if not regions:
        raise BodyRegionError(f"{path}: no regions")
    return Table(doc["source"], _num(doc, "transient_factor", str(path)), tuple(regions))
