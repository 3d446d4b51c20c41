"""Campaign files (campaigns/*.toml, docs/campaigns.md): reading and checking them, drawing the
samples, report keys, pass criteria.

A campaign file names a base scenario (or several, one drawn per sample), fixed and drawn
`--set` overrides of any scenario key, how many samples and the seed, the tools/report keys to
collect and pass criteria over them. Everything wrong in it is a CampaignError naming the file,
the key and what is allowed. Nothing here runs robot-host: campaign.py's preflight checks what
only robot-host and a report can tell (that the keys exist, that the values are admitted).
"""
import dataclasses
import hashlib
import math
import re
import tomllib

import numpy as np

from . import ROOT

DISTS = ("uniform", "normal", "choice", "int")
# the keys each table may hold; a key of none of these is an error listing them
CAMPAIGN_KEYS = ("name", "scenario", "samples", "seed", "duration_s", "timeout_s")
REPORT_KEYS = ("metrics", "scatter", "histograms", "worst_by", "worst_order", "worst_count", "group_by")
TABLES = ("campaign", "set", "vary", "report", "criteria")
DIST_KEYS = {
    "uniform": ("low", "high", "decimals"),
    "normal": ("mean", "sd", "min", "max", "decimals"),
    "choice": ("values", "weights"),
    "int": ("low", "high"),
}
OPS = ("==", "!=", "<=", ">=", "<", ">")
MAX_SAMPLES = 1_000_000
SCENARIO = "scenario"   # the name of the drawn base scenario among the drawn values
# a scenario key, section.key as --set takes it: [robot] payload_mass_kg -> robot.payload_mass_kg
SCEN_KEY = re.compile(r"^[a-z][a-z_]*[0-9]*\.[a-z][a-z0-9_]*$")
# the smallest probability a normal's bounds may hold (else rejection sampling would not end)
NORMAL_MIN_MASS = 1e-3


class CampaignError(Exception):
    """A campaign file that cannot be run: names the file, the key and what is allowed."""

    def __init__(self, path, key, what):
        self.path, self.key, self.what = str(path), key, what
        super().__init__(f"{path}: {key}: {what}" if key else f"{path}: {what}")


@dataclasses.dataclass(frozen=True)
class Dist:
    key: str          # the scenario key it draws (section.key), or "scenario"
    kind: str         # uniform | normal | choice | int
    params: dict      # the distribution's keys as checked (vectors as tuples)
    width: int        # 0 for a scalar, else the number of components of a vector value

    def draw(self, rng):
        p = self.params
        if self.kind == "choice":
            i = int(rng.choice(len(p["values"]), p=p.get("weights")))
            return p["values"][i]
        if self.kind == "int":
            return int(rng.integers(p["low"], p["high"], endpoint=True))
        n = max(self.width, 1)
        if self.kind == "uniform":
            lo, hi = np.asarray(p["low"], float).reshape(n), np.asarray(p["high"], float).reshape(n)
            v = lo + (hi - lo) * rng.random(n)
        else:
            mean, sd = np.asarray(p["mean"], float).reshape(n), np.asarray(p["sd"], float).reshape(n)
            lo, hi = np.asarray(p["min"], float).reshape(n), np.asarray(p["max"], float).reshape(n)
            v = np.empty(n)
            for j in range(n):
                if sd[j] == 0:
                    v[j] = mean[j]
                    continue
                # rejection: the bounds hold at least NORMAL_MIN_MASS (checked), so this ends
                for _ in range(100_000):
                    x = mean[j] + sd[j] * rng.standard_normal()
                    if lo[j] <= x <= hi[j]:
                        v[j] = x
                        break
                else:
                    raise AssertionError("truncated normal: no draw within its bounds")
        if "decimals" in p:
            v = np.round(v, p["decimals"])
        v = [float(x) for x in v]
        return v if self.width else v[0]


@dataclasses.dataclass(frozen=True)
class Criterion:
    name: str
    text: str         # as written in the file
    left: tuple       # ("key", "a.b") or ("value", 3.0)
    op: str | None    # None: a bare boolean key
    right: tuple | None


@dataclasses.dataclass(frozen=True)
class Campaign:
    path: str                 # the file as given
    name: str
    scenarios: tuple          # paths relative to the repository root (one or more)
    samples: int
    seed: int
    duration_s: float | None
    timeout_s: float
    fixed: tuple              # ((key, value text), ...) in file order
    vary: tuple               # Dist, ... in file order
    metrics: tuple            # report keys (dotted)
    criteria: tuple           # Criterion, ...
    scatter: tuple | None     # (x, y) metrics
    histograms: tuple         # metrics drawn as histograms
    worst_by: str | None
    worst_order: str          # "max": larger is worse; "min": smaller is worse
    worst_count: int
    group_by: tuple           # drawn keys to break the pass rates down by

    def dists(self):
        """The draws of a sample: the scenario (when several) first, then the vary keys."""
        out = []
        if len(self.scenarios) > 1:
            out.append(Dist(SCENARIO, "choice", {"values": self.scenarios}, 0))
        return out + list(self.vary)

    def drawn_keys(self):
        return [d.key for d in self.dists()]


@dataclasses.dataclass(frozen=True)
class Sample:
    id: int
    scenario: str             # relative to the repository root
    values: dict              # drawn key -> value (float, int, str, bool or list of float)
    sets: tuple               # the --set arguments, "section.key=value", fixed ones first


# ---------------------------------------------------------------- values and draws

def set_text(v):
    """A drawn or fixed value as --set takes it: numbers in their shortest exact form, vectors
    blank-separated, booleans on/off."""
    if isinstance(v, bool):
        return "on" if v else "off"
    if isinstance(v, float):
        return repr(v)
    if isinstance(v, (list, tuple)):
        return " ".join(set_text(x) for x in v)
    return str(v)


def _name_words(name):
    """A stable number sequence from a key's name, so each key has its own stream of draws:
    adding or removing another key changes no other key's values."""
    return [int.from_bytes(hashlib.sha256(name.encode()).digest()[i:i + 4], "little") for i in (0, 4)]


def draw(campaign, sample_id):
    """Sample sample_id of the campaign: each key drawn from its own generator, seeded by the
    campaign's seed, the sample's id and the key's name, so sample i is the same whatever
    --samples is and whichever other keys the file varies."""
    values = {}
    for d in campaign.dists():
        rng = np.random.default_rng([campaign.seed, sample_id, *_name_words(d.key)])
        values[d.key] = d.draw(rng)
    scenario = values.get(SCENARIO, campaign.scenarios[0])
    sets = [f"{k}={v}" for k, v in campaign.fixed]
    sets += [f"{k}={set_text(v)}" for k, v in values.items() if k != SCENARIO]
    return Sample(sample_id, scenario, values, tuple(sets))


def flat_values(campaign, values):
    """The drawn values as table columns: vectors one column per component, key[i]."""
    out = {}
    for d in campaign.dists():
        v = values.get(d.key)
        if d.width:
            for i in range(d.width):
                out[f"{d.key}[{i}]"] = None if v is None else v[i]
        else:
            out[d.key] = v
    return out


# ---------------------------------------------------------------- report keys

class _Missing:
    def __repr__(self):
        return "<missing>"


MISSING = _Missing()


def lookup(report, key):
    """The value of a dotted report key, e.g. iso_ts_15066.criteria.transient_force.pass or
    m_c_by_distance.0.3 (a key may itself hold dots: at each level the longest key that matches
    is taken). A list's value is its length (faults: how many). None where a level is null,
    MISSING where a level has no such key."""
    v, rest = report, key
    while True:
        if v is None:
            return None
        if not isinstance(v, dict):
            return MISSING
        k = next((k for k in sorted(v, key=len, reverse=True) if rest == k or rest.startswith(k + ".")), None)
        if k is None:
            return MISSING
        v = v[k]
        if rest == k:
            return len(v) if isinstance(v, list) else v
        rest = rest[len(k) + 1:]


def key_problem(reports, key):
    """None if key names a scalar in at least one of reports (or cannot be told: a null on its
    way), else what is wrong with it and what the reports offer at that level."""
    problems = []
    for rep in reports:
        v = lookup(rep, key)
        if v is MISSING:
            problems.append(_offer(rep, key))
        elif isinstance(v, dict):
            problems.append(f"is an object; name one of its keys: {', '.join(sorted(v))}")
        else:
            return None
    return problems[0] if problems else None


def _offer(report, key):
    """'no key ...; allowed: ...' for the deepest level of key that exists."""
    v, rest, where = report, key, ""
    while isinstance(v, dict):
        k = next((k for k in sorted(v, key=len, reverse=True) if rest == k or rest.startswith(k + ".")), None)
        if k is None or not isinstance(v[k], dict):
            break
        where, v, rest = (where + "." if where else "") + k, v[k], rest[len(k) + 1:]
    scope = f"in report key {where}" if where else "at the report's top level"
    keys = sorted(v) if isinstance(v, dict) else []
    return f"no key {rest!r} {scope} (tools/report keys, docs/telemetry.md; allowed there: {', '.join(keys)})"


# ---------------------------------------------------------------- criteria

_TOKEN = re.compile(r"""\s*(?:
    (?P<op>==|!=|<=|>=|<|>)
  | (?P<num>[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?)(?![\w.])
  | (?P<str>"[^"]*"|'[^']*')
  | (?P<word>[A-Za-z_][A-Za-z0-9_.]*)
  | (?P<bad>\S+)
)""", re.X)


def _operand(kind, text):
    if kind == "num":
        return ("value", float(text))
    if kind == "str":
        return ("value", text[1:-1])
    if text in ("true", "false"):
        return ("value", text == "true")
    if text == "null":
        return ("value", None)
    return ("key", text)


def parse_criterion(path, name, text):
    """KEY (a boolean report key), or OPERAND OP OPERAND with OP one of == != < <= > >= and
    each OPERAND a report key, a number, true, false, null or a quoted string; at least one
    side a key. Nothing is evaluated as code."""
    where = f"criteria.{name}"
    if not isinstance(text, str):
        raise CampaignError(path, where, f"wants a string expression, got {type(text).__name__} {text!r}")
    tokens = [(m.lastgroup, m.group(m.lastgroup)) for m in _TOKEN.finditer(text) if m.lastgroup]
    grammar = ("a boolean report key (e.g. 'iso_ts_15066.pass') or KEY OP VALUE|KEY with OP one of "
               f"{' '.join(OPS)} (e.g. 'tank_energy_min_j >= tank_energy_floor_j', 'peak_contact_force_n == 0')")
    bad = [t for k, t in tokens if k == "bad"]
    if bad:
        raise CampaignError(path, where, f"{text!r}: cannot read {bad[0]!r}; allowed: {grammar}")
    kinds = [k for k, _ in tokens]
    if kinds == ["word"] and _operand(*tokens[0])[0] == "key":
        return Criterion(name, text, ("key", tokens[0][1]), None, None)
    if len(kinds) == 3 and kinds[1] == "op" and kinds[0] != "op" and kinds[2] != "op":
        left, right = _operand(*tokens[0]), _operand(*tokens[2])
        if "key" not in (left[0], right[0]):
            raise CampaignError(path, where, f"{text!r} compares two constants; one side must be a report key")
        if tokens[1][1] not in ("==", "!=") and any(o[0] == "value" and not _is_number(o[1]) for o in (left, right)):
            raise CampaignError(path, where, f"{text!r}: {tokens[1][1]} compares numbers; use == or != for "
                                             "true, false, null and strings")
        return Criterion(name, text, left, tokens[1][1], right)
    raise CampaignError(path, where, f"{text!r} is not an expression of this grammar; allowed: {grammar}")


def _is_number(v):
    return isinstance(v, (int, float)) and not isinstance(v, bool)


def _value(report, operand):
    return lookup(report, operand[1]) if operand[0] == "key" else operand[1]


def evaluate(c, report):
    """True (pass), False (fail) or None (not judged: a value the criterion needs is null or
    missing, or of a type the operator does not compare)."""
    a = _value(report, c.left)
    if c.op is None:
        return a if isinstance(a, bool) else None
    b = _value(report, c.right)
    if a is MISSING or b is MISSING:
        return None
    if c.op in ("==", "!="):
        if (a is None) != (b is None) and not (c.left == ("value", None) or c.right == ("value", None)):
            return None   # a null measurement is not a value to compare
        eq = a == b if not (_is_number(a) and _is_number(b)) else float(a) == float(b)
        return eq if c.op == "==" else not eq
    if not (_is_number(a) and _is_number(b)):
        return None
    a, b = float(a), float(b)
    return {"<": a < b, "<=": a <= b, ">": a > b, ">=": a >= b}[c.op]


def criterion_problem(c, reports):
    """What is wrong with a criterion judged on the preflight reports (keys that exist in none
    of them, a bare key that is not a boolean), or None."""
    for side in (c.left, c.right):
        if side and side[0] == "key":
            p = key_problem(reports, side[1])
            if p:
                return f"{side[1]!r}: {p}"
    if c.op is None:
        vals = [lookup(r, c.left[1]) for r in reports]
        bad = [v for v in vals if v is not None and v is not MISSING and not isinstance(v, bool)]
        if bad and not any(isinstance(v, bool) for v in vals):
            return (f"{c.left[1]!r} is {type(bad[0]).__name__} {bad[0]!r}, not a boolean; compare it, "
                    f"e.g. '{c.left[1]} >= VALUE'")
    return None


# ---------------------------------------------------------------- the file

def _table(path, doc, name, allowed):
    t = doc.get(name, {})
    if not isinstance(t, dict):
        raise CampaignError(path, name, f"must be a table ([{name}]), got {type(t).__name__}")
    if allowed is not None:
        extra = [k for k in t if k not in allowed]
        if extra:
            raise CampaignError(path, f"{name}.{extra[0]}", f"unknown key; allowed in [{name}]: {', '.join(allowed)}")
    return t


def _number(path, key, v, what="a number"):
    if not _is_number(v) or not math.isfinite(float(v)):
        raise CampaignError(path, key, f"wants {what}, got {v!r}")
    return v


def _vector_or_number(path, key, v):
    """A number, or a list of numbers: (width, tuple of float)."""
    if isinstance(v, list):
        if not v:
            raise CampaignError(path, key, "wants a number or a non-empty list of numbers, got []")
        return len(v), tuple(float(_number(path, f"{key}[{i}]", x)) for i, x in enumerate(v))
    return 0, (float(_number(path, key, v, "a number or a list of numbers")),)


def _scenario_path(path, key, s):
    if not isinstance(s, str) or not s:
        raise CampaignError(path, key, f"wants a scenario file path (e.g. 'sim/scenarios/approach.ini'), got {s!r}")
    p = (ROOT / s).resolve()
    try:
        rel = p.relative_to(ROOT)
    except ValueError:
        raise CampaignError(path, key, f"{s!r} is outside the repository; give a path relative to its root "
                                       "(e.g. 'sim/scenarios/approach.ini')") from None
    if not p.is_file():
        have = ", ".join(sorted(f"sim/scenarios/{q.name}" for q in (ROOT / "sim" / "scenarios").glob("*.ini")))
        raise CampaignError(path, key, f"no scenario file {s!r} (relative to the repository root); shipped: {have}")
    return str(rel)


def _dist(path, key, t):
    where = f"vary.{key}"
    if not SCEN_KEY.match(key):
        raise CampaignError(path, where, "a drawn key is a scenario key section.key as --set takes it "
                                         "(e.g. 'robot.payload_mass_kg', 'obstacle0.pos_m'; docs/plant.md)")
    if not isinstance(t, dict):
        raise CampaignError(path, where, f"must be a table with dist = one of {', '.join(DISTS)}")
    kind = t.get("dist")
    if kind not in DISTS:
        raise CampaignError(path, f"{where}.dist", f"{kind!r} is not a distribution; allowed: {', '.join(DISTS)}")
    extra = [k for k in t if k != "dist" and k not in DIST_KEYS[kind]]
    if extra:
        raise CampaignError(path, f"{where}.{extra[0]}", f"not a key of dist = {kind!r}; allowed: "
                                                        f"{', '.join(DIST_KEYS[kind])}")
    need = [k for k in DIST_KEYS[kind] if k not in ("decimals", "weights") and k not in t]
    if need:
        raise CampaignError(path, f"{where}.{need[0]}", f"missing: dist = {kind!r} needs "
                                                       f"{', '.join(k for k in DIST_KEYS[kind] if k not in ('decimals', 'weights'))}")
    p, width = {}, 0
    if kind == "choice":
        vals = t["values"]
        if not isinstance(vals, list) or not vals:
            raise CampaignError(path, f"{where}.values", f"wants a non-empty list of values, got {vals!r}")
        for i, v in enumerate(vals):
            if isinstance(v, (dict,)) or (isinstance(v, str) and ("\n" in v or not v)):
                raise CampaignError(path, f"{where}.values[{i}]", f"wants a string, number, boolean or list of "
                                                                  f"numbers, got {v!r}")
            if isinstance(v, list):
                _vector_or_number(path, f"{where}.values[{i}]", v)
        p["values"] = tuple(vals)
        if "weights" in t:
            w = t["weights"]
            if (not isinstance(w, list) or len(w) != len(vals) or
                    not all(_is_number(x) and x >= 0 and math.isfinite(x) for x in w) or sum(w) <= 0):
                raise CampaignError(path, f"{where}.weights", f"wants {len(vals)} non-negative numbers (one per "
                                                              f"value) with a positive sum, got {w!r}")
            p["weights"] = tuple(float(x) / sum(w) for x in w)
    elif kind == "int":
        lo, hi = t["low"], t["high"]
        for k, v in (("low", lo), ("high", hi)):
            if not isinstance(v, int) or isinstance(v, bool):
                raise CampaignError(path, f"{where}.{k}", f"wants an integer, got {v!r}")
        if lo > hi:
            raise CampaignError(path, where, f"low ({lo}) must not exceed high ({hi}); int draws low..high inclusive")
        p = {"low": lo, "high": hi}
    else:
        names = ("low", "high") if kind == "uniform" else ("mean", "sd", "min", "max")
        vecs = {k: _vector_or_number(path, f"{where}.{k}", t[k]) for k in names}
        widths = {w for w, _ in vecs.values()}
        if len(widths) > 1:
            raise CampaignError(path, where, f"{', '.join(names)} must all be numbers or all lists of one length, "
                                             f"got lengths {', '.join(f'{k} {w or 1}' for k, (w, _) in vecs.items())}")
        width = widths.pop()
        for k, (_, v) in vecs.items():
            p[k] = v if width else v[0]
        cols = list(zip(*(v for _, v in vecs.values())))
        for i, c in enumerate(cols):
            at = f"[{i}]" if width else ""
            c = dict(zip(names, c))
            if kind == "uniform" and c["low"] > c["high"]:
                raise CampaignError(path, where, f"low{at} ({c['low']:g}) must not exceed high{at} ({c['high']:g})")
            if kind == "normal":
                if c["sd"] < 0:
                    raise CampaignError(path, f"{where}.sd", f"sd{at} must be >= 0, got {c['sd']:g}")
                if c["min"] > c["max"]:
                    raise CampaignError(path, where, f"min{at} ({c['min']:g}) must not exceed max{at} ({c['max']:g})")
                if c["sd"] == 0:
                    if not c["min"] <= c["mean"] <= c["max"]:
                        raise CampaignError(path, where, f"with sd{at} = 0 the mean{at} must lie within min..max")
                    continue
                cdf = [0.5 * (1 + math.erf((x - c["mean"]) / (c["sd"] * math.sqrt(2)))) for x in (c["min"], c["max"])]
                if cdf[1] - cdf[0] < NORMAL_MIN_MASS:
                    raise CampaignError(path, where, f"min{at}..max{at} ({c['min']:g}..{c['max']:g}) holds "
                                                     f"{cdf[1] - cdf[0]:.2g} of normal({c['mean']:g}, {c['sd']:g}); "
                                                     f"allowed: bounds holding at least {NORMAL_MIN_MASS:g} of it")
        if "decimals" in t:
            d = t["decimals"]
            if not isinstance(d, int) or isinstance(d, bool) or not 0 <= d <= 15:
                raise CampaignError(path, f"{where}.decimals", f"wants an integer 0..15, got {d!r}")
            p["decimals"] = d
    return Dist(key, kind, p, width)


def _keys(path, where, v, what="a list of report keys (dotted, e.g. 'iso_ts_15066.measured.peak_force_n')"):
    if not isinstance(v, list) or not all(isinstance(x, str) and x for x in v):
        raise CampaignError(path, where, f"wants {what}, got {v!r}")
    return tuple(v)


def load(path):
    """The checked Campaign of a campaign file; CampaignError for anything wrong in it."""
    path = str(path)
    try:
        with open(path, "rb") as f:
            doc = tomllib.load(f)
    except FileNotFoundError:
        raise CampaignError(path, None, "no such campaign file") from None
    except OSError as e:
        raise CampaignError(path, None, f"cannot read: {e.strerror}") from None
    except tomllib.TOMLDecodeError as e:
        raise CampaignError(path, None, f"not valid TOML: {e}") from None
    extra = [k for k in doc if k not in TABLES]
    if extra:
        raise CampaignError(path, extra[0], f"unknown table or key; allowed at the top: {', '.join(f'[{t}]' for t in TABLES)}")
    c = _table(path, doc, "campaign", CAMPAIGN_KEYS)
    stem = re.sub(r"\.toml$", "", path.rsplit("/", 1)[-1])
    name = c.get("name", stem)
    if not isinstance(name, str) or not re.match(r"^[A-Za-z0-9][A-Za-z0-9_.-]*$", name):
        raise CampaignError(path, "campaign.name", f"wants a name of letters, digits, _ . - (it names the output "
                                                   f"folder), got {name!r}")
    if "scenario" not in c:
        raise CampaignError(path, "campaign.scenario", "missing: the base scenario, a path relative to the "
                                                       "repository root or a list of them (one drawn per sample)")
    scen = c["scenario"]
    if isinstance(scen, list):
        if not scen:
            raise CampaignError(path, "campaign.scenario", "an empty list; give one scenario path or several")
        scenarios = tuple(_scenario_path(path, f"campaign.scenario[{i}]", s) for i, s in enumerate(scen))
    else:
        scenarios = (_scenario_path(path, "campaign.scenario", scen),)
    samples = c.get("samples")
    if not isinstance(samples, int) or isinstance(samples, bool) or not 1 <= samples <= MAX_SAMPLES:
        raise CampaignError(path, "campaign.samples", f"wants an integer 1..{MAX_SAMPLES}, got {samples!r}")
    seed = c.get("seed")
    if not isinstance(seed, int) or isinstance(seed, bool) or not 0 <= seed < 2 ** 63:
        raise CampaignError(path, "campaign.seed", f"wants an integer 0..2^63-1, got {seed!r}")
    duration = c.get("duration_s")
    if duration is not None and not (_is_number(duration) and 0 < duration <= 86400):
        raise CampaignError(path, "campaign.duration_s", f"wants plant seconds in (0, 86400] (robot-host --duration), "
                                                         f"got {duration!r}")
    timeout = c.get("timeout_s", 120)
    if not (_is_number(timeout) and 0 < timeout <= 86400):
        raise CampaignError(path, "campaign.timeout_s", f"wants wall seconds in (0, 86400], got {timeout!r}")

    fixed = []
    for k, v in _table(path, doc, "set", None).items():
        if not SCEN_KEY.match(k):
            raise CampaignError(path, f"set.{k}", "a scenario key section.key as --set takes it "
                                                  "(e.g. 'controller.collision_avoidance'; docs/plant.md)")
        if isinstance(v, dict) or (isinstance(v, list) and not all(_is_number(x) for x in v)):
            raise CampaignError(path, f"set.{k}", f"wants a string, number, boolean or list of numbers, got {v!r}")
        fixed.append((k, set_text(v)))
    vary = tuple(_dist(path, k, t) for k, t in _table(path, doc, "vary", None).items())
    both = sorted({k for k, _ in fixed} & {d.key for d in vary})
    if both:
        raise CampaignError(path, f"set.{both[0]}", "is both fixed ([set]) and drawn ([vary]); keep one")

    r = _table(path, doc, "report", REPORT_KEYS)
    metrics = _keys(path, "report.metrics", r.get("metrics", []))
    if not metrics:
        raise CampaignError(path, "report.metrics", "missing or empty: the tools/report keys to collect "
                                                    "(e.g. ['peak_contact_force_n', 'tank_energy_min_j'])")
    if len(set(metrics)) != len(metrics):
        raise CampaignError(path, "report.metrics", "names a key twice")
    scatter = r.get("scatter")
    if scatter is not None:
        scatter = _keys(path, "report.scatter", scatter, "two metrics [X, Y]")
        if len(scatter) != 2:
            raise CampaignError(path, "report.scatter", f"wants two metrics [X, Y], got {len(scatter)}")
    hist = _keys(path, "report.histograms", r.get("histograms", list(metrics)), "a list of metrics")
    worst_by = r.get("worst_by")
    if worst_by is not None and not isinstance(worst_by, str):
        raise CampaignError(path, "report.worst_by", f"wants one metric, got {worst_by!r}")
    for where, ks in (("report.scatter", scatter or ()), ("report.histograms", hist),
                      ("report.worst_by", (worst_by,) if worst_by else ())):
        bad = [k for k in ks if k not in metrics]
        if bad:
            raise CampaignError(path, where, f"{bad[0]!r} is not one of report.metrics ({', '.join(metrics)})")
    worst_order = r.get("worst_order", "max")
    if worst_order not in ("max", "min"):
        raise CampaignError(path, "report.worst_order", f"{worst_order!r}: allowed: 'max' (larger is worse), "
                                                        "'min' (smaller is worse)")
    worst_count = r.get("worst_count", 10)
    if not isinstance(worst_count, int) or isinstance(worst_count, bool) or not 0 <= worst_count <= 1000:
        raise CampaignError(path, "report.worst_count", f"wants an integer 0..1000, got {worst_count!r}")
    drawn = ([SCENARIO] if len(scenarios) > 1 else []) + [d.key for d in vary]
    group_by = _keys(path, "report.group_by", r.get("group_by", []), "a list of drawn keys")
    for k in group_by:
        d = next((d for d in vary if d.key == k), None)
        if k not in drawn:
            raise CampaignError(path, "report.group_by", f"{k!r} is not drawn; allowed: {', '.join(drawn) or 'none'}")
        if d is not None and d.kind not in ("choice", "int"):
            raise CampaignError(path, "report.group_by", f"{k!r} is drawn from a {d.kind} distribution; group by "
                                                         "choice or int keys (or the scenario)")

    crit = _table(path, doc, "criteria", None)
    criteria = tuple(parse_criterion(path, n, t) for n, t in crit.items())
    for n in crit:
        if not re.match(r"^[A-Za-z0-9_.-]+$", n):
            raise CampaignError(path, f"criteria.{n}", "a criterion's name is letters, digits, _ . -")
    return Campaign(path=path, name=name, scenarios=scenarios, samples=samples, seed=seed,
                    duration_s=float(duration) if duration is not None else None, timeout_s=float(timeout),
                    fixed=tuple(fixed), vary=vary, metrics=metrics, criteria=criteria, scatter=scatter,
                    histograms=hist, worst_by=worst_by, worst_order=worst_order, worst_count=worst_count,
                    group_by=group_by)


def preflight_samples(campaign):
    """Samples that try every value robot-host must accept before the campaign starts: sample
    0 once per base scenario, then sample 0 with each drawn key at each of its choice values and
    at both ends of its range. Returns [(what, Sample)]; what names the key and value tried."""
    s0 = draw(campaign, 0)
    out = [(f"campaign.scenario {s}", _with(campaign, s0, SCENARIO, s)) for s in campaign.scenarios]
    for d in campaign.vary:
        p = d.params
        if d.kind == "choice":
            tries = list(p["values"])
        elif d.kind == "int":
            tries = [p["low"], p["high"]]
        elif d.kind == "uniform":
            tries = [p["low"], p["high"]]
        else:
            tries = [p["min"], p["max"]]
        for v in tries:
            v = list(v) if isinstance(v, tuple) else v
            out.append((f"vary.{d.key} = {set_text(v)}", _with(campaign, s0, d.key, v)))
    return out


def _with(campaign, s, key, value):
    values = dict(s.values)
    scenario = s.scenario
    if key == SCENARIO:
        scenario = value
        if SCENARIO in values:
            values[SCENARIO] = value
    else:
        values[key] = value
    sets = [f"{k}={v}" for k, v in campaign.fixed]
    sets += [f"{k}={set_text(v)}" for k, v in values.items() if k != SCENARIO]
    return Sample(s.id, scenario, values, tuple(sets))
