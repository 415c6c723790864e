"""The table rows of doc/seismicity.md, "Slip weakening, re-lock rule and anchor at the sliding
force (issue 5)": one row per b_value_study.py output folder (run with --mechanisms), from its
summary.json, its runs' records (<out>/runs/*_run.json) and catalogs. Per series (gamma, and c
where present): b with the primary estimator (one maxc + 0.2 mc for the series, pooled seeds;
bootstrap error), the slope with its paired-bootstrap 95 % interval and the seeds rising; per
gamma value: the shares of fault-slip and break earthquakes and of the fault-slip energy, and
the median fault links per fault-slip earthquake (the mechanism columns, above each run's own
maxc + 0.2); the mean peak stress per gamma (all the folder's runs at that gamma); the energy
share of the largest earthquake of a run (mean over the runs); the median duration of the slip episodes (steps, from the micro-event logs) and their mean slip
(in r0, friction.States' published ended_slip / episodes_ended).

usage: friction_variants_table.py OUT [OUT ...]   (prints markdown rows)
"""
import glob
import json
import os
import sys

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "py"))
import mesolith.seismic as seismic  # noqa: E402

R0 = 4.0


def row(out):
    s = json.load(open(os.path.join(out, "summary.json")))
    cells = [os.path.basename(out.rstrip("/"))]
    for series in ("gamma", "c"):
        if series not in s or series not in s.get("trends", {}):
            continue
        pts = s[series]
        keys = sorted(pts, key=float)
        b = " / ".join("%.2f" % pts[k]["common_maxc"]["pooled"]["b"] for k in keys)
        t = s["trends"][series]["common_maxc"]
        cells.append("%s: mc %.2f, b %s, slope %+.3f [%+.3f, %+.3f], %d / %d rising" % (
            series, pts[keys[0]]["common_maxc"]["mc"], b, t["pooled"]["value"], t["pooled"]["ci"][0],
            t["pooled"]["ci"][1], t["per_seed"]["positive"], t["per_seed"]["n"]))
        if series == "gamma":
            m = [pts[k].get("mechanism", {}) for k in keys]
            if m and m[0]:
                cells.append(" / ".join("%.0f" % (100 * x["fault_slip"]) for x in m) + "; " +
                             " / ".join("%.0f" % (100 * x["break"]) for x in m))
                cells.append(" / ".join("%.0f" % (100 * x["fault_slip_energy"]) for x in m))
                cells.append(" / ".join("%.2g" % x["fault_links_per_fault_slip_quake_median"] for x in m) + " (p90 " +
                             " / ".join("%.2g" % x["fault_links_per_fault_slip_quake_p90"] for x in m) + ")")
    share, dur, slip, peak = [], [], [], {}
    for j in sorted(glob.glob(os.path.join(out, "runs", "*_run.json"))):
        r = json.load(open(j))
        base = j[:-len("_run.json")]
        cat = seismic.read_catalog(base + "_catalog.csv")
        E = np.asarray(cat["energy"], float)
        E = E[E > 0]
        share.append(E.max() / E.sum())
        peak.setdefault(r["gamma"], []).append(r["peak_axial_stress"])
        if r.get("mean_episode_slip") is not None:
            slip.append(r["mean_episode_slip"] / R0)
        mpath = base + "_micro.csv"
        if os.path.exists(mpath):
            mi = seismic.read_catalog(mpath)
            sl = np.asarray(mi["mechanism"]) == "slip"
            dur.append(np.median(np.asarray(mi["end_step"])[sl] - np.asarray(mi["step"])[sl]))
    cells.append(" / ".join("%.1f" % np.mean(peak[g]) for g in sorted(peak)))
    cells.append("%.0f %%" % (100 * np.mean(share)))
    cells.append("%.0f" % np.median(dur) if dur else "-")
    cells.append("%.4f" % np.mean(slip) if slip else "-")
    cells.append("%.0f s" % s.get("wall_seconds", float("nan")))
    return "| " + " | ".join(cells) + " |"


if __name__ == "__main__":
    print("| variant | b and slope (primary: common maxc + 0.2, pooled) | fault-slip / break quakes (%), gamma 1.5 / 3 "
          "| fault-slip energy (%) | fault links per fault-slip quake, median | peak stress per gamma "
          "| largest quake's energy share "
          "| slip episode, median steps | mean episode slip (r0) | wall |")
    print("|" + "---|" * 10)
    for o in sys.argv[1:]:
        print(row(o))
