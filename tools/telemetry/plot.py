"""tools/plot: the paper's figures from robot-host telemetry logs, as PNG files.

usage: tools/plot LOG [LOG ...] --out DIR [--dpi N]

Writes to DIR (created if needed), from whichever logs carry the data:
  fig7_manipulability.png   Fig. 7: m_c (top) and the effective mass m_u (bottom) against obstacle
                            distance, (a) safe configuration off, (b) on raising m_c, (c) on
                            lowering m_u, from manip_t (grouped by safecfg_on and
                            safecfg_objective; one series per log)
  fig8_<log>.png            Fig. 8 for each log: (a) distance to the obstacle and e over time
                            (and, with impedance.schedule = ttc, the smallest predicted time to
                            contact), (b) joint stiffness and energy tank level over time
  free_motion_accuracy.png  e over time for every log, labelled by run_t's impedance_mode, and the
                            RMS of e in free motion (all links > 0.3 m from obstacles) per log
Prints the path of each file written. A bad or truncated log is an error naming the file and the
byte offset (exit 1); so is a set of logs from which no figure can be drawn.
"""
import argparse
import os
import pathlib
import sys

import matplotlib

matplotlib.use("Agg")  # headless: files only
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from . import series  # noqa: E402
from .logread import LogError, read_log  # noqa: E402

# What the figures use: the other channels are checked but not decoded (faster on long runs).
PLOT_CHANNELS = ("CUFF_ROBOT_STATE", "CUFF_PROXIMITY", "CUFF_IMPEDANCE", "CUFF_MANIP", "CUFF_RUN")
NO_OBSTACLE_M = 100.0
TTC_CLIP_S, TTC_COLOR = 2.0, "magenta"  # fig8 (a) with the time-to-contact schedule  # link_distance_m / distance_m of 1e3 means "none": leave such samples out


def _label(log):
    runs = log.of("CUFF_RUN")
    imp = log.of("CUFF_IMPEDANCE")
    mode = runs[0].impedance_mode if runs else (imp[0].mode if imp else "?")
    return f"{mode} ({pathlib.Path(log.path).stem})"


FIG7_GROUPS = (("off", "(a) safe configuration off"),
               ("manipulability", "(b) on: raise $m_c$ (the paper)"),
               ("effective_mass", "(c) on: lower $m_u$ (future work)"))


def fig7(logs, path, dpi):
    """m_c (top) and the effective mass m_u (bottom) against the obstacle distance, one column per
    setting: off, on with either objective (manip_t.safecfg_on, safecfg_objective)."""
    groups = {g: [] for g, _ in FIG7_GROUPS}
    for log in logs:
        manip = log.of("CUFF_MANIP")
        if not manip:
            continue
        on = series.field(manip, "safecfg_on", bool)
        objective = np.array([m.safecfg_objective for m in manip])
        d = series.field(manip, "distance_m")
        m_c = series.field(manip, "m_c")
        m_u = series.field(manip, "effective_mass_kg")
        keep = (series.field(manip, "link", int) > 0) & (d < NO_OBSTACLE_M)
        for g, _ in FIG7_GROUPS:
            sel = keep & ((~on) if g == "off" else (on & (objective == g)))
            if sel.any():
                groups[g].append((_label(log), d[sel], m_c[sel], m_u[sel]))
    if not any(groups.values()):
        return False
    fig, axes = plt.subplots(2, len(FIG7_GROUPS), figsize=(14, 7), sharex=True, sharey="row",
                             constrained_layout=True)
    for col, (g, title) in enumerate(FIG7_GROUPS):
        for label, d, m_c, m_u in groups[g]:
            axes[0, col].plot(d, m_c, ".", ms=2, label=label)
            fin = np.isfinite(m_u)
            axes[1, col].plot(d[fin], m_u[fin], ".", ms=2, label=label)
        for row in (0, 1):
            ax = axes[row, col]
            if groups[g]:
                ax.legend(fontsize=7, markerscale=4)
            else:
                ax.text(0.5, 0.5, "no log with this setting", ha="center", va="center", transform=ax.transAxes)
            ax.grid(True, alpha=0.3)
        axes[0, col].set_title(title)
        axes[1, col].set_xlabel("obstacle distance |s| (m)")
    axes[0, 0].set_ylabel("directional manipulability $m_c$")
    axes[1, 0].set_ylabel("effective mass $m_u$ (kg)")
    fig.suptitle("Fig. 7: manipulability and effective mass at the anticipated contact point")
    fig.savefig(path, dpi=dpi)
    plt.close(fig)
    return True


def fig8(log, path, dpi):
    states, prox, imp = log.of("CUFF_ROBOT_STATE"), log.of("CUFF_PROXIMITY"), log.of("CUFF_IMPEDANCE")
    if not (states or prox or imp):
        return False
    t0 = series.start_utime(log)
    fig, (ax_a, ax_b) = plt.subplots(2, 1, figsize=(9, 6.5), sharex=True, constrained_layout=True)
    lines = []
    if prox:
        d = series.field(prox, "min_distance_m")
        d = np.where(d < NO_OBSTACLE_M, d, np.nan)
        lines += ax_a.plot(series.t_s(prox, t0), d, color="tab:blue", label="distance |s| (m)")
    ax_a.set_ylabel("distance to obstacle |s| (m)", color="tab:blue")
    ax_e = ax_a.twinx()
    if states:
        lines += ax_e.plot(series.t_s(states, t0), series.field(states, "e_sum_rad"), color="tab:red",
                           label=r"$e=\sum_i|\tilde q_i|$ (rad)")
    ax_e.set_ylabel(r"$e = \sum_i |\tilde q_i|$ (rad)", color="tab:red")
    ttc = imp and imp[0].schedule == "ttc"
    if ttc:  # the time-to-contact schedule: the smallest predicted time to contact, clipped at 2 s
        tau = series.field(imp, "ttc_s")
        tau = np.where(np.isfinite(tau), tau, np.inf).min(axis=1)
        ax_c = ax_a.twinx()
        ax_c.spines["right"].set_position(("axes", 1.12))
        lines += ax_c.plot(series.t_s(imp, t0), np.minimum(tau, TTC_CLIP_S), color=TTC_COLOR, lw=1, ls="--",
                           label=f"time to contact (s, clipped at {TTC_CLIP_S:g})")
        ax_c.set_ylabel("predicted time to contact (s)", color=TTC_COLOR)
    ax_a.set_title("(a) distance to obstacle and summed joint position error"
                   + (", predicted time to contact" if ttc else ""))
    if lines:
        ax_a.legend(lines, [ln.get_label() for ln in lines], fontsize=8, loc="upper right")
    ax_a.grid(True, alpha=0.3)
    if imp:
        t = series.t_s(imp, t0)
        k = series.field(imp, "k_nm_rad")
        for j in range(k.shape[1]):
            ax_b.plot(t, k[:, j], lw=1, label=f"$k_{j + 1}$")
        ax_b.legend(fontsize=7, ncol=7, loc="upper left")
        ax_t = ax_b.twinx()
        ax_t.plot(t, series.field(imp, "tank_energy_j"), color="black", lw=1.5, label="tank T")
        ax_t.plot(t, series.field(imp, "tank_floor_j"), color="black", lw=1, ls="--", label=r"floor $\epsilon$")
        ax_t.set_ylabel("energy tank level (J)")
        ax_t.legend(fontsize=8, loc="upper right")
    ax_b.set_ylabel("joint stiffness k (Nm/rad)")
    ax_b.set_xlabel("time (s)")
    guard = f" (stability {imp[0].stability}, schedule {imp[0].schedule})" if imp else ""
    ax_b.set_title("(b) joint stiffness and energy tank level" + guard)
    ax_b.grid(True, alpha=0.3)
    fig.suptitle(f"Fig. 8: {_label(log)}")
    fig.savefig(path, dpi=dpi)
    plt.close(fig)
    return True


def accuracy(logs, path, dpi):
    runs = [(log, log.of("CUFF_ROBOT_STATE")) for log in logs if log.of("CUFF_ROBOT_STATE")]
    if not runs:
        return False
    fig, (ax, ax_bar) = plt.subplots(1, 2, figsize=(11, 4), gridspec_kw={"width_ratios": [3, 1]},
                                     constrained_layout=True)
    names, rms = [], []
    for log, states in runs:
        t0 = series.start_utime(log)
        e = series.field(states, "e_sum_rad")
        ax.plot(series.t_s(states, t0), e, lw=1, label=_label(log))
        free = series.free_mask(states, log.of("CUFF_PROXIMITY"))
        names.append(_label(log))
        rms.append(float(np.sqrt(np.mean(e[free] ** 2))) if free.any() else np.nan)
    ax.set_xlabel("time (s)")
    ax.set_ylabel(r"$e = \sum_i |\tilde q_i|$ (rad)")
    ax.set_title("summed joint position error")
    ax.legend(fontsize=8)
    ax.grid(True, alpha=0.3)
    ax_bar.bar(range(len(rms)), rms, color=[f"C{i}" for i in range(len(rms))])
    ax_bar.set_xticks(range(len(rms)), names, rotation=30, ha="right", fontsize=7)
    ax_bar.set_ylabel("RMS of e in free motion (rad)")
    ax_bar.set_title("free motion (> 0.3 m)")
    fig.suptitle("Free-motion accuracy per impedance mode")
    fig.savefig(path, dpi=dpi)
    plt.close(fig)
    return True


def main(argv=None):
    ap = argparse.ArgumentParser(prog="tools/plot", description=__doc__.split("\n\n")[0],
                                 epilog="\n\n".join(__doc__.split("\n\n")[2:]),
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("logs", nargs="+", metavar="LOG", help="LCM log written by robot-host")
    ap.add_argument("--out", required=True, metavar="DIR", help="directory for the PNG files")
    ap.add_argument("--dpi", type=int, default=120, help="resolution (default: %(default)s)")
    args = ap.parse_args(argv)
    if not 20 <= args.dpi <= 600:
        ap.error(f"--dpi must be between 20 and 600, got {args.dpi}")
    try:
        logs = [read_log(p, PLOT_CHANNELS) for p in args.logs]
    except LogError as exc:
        print(f"tools/plot: error: {exc}", file=sys.stderr)
        return 1
    out = pathlib.Path(args.out)
    try:
        out.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        print(f"tools/plot: error: cannot create output directory {out}: {exc}", file=sys.stderr)
        return 1
    written = []
    if fig7(logs, out / "fig7_manipulability.png", args.dpi):
        written.append(out / "fig7_manipulability.png")
    stems = set()
    for i, log in enumerate(logs):
        stem = pathlib.Path(log.path).stem
        name = f"fig8_{stem}.png" if stem not in stems else f"fig8_{stem}_{i}.png"
        stems.add(stem)
        if fig8(log, out / name, args.dpi):
            written.append(out / name)
    if accuracy(logs, out / "free_motion_accuracy.png", args.dpi):
        written.append(out / "free_motion_accuracy.png")
    if not written:
        print(f"tools/plot: error: no figure can be drawn from {', '.join(args.logs)} "
              f"(no manip_t, robot_state_t, proximity_t or impedance_t messages)", file=sys.stderr)
        return 1
    for p in written:
        print(os.fspath(p))
    return 0


if __name__ == "__main__":
    sys.exit(main())
