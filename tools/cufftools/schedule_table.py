"""make demo's stiffness-schedule comparison (issue 15 item 2): the distance map (Fig. 4) against
the time-to-contact schedule (`impedance.schedule = distance | ttc`), in SIL lockstep.

  passing_obstacle  a forearm walks past the tool at 0.5 m/s, 0.2 m away, never coming at it:
                    the time the robot spends soft (stiffness_soft_time_s: some joint below
                    500 Nm/rad) and the free-motion accuracy
  fast_obstacle     a forearm thrust at the tool at 1.6 m/s: the stiffness of the joints moving the
                    contact link at the first contact (stiffness_at_contact_nm_per_rad) and the
                    peak force
Expected (the issue): ttc's soft time at most half the distance map's on the pass, and at least as
soft at contact on the thrust.
"""
from . import mdtable
from .silcmd import sil_argv

_f = mdtable.fmt


PASSING, FAST = "passing_obstacle", "fast_obstacle"
SCHEDULES = ("distance", "ttc")


def runs():
    return [(s, g) for s in (PASSING, FAST) for g in SCHEDULES]


def command(bin_dir, scen_dir, s, g, log, duration=None):
    return sil_argv(bin_dir / "robot-host", scen_dir / f"{s}.ini", log=log, duration=duration,
                    sets=(f"impedance.schedule={g}",))


def row(s, g, rep):
    return {"scenario": s, "schedule": g, "soft_s": rep["stiffness_soft_time_s"],
            "e_free_rad": rep["e_sum_rms_free_rad"], "min_dist_m": rep["min_distance_m"],
            "k_contact": rep["stiffness_at_contact_nm_per_rad"], "peak_n": rep["peak_contact_force_n"]}




COLUMNS = (("scenario", "scenario"), ("schedule", "schedule"), ("soft_s", "soft time s"),
           ("e_free_rad", "e_rms free rad"), ("min_dist_m", "min distance m"),
           ("k_contact", "K at contact Nm/rad"), ("peak_n", "peak force N"))



def table(rows):
    return mdtable.table(COLUMNS, rows)


def claims(rows):
    by = {(r["scenario"], r["schedule"]): r for r in rows}
    out = []
    d, t = by.get((PASSING, "distance")), by.get((PASSING, "ttc"))
    if d and t and d["soft_s"] is not None and t["soft_s"] is not None:
        out.append((f"{PASSING}: ttc is soft at most half as long as the distance map",
                    t["soft_s"] <= 0.5 * d["soft_s"] and d["soft_s"] > 0,
                    f"{_f(t['soft_s'])} s vs {_f(d['soft_s'])} s; e_rms free {_f(t['e_free_rad'])} vs "
                    f"{_f(d['e_free_rad'])} rad"))
    d, t = by.get((FAST, "distance")), by.get((FAST, "ttc"))
    if d and t and d["k_contact"] is not None and t["k_contact"] is not None:
        out.append((f"{FAST}: ttc is at least as soft at contact as the distance map",
                    t["k_contact"] <= d["k_contact"],
                    f"K at contact {_f(t['k_contact'])} vs {_f(d['k_contact'])} Nm/rad; peak "
                    f"{_f(t['peak_n'])} vs {_f(d['peak_n'])} N"))
    return out
