"""make demo's body-region table (issue 13): the ISO/TS 15066 scenarios x impedance mode x power
and force limiting (PFL) on/off in SIL lockstep, each judged by tools/report for the body region
its obstacle is, and the issue's three expected outcomes checked.

Columns: peak (transient) force, sustained (quasi-static) force, transferred energy, each with
its limit and pass/fail; the PFL speed limit v_max and the commanded approach speed of the
nearest closest point (tools/report pfl_at_first_contact), and the
controller's effective mass m_u there (tools/report effective_mass_kg.at_first_contact).
"""
from .silcmd import sil_argv

BODY = ("impact_hand", "clamp_hand", "impact_hand_fast", "impact_lower_arm", "clamp_lower_arm")
PFL = ("on", "off")
FAST, FAST_MARGIN = "impact_hand_fast", 0.2   # that scenario's pfl_margin


def runs(modes):
    """(scenario, impedance mode, pfl) of the sweep, in table order."""
    return [(s, m, p) for s in BODY for m in modes for p in PFL]


def command(bin_dir, scen_dir, s, m, p, log, duration=None):
    return sil_argv(bin_dir / "robot-host", scen_dir / f"{s}.ini", log=log, duration=duration,
                    sets=(f"impedance.mode={m}", f"controller.pfl={p}"))


def _f(v, nd=3):
    if v is None:
        return "-"
    if isinstance(v, bool):
        return "pass" if v else "FAIL"
    if v == float("inf"):
        return "inf"
    return f"{v:.{nd}g}"


def row(s, m, p, rep):
    j = rep["iso_ts_15066"]
    speeds = rep["pfl_at_first_contact"]
    c, me = j["criteria"], j["measured"]
    return {"scenario": s, "impedance": m, "pfl": p, "region": j["body_region"],
            "peak_n": me["peak_force_n"], "peak_limit_n": c["transient_force"]["limit_n"],
            "peak_pass": c["transient_force"]["pass"],
            "sustained_n": me["sustained_force_n"], "sustained_limit_n": c["quasi_static_force"]["limit_n"],
            "sustained_pass": c["quasi_static_force"]["pass"],
            "energy_j": me["transferred_energy_j"], "energy_limit_j": c["transferred_energy"]["limit_j"],
            "energy_pass": c["transferred_energy"]["pass"], "pass": j["pass"],
            "v_max_m_s": speeds["v_max_m_s"], "approach_m_s": speeds["approach_speed_m_s"],
            "m_u_kg": rep["effective_mass_kg"]["at_first_contact"]}


def table(rows):
    head = ("scenario", "impedance", "PFL", "region", "peak N (limit)", "", "sustained N (limit)", "",
            "energy J (limit)", "", "ISO/TS 15066", "v_max m/s", "commanded m/s", "m_u kg")
    out = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for r in rows:
        out.append("| " + " | ".join([
            r["scenario"], r["impedance"], r["pfl"], r["region"] or "-",
            f"{_f(r['peak_n'])} ({_f(r['peak_limit_n'])})", _f(r["peak_pass"]),
            f"{_f(r['sustained_n'])} ({_f(r['sustained_limit_n'])})", _f(r["sustained_pass"]),
            f"{_f(r['energy_j'])} ({_f(r['energy_limit_j'])})", _f(r["energy_pass"]), _f(r["pass"]),
            _f(r["v_max_m_s"]), _f(r["approach_m_s"]), _f(r["m_u_kg"])]) + " |")
    return out


def claims(rows):
    """The issue's three expected outcomes: (name, holds, detail)."""
    by = {(r["scenario"], r["impedance"], r["pfl"]): r for r in rows}
    var_on = [r for r in rows if r["impedance"] == "variable" and r["pfl"] == "on"]
    out = []
    if var_on:
        bad = [r["scenario"] for r in var_on if not r["pass"]]
        out.append(("variable impedance with PFL on passes every ISO/TS 15066 criterion in every body-region case",
                    not bad and len(var_on) == len(BODY), "failed: " + ", ".join(bad) if bad else
                    f"{len(var_on)} of {len(BODY)} pass"))
    ch = by.get(("clamp_hand", "constant_high", "on"))
    if ch:
        out.append(("constant_high fails clamp_hand (sustained force above 140 N)",
                    not ch["sustained_pass"] and ch["sustained_n"] > ch["sustained_limit_n"],
                    f"sustained {_f(ch['sustained_n'])} N"))
    fast = [(by.get((FAST, m, "on")), by.get((FAST, m, "off"))) for m in ("variable", "constant_high", "constant_low")]
    fast = [(a, b) for a, b in fast if a and b]
    if fast:
        lim = FAST_MARGIN * fast[0][0]["peak_limit_n"]
        holds = all(a["peak_n"] <= lim < b["peak_n"] for a, b in fast)
        out.append((f"{FAST}: PFL on keeps the peak within pfl_margin x the transient limit ({_f(lim)} N), PFL off does not",
                    holds, "; ".join(f"{a['impedance']}: on {_f(a['peak_n'])} N, off {_f(b['peak_n'])} N" for a, b in fast)))
    return out
