"""A campaign's results: the per-sample table (Parquet with pyarrow, or CSV), summary.json,
summary.md (pass rates with Wilson 95 % intervals, metric statistics, the worst samples with
the command line that reproduces each, run failures) and the figures (matplotlib PNG:
histograms of the metrics, a scatter of the two the file names).
"""
import csv
import json
import math

from telemetry.pctl import percentile

from .campaign_spec import SCENARIO, evaluate, flat_values, lookup, MISSING
from .experiments import fmt

Z95 = 1.959963984540054   # the 97.5 % point of the standard normal


def wilson(k, n, z=Z95):
    """Wilson score interval of k successes in n trials: [lo, hi]; [0, 1] for n = 0."""
    if n == 0:
        return [0.0, 1.0]
    p = k / n
    den = 1 + z * z / n
    centre = (p + z * z / (2 * n)) / den
    half = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / den
    return [max(0.0, centre - half), min(1.0, centre + half)]


def _scalar(v):
    """A table cell: lists as their blank-separated text, MISSING as null."""
    if v is MISSING:
        return None
    if isinstance(v, (list, tuple)):
        return " ".join(str(x) for x in v)
    return v


def row(camp, sample, result, command):
    """One table row: sample id, drawn values, run status, metrics, pass/fail per criterion."""
    rep = result.get("report") if result else None
    out = {"sample": sample.id, "scenario": sample.scenario}
    for k, v in flat_values(camp, sample.values).items():
        if k != SCENARIO:
            out[f"draw:{k}"] = _scalar(v)
    status = result["status"] if result else "lost"
    out.update({"status": status, "exit_status": result.get("exit_status") if result else None,
                "wall_s": result.get("wall_s") if result else None,
                "run_s": result.get("run_s") if result else None,
                "run_cpu_s": result.get("run_cpu_s") if result else None,
                "reduce_s": result.get("reduce_s") if result else None,
                "plant_s": rep.get("duration_s") if rep else None,
                "cached": bool(result.get("cached")) if result else False})
    for m in camp.metrics:
        out[f"metric:{m}"] = _scalar(lookup(rep, m)) if rep else None
    verdicts = [evaluate(c, rep) if rep else None for c in camp.criteria]
    for c, v in zip(camp.criteria, verdicts):
        out[f"pass:{c.name}"] = v
    out["pass"] = (all(v is not False for v in verdicts) and status == "ok") if result else None
    out["error"] = result.get("error") if result else (
        "no result: the sample's worker was lost too often (Dask KilledWorker), or a signal from outside "
        "stopped its robot-host; the next run of the campaign runs it")
    out["kept_log"] = result.get("kept_log") if result else None
    out["command"] = command
    return out


def _column_type(values):
    vals = [v for v in values if v is not None]
    if not vals:
        return "string"
    if all(isinstance(v, bool) for v in vals):
        return "bool"
    if all(isinstance(v, int) and not isinstance(v, bool) for v in vals):
        return "int64"
    if all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in vals):
        return "float64"
    return "string"


def write_table(rows, path, fmt):
    """rows (dicts with the same keys) to path as Parquet (pyarrow) or CSV; each column one type
    (bool, int64, float64, else string), nulls kept."""
    names = list(rows[0]) if rows else ["sample"]
    cols = {n: [r.get(n) for r in rows] for n in names}
    types = {n: _column_type(v) for n, v in cols.items()}
    for n, t in types.items():
        if t == "string":
            cols[n] = [None if v is None else (v if isinstance(v, str) else json.dumps(v)) for v in cols[n]]
        elif t == "float64":
            cols[n] = [None if v is None else float(v) for v in cols[n]]
    if fmt == "parquet":
        import pyarrow as pa
        import pyarrow.parquet as pq
        table = pa.table({n: pa.array(cols[n], type={"bool": pa.bool_(), "int64": pa.int64(),
                                                     "float64": pa.float64(), "string": pa.string()}[types[n]])
                          for n in names})
        pq.write_table(table, path)
    else:
        with open(path, "w", newline="") as f:
            w = csv.writer(f)
            w.writerow(names)
            for i in range(len(rows)):
                w.writerow(["" if cols[n][i] is None else cols[n][i] for n in names])


def read_table(path):
    """The rows of a table write_table wrote (for tests and tools): list of dicts."""
    if str(path).endswith(".parquet"):
        import pyarrow.parquet as pq
        return pq.read_table(path).to_pylist()
    with open(path, newline="") as f:
        return list(csv.DictReader(f))


def criteria_stats(camp, rows):
    """{NAME: {pass, fail, not_judged, rate, ci95}} over the samples that ran (run failures and
    lost samples are counted apart, in run_failures)."""
    out = {}
    for c in camp.criteria:
        vals = [r[f"pass:{c.name}"] for r in rows if r["status"] == "ok"]
        k, f = sum(v is True for v in vals), sum(v is False for v in vals)
        out[c.name] = {"expression": c.text, "pass": k, "fail": f, "not_judged": sum(v is None for v in vals),
                       "rate": k / (k + f) if k + f else None, "ci95": wilson(k, k + f)}
    return out


def group_stats(camp, rows):
    """Per group_by key and value: samples and each criterion's counts, rate and interval."""
    out = {}
    for g in camp.group_by:
        col = "scenario" if g == SCENARIO else f"draw:{g}"
        values = sorted({r[col] for r in rows}, key=lambda v: (str(type(v)), v))
        out[g] = {str(v): {"samples": sum(r[col] == v for r in rows),
                           "criteria": criteria_stats(camp, [r for r in rows if r[col] == v])} for v in values}
    return out


def metric_stats(camp, rows):
    out = {}
    for m in camp.metrics:
        vals = [r[f"metric:{m}"] for r in rows if r["status"] == "ok"]
        nums = [float(v) for v in vals if isinstance(v, (int, float)) and not isinstance(v, bool)]
        s = {"n": len(nums), "null": sum(v is None for v in vals)}
        if nums:
            med, p99 = percentile(nums, (50, 99))
            s.update(min=min(nums), median=float(med), mean=sum(nums) / len(nums), p99=float(p99), max=max(nums))
        bools = [v for v in vals if isinstance(v, bool)]
        if bools:
            s.update(true=sum(bools), false=len(bools) - sum(bools))
        out[m] = s
    return out


def worst(camp, rows):
    """The worst samples that ran: by report.worst_by (larger or smaller worse, worst_order),
    else by the number of failed criteria; failing samples first either way."""
    ok = [r for r in rows if r["status"] == "ok"]

    def fails(r):
        return sum(r[f"pass:{c.name}"] is False for c in camp.criteria)

    def key(r):
        if camp.worst_by:
            v = r[f"metric:{camp.worst_by}"]
            num = isinstance(v, (int, float)) and not isinstance(v, bool)
            v = (float(v) if camp.worst_order == "max" else -float(v)) if num else -math.inf
            return (fails(r) > 0, v, fails(r))
        return (fails(r) > 0, fails(r), 0)

    ranked = sorted(ok, key=lambda r: (key(r), -r["sample"]), reverse=True)
    if not camp.worst_by:
        ranked = [r for r in ranked if fails(r)]
    return ranked[:camp.worst_count]


def _fmt(v):
    return fmt(v, 4)


def _pct(x):
    return "-" if x is None else f"{100 * x:.1f} %"


def figures(camp, rows, figdir):
    """histograms.png (every histogram metric with numbers) and scatter.png (report.scatter,
    pass / fail / not judged / run failure coloured); returns the paths written."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    figdir.mkdir(parents=True, exist_ok=True)
    written = []
    ok = [r for r in rows if r["status"] == "ok"]
    hists = []
    for m in camp.histograms:
        nums = [float(r[f"metric:{m}"]) for r in ok
                if isinstance(r[f"metric:{m}"], (int, float)) and not isinstance(r[f"metric:{m}"], bool)]
        if nums:
            hists.append((m, nums))
    if hists:
        cols = min(3, len(hists))
        nrows = math.ceil(len(hists) / cols)
        fig, axes = plt.subplots(nrows, cols, figsize=(4.2 * cols, 3.2 * nrows), squeeze=False)
        for ax, (m, nums) in zip(axes.flat, hists):
            ax.hist(nums, bins=min(40, max(5, int(math.sqrt(len(nums))))), color="#4477aa")
            ax.set_title(m, fontsize=8)
            ax.set_ylabel("samples", fontsize=8)
            ax.tick_params(labelsize=7)
        for ax in list(axes.flat)[len(hists):]:
            ax.axis("off")
        fig.suptitle(f"{camp.name}: {len(ok)} samples", fontsize=10)
        fig.tight_layout()
        p = figdir / "histograms.png"
        fig.savefig(p, dpi=110)
        plt.close(fig)
        written.append(p)
    if camp.scatter:
        x, y = camp.scatter
        fig, ax = plt.subplots(figsize=(6, 4.5))
        groups = {"pass": ([], [], "#228833"), "fail": ([], [], "#cc3311")}
        for r in ok:
            vx, vy = r[f"metric:{x}"], r[f"metric:{y}"]
            if all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in (vx, vy)):
                g = groups["pass" if r["pass"] else "fail"]
                g[0].append(float(vx))
                g[1].append(float(vy))
        for label, (xs, ys, colour) in groups.items():
            if xs:
                ax.scatter(xs, ys, s=10, c=colour, alpha=0.7, label=f"{label} ({len(xs)})")
        ax.set_xlabel(x)
        ax.set_ylabel(y)
        ax.set_title(f"{camp.name}: every criterion passed or not", fontsize=10)
        if any(g[0] for g in groups.values()):
            ax.legend(fontsize=8)
        fig.tight_layout()
        p = figdir / "scatter.png"
        fig.savefig(p, dpi=110)
        plt.close(fig)
        written.append(p)
    return written


def summarise(camp, rows, info, out):
    """summary.json and summary.md in out; returns the summary dictionary."""
    ran = [r for r in rows if r["status"] != "lost"]
    failures = [r for r in rows if r["status"] in ("run_failure", "timeout", "lost")]
    crit = criteria_stats(camp, rows)
    w = worst(camp, rows)
    figs = figures(camp, rows, out / "figures")
    summary = {
        "campaign": camp.name, "file": camp.path, "scenarios": list(camp.scenarios), "seed": camp.seed,
        "samples": len(rows), "completed": len(ran),
        "run_failures": sum(r["status"] in ("run_failure", "timeout") for r in rows),
        "timeouts": sum(r["status"] == "timeout" for r in rows),
        "lost": sum(r["status"] == "lost" for r in rows),
        "passed_all": sum(r["pass"] is True for r in rows),
        "criteria": crit,
        "groups": group_stats(camp, rows),
        "metrics": metric_stats(camp, rows),
        "worst": [{"sample": r["sample"], "failed": [c.name for c in camp.criteria if r[f"pass:{c.name}"] is False],
                   "metrics": {m: r[f"metric:{m}"] for m in camp.metrics}, "command": r["command"]} for r in w],
        "failures": [{"sample": r["sample"], "status": r["status"], "exit_status": r["exit_status"],
                      "error": r["error"], "command": r["command"], "kept_log": r["kept_log"]} for r in failures],
        "figures": [str(p.relative_to(out)) for p in figs],
        **info,
    }
    (out / "summary.json").write_text(json.dumps(summary, indent=1, allow_nan=False) + "\n")

    md = [f"# Campaign {camp.name}", "",
          f"File `{camp.path}`, base scenario{'s' if len(camp.scenarios) > 1 else ''} "
          f"{', '.join(f'`{s}`' for s in camp.scenarios)}, seed {camp.seed}: {summary['samples']} samples asked, "
          f"{summary['completed']} completed, {summary['run_failures']} run failures "
          f"({summary['timeouts']} timeouts), {summary['lost']} lost.",
          f"Ran {info['ran']} robot-host runs, {info['from_cache']} samples from the cache, in "
          f"{info['wall_s']:.1f} s wall time on {info['where']}.", "",
          "## Pass criteria", "",
          "Rate = pass / (pass + fail) over the samples that ran; not judged: a value it needs was null "
          "(e.g. no contact). 95 % interval: Wilson score.", "",
          "| criterion | expression | pass | fail | not judged | rate | 95 % interval |",
          "|---|---|---|---|---|---|---|"]
    for name, s in crit.items():
        md.append(f"| {name} | `{s['expression']}` | {s['pass']} | {s['fail']} | {s['not_judged']} | "
                  f"{_pct(s['rate'])} | {_pct(s['ci95'][0])} – {_pct(s['ci95'][1])} |")
    for g, by in summary["groups"].items():
        md += ["", f"### By {g}", "", "| " + g + " | samples | " + " | ".join(crit) + " |",
               "|---|---|" + "---|" * len(crit)]
        for v, s in by.items():
            cells = [f"{_pct(c['rate'])} [{_pct(c['ci95'][0])}, {_pct(c['ci95'][1])}] (n {c['pass'] + c['fail']})"
                     for c in s["criteria"].values()]
            md.append(f"| {v} | {s['samples']} | " + " | ".join(cells) + " |")
    md += ["", "## Metrics", "", "| metric | n | null | min | median | mean | p99 | max |", "|---|---|---|---|---|---|---|---|"]
    for m, s in summary["metrics"].items():
        if "true" in s:
            md.append(f"| {m} | {s['true'] + s['false']} | {s['null']} | true {s['true']}, false {s['false']} | | | | |")
        else:
            md.append(f"| {m} | {s['n']} | {s['null']} | " + " | ".join(_fmt(s.get(k)) for k in
                                                                      ("min", "median", "mean", "p99", "max")) + " |")
    md += ["", "## Worst samples", ""]
    if camp.worst_by:
        md.append(f"Ranked by `{camp.worst_by}` ({'largest' if camp.worst_order == 'max' else 'smallest'} first), "
                  "samples failing a criterion before the others. Each command reproduces its sample from the "
                  "repository root (lockstep runs are deterministic).")
    else:
        md.append("The samples that failed the most criteria. Each command reproduces its sample from the "
                  "repository root (lockstep runs are deterministic).")
    md.append("")
    if not w:
        md.append("None.")
    for r in w:
        failed = [c.name for c in camp.criteria if r[f"pass:{c.name}"] is False]
        vals = ", ".join(f"{m} {_fmt(r[f'metric:{m}'])}" for m in camp.metrics)
        md += [f"- sample {r['sample']}: {'fails ' + ', '.join(failed) if failed else 'passes'}; {vals}",
               "", "  ```sh", f"  {r['command']}", "  ```"]
    md += ["", "## Run failures", ""]
    if not failures:
        md.append("None.")
    for r in failures:
        err = (r["error"] or "").strip().splitlines()
        md += [f"- sample {r['sample']}: {r['status']}, exit status {_fmt(r['exit_status'])}: "
               f"{err[-1] if err else ''}" + (f" (log kept: `{r['kept_log']}`)" if r["kept_log"] else ""),
               "", "  ```sh", f"  {r['command']}", "  ```"]
    md += ["", "## Files", "", f"- `{info['table']}`: one row per sample (drawn values `draw:KEY`, "
           "metrics `metric:KEY`, `pass:CRITERION`, status, exit status, wall time)",
           "- `summary.json`: these figures"] + [f"- `{p}`" for p in summary["figures"]]
    (out / "summary.md").write_text("\n".join(md) + "\n")
    return summary
