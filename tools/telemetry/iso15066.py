"""Judging a run's contact against the biomechanical limits of ISO/TS 15066:2016, Annex A.

Values per body region from proto/body_regions.json (the one table, shared with the plant and
the controller through build/gen/body_regions.h), as commonly published from Table A.2
(maximum permissible quasi-static contact force; transient contact may reach twice that,
Annex A.3.2) and Table A.3 (effective mass m_H and effective spring constant k of the body
region). The TS models the body region as
a linear spring, so a contact force F has transferred the energy E = F^2 / (2 k) (Annex A.3.2).

What is judged (docs/telemetry.md, key iso_ts_15066):
  transient_force     the run's peak contact force against 2 x the quasi-static limit
  quasi_static_force  the largest force that persists beyond the transient window of a contact
                      episode (the body part could not recoil: clamping) against the limit
  transferred_energy  F_peak^2 / (2 k) against F_transient^2 / (2 k)
Pressure limits (Table A.2, N/cm^2) need the contact area, which the telemetry does not carry:
they are not judged, and the result says so.
"""
import numpy as np

import bodyregions  # proto/bodyregions.py: proto/body_regions.json, the one table (plant, controller, report)

_TABLE = bodyregions.load()
SOURCE = _TABLE.source

# name -> (description, quasi-static force N, effective mass kg, spring constant N/mm)
BODY_REGIONS = {r.name: (r.description, r.quasi_static_force_n, r.effective_mass_kg,
                         r.spring_constant_n_per_mm) for r in _TABLE.regions}
DEFAULT_REGION = "hand"
TRANSIENT_FACTOR = _TABLE.transient_factor
# The TS defines transient contact qualitatively (the body part can recoil). A force that lasts
# longer than this within one contact episode is treated as quasi-static (our choice, settable).
TRANSIENT_WINDOW_S = 0.5
# Each contact episode is also judged on its own; a run with more lists only the first ones.
MAX_CONTACTS_LISTED = 100
# Plant contact force above which the robot is in contact (below: solver noise).
CONTACT_THRESHOLD_N = 0.5


def energy_j(force_n, k_n_per_mm):
    """Energy stored in the body region's spring at force_n: E = F^2 / (2 k)."""
    return force_n * force_n / (2.0 * k_n_per_mm * 1e3)


def contact_episodes(t_s, force_n, threshold_n=CONTACT_THRESHOLD_N):
    """(start, end) index pairs (end exclusive) of the runs of samples with force above threshold."""
    on = np.asarray(force_n) > threshold_n
    edges = np.flatnonzero(np.diff(np.concatenate(([0], on.astype(np.int8), [0]))))
    return list(zip(edges[0::2], edges[1::2]))


def judge(t_s, force_n, region=DEFAULT_REGION, transient_window_s=TRANSIENT_WINDOW_S,
          threshold_n=CONTACT_THRESHOLD_N):
    """The iso_ts_15066 report object for contact force samples force_n (N) at times t_s (s)."""
    if region not in BODY_REGIONS:
        raise ValueError(f"unknown body region {region!r} (known: {', '.join(BODY_REGIONS)})")
    name, f_qs, m_h, k = BODY_REGIONS[region]
    f_tr = TRANSIENT_FACTOR * f_qs
    t_s = np.asarray(t_s, dtype=float)
    force_n = np.asarray(force_n, dtype=float)
    episodes = contact_episodes(t_s, force_n, threshold_n)
    peak_i = int(np.argmax(force_n)) if force_n.size else None
    peak = float(force_n[peak_i]) if peak_i is not None and force_n[peak_i] > threshold_n else 0.0
    e_lim = energy_j(f_tr, k)
    sustained = 0.0
    longest = 0.0
    contacts = []
    for a, b in episodes:
        duration = float(t_s[b - 1] - t_s[a])
        longest = max(longest, duration)
        late = t_s[a:b] - t_s[a] > transient_window_s
        ep_sustained = float(force_n[a:b][late].max()) if late.any() else 0.0
        sustained = max(sustained, ep_sustained)
        ep_peak = float(force_n[a:b].max())
        if len(contacts) < MAX_CONTACTS_LISTED:
            contacts.append({
                "t_s": float(t_s[a]), "duration_s": duration, "peak_force_n": ep_peak,
                "sustained_force_n": ep_sustained, "transferred_energy_j": energy_j(ep_peak, k),
                "pass": ep_peak <= f_tr and ep_sustained <= f_qs and energy_j(ep_peak, k) <= e_lim,
            })
    e_meas = energy_j(peak, k)
    criteria = {
        "transient_force": {"limit_n": f_tr, "value_n": peak, "pass": peak <= f_tr},
        "quasi_static_force": {"limit_n": f_qs, "value_n": sustained, "pass": sustained <= f_qs},
        "transferred_energy": {"limit_j": e_lim, "value_j": e_meas, "pass": e_meas <= e_lim},
    }
    return {
        "body_region": region,
        "body_region_description": name,
        "source": SOURCE,
        "limits": {
            "quasi_static_force_n": f_qs,
            "transient_force_n": f_tr,
            "effective_mass_kg": m_h,
            "spring_constant_n_per_mm": k,
            "transferred_energy_j": e_lim,
        },
        "measured": {
            "peak_force_n": peak,
            "peak_t_s": float(t_s[peak_i]) if peak > 0.0 else None,
            "sustained_force_n": sustained,
            "transferred_energy_j": e_meas,
            "contact_episodes": len(episodes),
            "longest_contact_s": longest,
        },
        "contacts": contacts,
        "transient_window_s": transient_window_s,
        "contact_threshold_n": threshold_n,
        "criteria": criteria,
        "pass": all(c["pass"] for c in criteria.values()),
        "not_judged": ["pressure (needs the contact area, which the telemetry does not carry)"],
    }
