"""tools/experiments: the paper's experiments, measured, into one directory.

usage: tools/experiments --out DIR [--hil native|canvm|skip] [--hil-runs LIST] [--duration S]

  1. HIL: the --hil-runs scenarios (default approach,approach_safecfg,impact; variable
     impedance) as real processes on SocketCAN: three cuff-node processes and robot-host in
     lockstep (tools/hil-run), natively where this kernel has vcan, else all in one tools/canvm
     boot (--hil canvm, the default where AF_CAN is missing). Logs: DIR/hil/*.lcmlog, the
     runs' output in DIR/hil/hil.log (printed when they end).
  2. SIL lockstep sweep, while the HIL runs go on: every scenario x impedance mode (variable,
     constant_high, constant_low), robot-host --sil; the comparison table is made from these.
     Logs: DIR/sil/*.lcmlog.
  3. tools/report on every log -> DIR/report.json; tools/plot -> DIR/figures/*.png;
     DIR/summary.md with the table, the paper's claims checked one by one and where the time went.
Prints the table, the time of each part and where the files are. Exit status 0 when every run and tool succeeded
(a claim that does not hold is reported in the table and summary, not as a failure), 1 otherwise.
"""
import argparse
import json
import pathlib
import re
import shutil
import socket
import subprocess
import sys
import time

from . import ROOT, pfl_table, safecfg_table, schedule_table, stability_table
from .silcmd import sil_argv

BIN = ROOT / "build" / "bin"
SCEN = ROOT / "sim" / "scenarios"
MODES = ("variable", "constant_high", "constant_low")
SWEEP = ("approach", "approach_safecfg", "free_motion", "impact", "moving_obstacle")
HIL_RUNS = ("approach", "approach_safecfg", "impact")


def has_socketcan():
    try:
        socket.socket(socket.AF_CAN, socket.SOCK_RAW, socket.CAN_RAW).close()
        return True
    except (OSError, AttributeError):
        return False


def run(cmd, **kw):
    print("+", " ".join(str(c) for c in cmd), flush=True)
    return subprocess.run([str(c) for c in cmd], cwd=ROOT, **kw)


def hil_script(out, runs, duration):
    """One shell script for all HIL runs, so the CAN VM boots once."""
    lines = ["set -e", "tools/vcan-up --check >/dev/null || { echo 'no SocketCAN' >&2; exit 1; }"]
    for i, s in enumerate(runs):
        log = out / "hil" / f"{s}.lcmlog"
        dur = f" --duration {duration}" if duration else ""
        lines.append(f"echo 'experiments: HIL run {i + 1}/{len(runs)}: {s} (3 cuff-node processes + robot-host, lockstep)'")
        lines.append(f"tools/hil-run --logdir {out / 'hil' / s} -- --scenario {SCEN / (s + '.ini')}"
                     f" --log '{log}'{dur}")
    return "\n".join(lines) + "\n"


def report(log):
    """tools/report's dictionary of one log, made in this process (a tools/report process per
    log costs a Python start-up each)."""
    from telemetry.report import build_report, read_log
    return json.loads(json.dumps(build_report(read_log(str(log))), allow_nan=False))


class TableRuns:
    """What table_runs did: results [(key, report, log)] of the runs that succeeded; ok False if
    one failed (its stderr printed)."""

    def __init__(self):
        self.results, self.ok = [], True


def table_runs(log_dir, reports, keys, command_of, stem_of, name_of):
    """One SIL run per key of a comparison table into log_dir (emptied first), each reported in
    this process into reports[name_of(key)]."""
    shutil.rmtree(log_dir, ignore_errors=True)
    log_dir.mkdir(parents=True, exist_ok=True)
    done = TableRuns()
    for k in keys:
        log = log_dir / f"{stem_of(k)}.lcmlog"
        r = run(command_of(k, log), capture_output=True, text=True)
        if r.returncode != 0:
            print(f"experiments: {name_of(k)}: {r.stderr.strip()}", file=sys.stderr)
            done.ok = False
            continue
        reports[name_of(k)] = report(log)
        done.results.append((k, reports[name_of(k)], log))
    return done


def fmt(v, nd=3):
    if v is None:
        return "-"
    if isinstance(v, bool):
        return "yes" if v else "no"
    if isinstance(v, float):
        return f"{v:.{nd}g}"
    return str(v)


def main(argv=None):
    ap = argparse.ArgumentParser(prog="tools/experiments", description=__doc__.split("\n\n")[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter, epilog=__doc__)
    ap.add_argument("--out", required=True, type=pathlib.Path)
    ap.add_argument("--hil", choices=("native", "canvm", "skip"), default=None,
                    help="where the HIL runs go (default: native if this kernel has SocketCAN, else canvm)")
    ap.add_argument("--hil-runs", default=",".join(HIL_RUNS), metavar="LIST",
                    help=f"comma-separated scenarios for the HIL runs, of {', '.join(HIL_RUNS)} (default: all)")
    ap.add_argument("--duration", type=float, default=None, help="override every scenario's duration (s)")
    a = ap.parse_args(argv)
    hil_runs = [s for s in a.hil_runs.split(",") if s]
    bad = [s for s in hil_runs if s not in HIL_RUNS]
    if bad or not hil_runs:
        ap.error(f"--hil-runs: {', '.join(bad) or 'empty'}: choose from {', '.join(HIL_RUNS)}")
    for b in ("robot-host", "cuff-node", "cuff-node-float"):
        if not (BIN / b).exists():
            ap.error(f"{BIN / b} is missing; run 'make' first")
    out = a.out.resolve()
    hil = a.hil or ("native" if has_socketcan() else "canvm")
    for d in ("hil", "sil", "figures"):
        shutil.rmtree(out / d, ignore_errors=True)
        (out / d).mkdir(parents=True, exist_ok=True)
    ok = True

    # 1. HIL, in the background: the CAN VM emulates its CPU and takes most of the time, and
    # the SIL sweep needs none of it. Lockstep runs give the same logs however slow they go.
    t0 = time.monotonic()
    times = {}
    hil_logs = {}
    hil_proc = None
    if hil != "skip":
        script = out / "hil" / "run-hil.sh"
        script.write_text(hil_script(out, hil_runs, a.duration))
        cmd = ["bash", script] if hil == "native" else [ROOT / "tools" / "canvm", "--timeout", "3000", "--", "bash", script]
        hil_out = (out / "hil" / "hil.log").open("w")
        print("+", " ".join(str(c) for c in cmd), f"> {out / 'hil' / 'hil.log'} (in the background)", flush=True)
        hil_proc = subprocess.Popen([str(c) for c in cmd], cwd=ROOT, stdout=hil_out, stderr=subprocess.STDOUT)

    # 2. SIL sweep
    sil_logs = {}
    for s in SWEEP:
        for m in MODES:
            log = out / "sil" / f"{s}-{m}.lcmlog"
            cmd = sil_argv(BIN / "robot-host", SCEN / f"{s}.ini", log=log, duration=a.duration,
                           sets=(f"impedance.mode={m}",))
            r = run(cmd, capture_output=True, text=True)
            if r.returncode != 0:
                print(f"experiments: {s} {m}: {r.stderr.strip()}", file=sys.stderr)
                ok = False
                continue
            sil_logs[s, m] = log
    reports = {"hil": {}, "sil": {}, "body_region": {}}
    for (s, m), log in sil_logs.items():
        reports["sil"][f"{s}/{m}"] = report(log)
    times["SIL sweep and its reports"] = time.monotonic() - t0

    # 2b. the ISO/TS 15066 body-region scenarios x impedance mode x PFL on/off (issue 13)
    # 2b-2d. the comparison tables, each a set of SIL runs: the ISO/TS 15066 body-region
    # scenarios x impedance mode x PFL (issue 13), safe configuration off / raising m_c / lowering
    # m_u (issue 14), the stiffness guard tank / kronander (issue 15)
    tables = (("body_region", "sil-body", pfl_table, pfl_table.runs(MODES), "-pfl_", "/pfl_",
               "body-region sweep and its reports"),
              ("safecfg", "sil-safecfg", safecfg_table, safecfg_table.runs(), "", "",
               "safe-configuration comparison and its reports"),
              ("stability", "sil-stability", stability_table, stability_table.runs(), "", "",
               "stiffness-guard comparison and its reports"),
              ("schedule", "sil-schedule", schedule_table, schedule_table.runs(), "", "",
               "stiffness-schedule comparison and its reports"))
    done = {}
    for name, sub, mod, keys, last_stem, last_name, what in tables:
        t_tab = time.monotonic()
        reports[name] = {}
        done[name] = table_runs(
            out / sub, reports[name], keys, lambda k, log, mod=mod: mod.command(BIN, SCEN, *k, log, a.duration),
            lambda k, sep=last_stem: "-".join(k[:2]) + (sep + k[2] if len(k) > 2 else ""),
            lambda k, sep=last_name: "/".join(k[:2]) + (sep + k[2] if len(k) > 2 else ""))
        ok = ok and done[name].ok
        times[what] = time.monotonic() - t_tab
    body_rows = [pfl_table.row(*k, rep) for k, rep, _ in done["body_region"].results]
    sc_rows = [safecfg_table.row(*k, rep) for k, rep, _ in done["safecfg"].results]
    sc_logs = [log for k, _, log in done["safecfg"].results if k[0] == safecfg_table.FIG7]
    st_rows = [stability_table.row(*k, rep) for k, rep, _ in done["stability"].results]
    sd_rows = [schedule_table.row(*k, rep) for k, rep, _ in done["schedule"].results]

    if hil_proc is not None:
        rc = hil_proc.wait()
        hil_out.close()
        times["HIL runs"] = time.monotonic() - t0
        print((out / "hil" / "hil.log").read_text(), end="", flush=True)
        if rc != 0:
            print(f"experiments: the HIL runs failed (exit {rc}); their output in {out / 'hil' / 'hil.log'}, "
                  f"node logs under {out / 'hil'}", file=sys.stderr)
            ok = False
        hil_logs = {s: out / "hil" / f"{s}.lcmlog" for s in hil_runs if (out / "hil" / f"{s}.lcmlog").exists()}
    t_reports = time.monotonic()

    # 3. reports, figures, table
    for s, log in hil_logs.items():
        reports["hil"][s] = report(log)
    (out / "report.json").write_text(json.dumps(reports, indent=1) + "\n")

    fig_logs = [sil_logs[k] for k in (("approach", "variable"), ("free_motion", "variable"),
                                      ("free_motion", "constant_high"), ("free_motion", "constant_low"),
                                      ("impact", "variable")) if k in sil_logs]
    fig_logs += [hil_logs[s] for s in ("approach",) if s in hil_logs]
    # Fig. 7 from the safe-configuration comparison (off, raising m_c, lowering m_u)
    for figs, logs in ((out / "figures", fig_logs), (out / "figures" / "safecfg", sc_logs)):
        r = run([ROOT / "tools" / "plot", "--out", figs] + logs, capture_output=True, text=True)
        if r.returncode != 0:
            print(f"experiments: tools/plot: {r.stderr.strip()}", file=sys.stderr)
            ok = False
    fig7 = out / "figures" / "safecfg" / "fig7_manipulability.png"
    if fig7.exists():
        fig7.replace(out / "figures" / "fig7_manipulability.png")

    rows = []
    for (s, m) in sorted(sil_logs, key=lambda k: (SWEEP.index(k[0]), MODES.index(k[1]))):
        rp = reports["sil"][f"{s}/{m}"]
        rows.append((s, m, rp["e_sum_rms_free_rad"], rp["e_sum_max_free_rad"], rp["min_distance_m"],
                     rp["stiffness_min_nm_per_rad"], rp["tank_energy_min_j"], rp["peak_contact_force_n"],
                     rp.get("iso_ts_15066", {}).get("pass")))
    head = ("scenario", "impedance", "e_rms_free_rad", "e_max_free_rad", "min_dist_m", "K_min_Nm/rad",
            "tank_min_J", "peak_force_N", "ISO/TS 15066 (body region)")
    table = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    table += ["| " + " | ".join(fmt(v) for v in row) + " |" for row in rows]

    def sil(s, m, k):
        return reports["sil"].get(f"{s}/{m}", {}).get(k)

    claims = []
    ap_v = reports["hil"].get("approach") or reports["sil"].get("approach/variable", {})
    src = "HIL" if "approach" in reports["hil"] else "SIL"
    if ap_v:
        claims.append((f"approach ({src}): stiffness falls to about 25 Nm/rad before the obstacle is reached",
                       ap_v["stiffness_min_nm_per_rad"] <= 30 and ap_v["peak_contact_force_n"] == 0,
                       f"K_min {fmt(ap_v['stiffness_min_nm_per_rad'])} Nm/rad, no contact (peak {fmt(ap_v['peak_contact_force_n'])} N)"))
        claims.append((f"approach ({src}): recovery paced by the tank (increases refused)",
                       ap_v.get("refused_increases", 0) > 0, f"{ap_v.get('refused_increases')} refused increases"))
    ev, eh, el = (sil("free_motion", m, "e_sum_rms_free_rad") for m in MODES)
    if None not in (ev, eh, el):
        claims.append(("free_motion: variable within 10 % of constant_high", ev <= 1.1 * eh,
                       f"e_rms {fmt(ev)} vs {fmt(eh)} rad ({ev / eh:.3f}x)"))
        claims.append(("free_motion: variable at least 2x as accurate as constant_low", 2 * ev <= el,
                       f"e_rms {fmt(ev)} vs {fmt(el)} rad ({el / ev:.1f}x)"))
    fv, fh = sil("impact", "variable", "peak_contact_force_n"), sil("impact", "constant_high", "peak_contact_force_n")
    if fv is not None and fh:
        claims.append(("impact: variable's peak contact force at most 0.7 of constant_high's", fv <= 0.7 * fh,
                       f"{fmt(fv)} N vs {fmt(fh)} N (ratio {fv / fh:.2f})"))
    allr = list(reports["sil"].values()) + list(reports["hil"].values())
    if allr:
        worst = min(r["tank_energy_min_j"] - r["tank_energy_floor_j"] for r in allr)
        claims.append(("the tank never falls below epsilon (every run)", worst >= -1e-12,
                       f"smallest margin above epsilon {worst:.2e} J"))
    claim_lines = [f"- [{'x' if ok_ else ' '}] {name}: {detail}" for name, ok_, detail in claims]
    body_table = pfl_table.table(body_rows)
    body_claims = [f"- [{'x' if ok_ else ' '}] {name}: {detail}" for name, ok_, detail in pfl_table.claims(body_rows)]
    st_table = stability_table.table(st_rows)
    sd_table = schedule_table.table(sd_rows)
    sd_claims = [f"- [{'x' if ok_ else ' '}] {name}: {detail}" for name, ok_, detail in schedule_table.claims(sd_rows)]
    sc_table = safecfg_table.table(sc_rows)
    sc_claims = [f"- [{'x' if ok_ else ' '}] {name}: {detail}" for name, ok_, detail in safecfg_table.claims(sc_rows)]

    md = ["# Experiments: Ding & Thomas (ICRA 2021), measured", "",
          f"HIL runs ({', '.join(reports['hil']) or 'none'}): real cuff-node processes and robot-host on "
          f"SocketCAN, lockstep, {'natively' if hil == 'native' else 'inside the CAN VM (tools/canvm)' if hil == 'canvm' else 'skipped'}.",
          "The comparison table is the SIL lockstep sweep (robot-host --sil: the same firmware code in-process).", "",
          "## Comparison (SIL lockstep)", ""] + table + ["", "## The paper's claims", ""] + claim_lines + [
          "", "## Contact with a human body region (ISO/TS 15066, SIL lockstep)", "",
          "Each run judged for the body region its obstacle is; v_max and the commanded speed of the nearest "
          "closest point and m_u just before the first contact (docs/qp.md, docs/plant.md).", ""] + body_table + [
          ""] + body_claims + [
          "", "## Safe configuration: raising m_c (the paper) or lowering m_u (SIL lockstep)", "",
          f"{safecfg_table.FIG7}: the forearm swings to 0.06 m from a person's upper arm (no contact); "
          f"{safecfg_table.EFFMASS}: the same kind of swing at a pose searched for room to lower m_u (no contact); "
          f"{safecfg_table.IMPACT}: the tool hits a hand. m_c / m_u near: while the obstacle is closer than "
          "0.1 m; Fig. 7: figures/fig7_manipulability.png.", ""] + sc_table + [""] + sc_claims + [
          "", "## Stiffness guard: energy tank or Kronander & Billard's bound (SIL lockstep)", "",
          "impedance.stability = tank (the paper) or kronander (a state-independent bound on the stiffness "
          "rate, no tank; docs/impedance.md).", ""] + st_table + [
          "", "## Stiffness schedule: distance map or time to contact (SIL lockstep)", "",
          "impedance.schedule = distance (Fig. 4) or ttc (each link's closing speed predicts the time to contact; "
          "the distance map is the floor while the rate is unknown; docs/impedance.md).", ""] + sd_table + [""] + sd_claims + [
          "", "## Files", "", "- `report.json`: tools/report of every log (keys: docs/telemetry.md)",
          "- `figures/`: Fig. 7 (m_c and m_u vs distance: safe configuration off, raising m_c, lowering m_u), Fig. 8 (distance, e, stiffness, tank), "
          "free-motion accuracy", "- `hil/`, `sil/`, `sil-body/`, `sil-safecfg/`, `sil-stability/`, `sil-schedule/`: the LCM logs (open with tools/lcm-spy or lcm-logplayer)"]
    if reports["hil"]:
        md += ["", "## HIL runs", ""]
        for s, rp in reports["hil"].items():
            md.append(f"- {s}: K_min {fmt(rp['stiffness_min_nm_per_rad'])} Nm/rad, min distance {fmt(rp['min_distance_m'])} m, "
                      f"peak force {fmt(rp['peak_contact_force_n'])} N, tank min {fmt(rp['tank_energy_min_j'])} J, "
                      f"faults {len(rp['faults'])}, cycle compute p99 {fmt(rp['cycle_time_us']['p99'])} us (emulated CPU in the VM)")
    times["HIL reports, figures"] = time.monotonic() - t_reports
    times["total"] = time.monotonic() - t0
    timing = [f"- {k}: {v:.0f} s" for k, v in times.items()]
    if hil_proc is not None:
        boot = re.search(r"boot took ([0-9.]+) s", (out / "hil" / "hil.log").read_text())
        timing[-1] += (f" (the HIL runs, in {'the CAN VM, booted in ' + boot.group(1) + ' s,' if boot else 'the background'}"
                       " overlap the SIL sweep)")
    md += ["", "## Where the time went", "", *timing]
    (out / "summary.md").write_text("\n".join(md) + "\n")

    for block in (table, claim_lines, body_table, body_claims, st_table, sd_table, sd_claims, sc_table,
                  sc_claims):
        print()
        print("\n".join(block))
    print()
    print("experiments: time: " + ", ".join(f"{k} {v:.0f} s" for k, v in times.items()))
    print(f"experiments: summary {out / 'summary.md'}, reports {out / 'report.json'}, figures {out / 'figures'}/, "
          f"logs {out / 'hil'}/ and {out / 'sil'}/")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
