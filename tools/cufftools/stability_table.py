"""make demo's stiffness-guard comparison (issue 15 item 1): the paper's energy tank against
Kronander & Billard's rate bound (`impedance.stability = tank | kronander`), in SIL lockstep on
the scenarios where the stiffness falls and comes back: approach (the paper's experiment) and
moving_obstacle.

Columns (tools/report): the time for every joint's stiffness to recover to 95 % of K_max after
the obstacle leaves (stiffness_recovery_s.first_s), the accuracy while it recovers
(e_sum_rms_recovery_rad) and in free motion, the energy the stiffness increases put into the
springs (stiffness_injected_j: paid by the tank, or by nothing with kronander), the increases the
tank refused and its lowest level.
"""
from . import mdtable
from .silcmd import sil_argv

_f = mdtable.fmt


SCENARIOS = ("approach", "moving_obstacle")
STABILITY = ("tank", "kronander")


def runs():
    return [(s, g) for s in SCENARIOS for g in STABILITY]


def command(bin_dir, scen_dir, s, g, log, duration=None):
    return sil_argv(bin_dir / "robot-host", scen_dir / f"{s}.ini", log=log, duration=duration,
                    sets=(f"impedance.stability={g}",))


def row(s, g, rep):
    rec = rep["stiffness_recovery_s"]
    return {"scenario": s, "stability": g, "recovery_s": rec["first_s"], "unrecovered": rec["unrecovered"],
            "e_rec_rad": rep["e_sum_rms_recovery_rad"], "e_free_rad": rep["e_sum_rms_free_rad"],
            "injected_j": rep["stiffness_injected_j"], "refused": rep["refused_increases"],
            "tank_min_j": rep["tank_energy_min_j"]}




COLUMNS = (("scenario", "scenario"), ("stability", "stability"), ("recovery_s", "recovery to 95 % K_max s"),
           ("unrecovered", "unrecovered"), ("e_rec_rad", "e_rms recovering rad"), ("e_free_rad", "e_rms free rad"),
           ("injected_j", "injected by K increases J"), ("refused", "refused increases"),
           ("tank_min_j", "tank min J"))



def table(rows):
    return mdtable.table(COLUMNS, rows)
