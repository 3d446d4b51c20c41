"""make demo's safe-configuration comparison (issue 14): Fig. 7 as the paper means it and its
effective-mass successor, in SIL lockstep.

Three scenarios x three settings: safe configuration off, on raising the directional
manipulability m_c (the paper's (12), `safecfg_objective = manipulability`), on lowering the
effective mass m_u at the anticipated contact (`effective_mass`, the paper's future work).
  swing_safecfg  the arm swings its forearm to 0.06 m from a person's upper arm (no contact):
                 m_c and m_u near the obstacle (tools/report m_c_near_mean,
                 effective_mass_kg.near_mean: while closer than 0.1 m), m_c at |s| = 0.3, 0.2,
                 0.1 m (m_c_by_distance), the free-motion accuracy e_rms and the task error
  swing_effmass  the same kind of swing at a pose searched for room to LOWER m_u (no contact):
                 m_u near the obstacle and the free-motion accuracy
  impact_hand    the tool hits a hand (contact): m_u at the first contact and the peak force
The expected outcomes of the issue are checked in claims().
"""
from . import mdtable
from .silcmd import sil_argv

_f = mdtable.fmt


FIG7, EFFMASS, IMPACT = "swing_safecfg", "swing_effmass", "impact_hand"
SCENARIOS = (FIG7, EFFMASS, IMPACT)
SETTINGS = {
    "off": ("controller.safecfg=off",),
    "manipulability": ("controller.safecfg=on", "controller.safecfg_objective=manipulability"),
    "effective_mass": ("controller.safecfg=on", "controller.safecfg_objective=effective_mass"),
}
M_C_GAIN_MIN = 1.15      # issue 14 item 3: m_c near the obstacle at least 15 % higher
E_RMS_COST_MAX = 1.20    # ... with e_rms in free motion at most 20 % worse
M_U_DROP_MIN = 0.10      # item 4: the effective-mass objective lowers m_u by at least 10 %


def runs():
    """(scenario, setting) of the comparison, in table order."""
    return [(s, v) for s in SCENARIOS for v in SETTINGS]


def command(bin_dir, scen_dir, s, v, log, duration=None):
    return sil_argv(bin_dir / "robot-host", scen_dir / f"{s}.ini", log=log, duration=duration, sets=SETTINGS[v])


def row(s, v, rep):
    mu = rep["effective_mass_kg"]
    return {"scenario": s, "safecfg": v, "m_c_near": rep["m_c_near_mean"],
            **{f"m_c_{k}": x for k, x in rep["m_c_by_distance"].items()},
            "m_u_near_kg": mu["near_mean"], "m_u_contact_kg": mu["at_first_contact"],
            "e_rms_free_rad": rep["e_sum_rms_free_rad"], "task_err_rms_mm": _mm(rep["task_error"]["rms_m"]),
            "task_err_free_mm": _mm(rep["task_error"]["rms_free_m"]), "peak_n": rep["peak_contact_force_n"]}


def _mm(v):
    return None if v is None else 1e3 * v




COLUMNS = (("scenario", "scenario"), ("safecfg", "safe configuration"), ("m_c_near", "m_c (< 0.1 m)"),
           ("m_c_0.3", "m_c @0.3 m"), ("m_c_0.2", "m_c @0.2 m"), ("m_c_0.1", "m_c @0.1 m"),
           ("m_u_near_kg", "m_u (< 0.1 m) kg"), ("m_u_contact_kg", "m_u at contact kg"),
           ("e_rms_free_rad", "e_rms free rad"), ("task_err_rms_mm", "task error rms mm"),
           ("task_err_free_mm", "task error free mm"), ("peak_n", "peak force N"))



def table(rows):
    return mdtable.table(COLUMNS, rows)


def _ratio(a, b):
    return None if a is None or b is None or b == 0 else a / b


def _e_rms_claim(scen, on, off, no_contact=False):
    """The claim that a setting's free-motion accuracy e_rms is at most E_RMS_COST_MAX x off's
    (and, with no_contact, that it touched nothing)."""
    c = _ratio(on["e_rms_free_rad"], off["e_rms_free_rad"])
    detail = (f"{_f(on['e_rms_free_rad'])} vs {_f(off['e_rms_free_rad'])} rad ({'-' if c is None else f'{c:.2f}x'}); "
              f"task error rms {_f(on['task_err_rms_mm'])} vs {_f(off['task_err_rms_mm'])} mm")
    return (f"{scen}: ... and e_rms in free motion at most {E_RMS_COST_MAX - 1:.0%} worse{', no contact' if no_contact else ''}",
            c is not None and c <= E_RMS_COST_MAX and (not no_contact or on["peak_n"] == 0.0),
            detail + (f"; peak force {_f(on['peak_n'])} N" if no_contact else ""))


def claims(rows):
    """The issue's expected outcomes: (name, holds, detail)."""
    by = {(r["scenario"], r["safecfg"]): r for r in rows}
    out = []
    off, man, eff = (by.get((FIG7, v)) for v in SETTINGS)
    if off and man:
        g = _ratio(man["m_c_near"], off["m_c_near"])
        out.append((f"{FIG7}: raising m_c, m_c near the obstacle is at least {M_C_GAIN_MIN - 1:.0%} higher than off (Fig. 7)",
                    g is not None and g >= M_C_GAIN_MIN,
                    f"{_f(man['m_c_near'])} vs {_f(off['m_c_near'])} ({'-' if g is None else f'{100 * (g - 1):+.1f} %'})"))
        out.append(_e_rms_claim(FIG7, man, off))
    for scen, key, what in ((FIG7, "m_u_near_kg", "near the obstacle"), (EFFMASS, "m_u_near_kg", "near the obstacle"),
                            (IMPACT, "m_u_contact_kg", "at the first contact")):
        o, e = by.get((scen, "off")), by.get((scen, "effective_mass"))
        if o and e:
            r = _ratio(e[key], o[key])
            out.append((f"{scen}: lowering m_u, m_u {what} is at least {M_U_DROP_MIN:.0%} lower than off",
                        r is not None and r <= 1 - M_U_DROP_MIN,
                        f"{_f(e[key])} vs {_f(o[key])} kg ({'-' if r is None else f'{100 * (r - 1):+.1f} %'})"))
            if scen == EFFMASS:
                out.append(_e_rms_claim(scen, e, o, no_contact=True))
    return out
