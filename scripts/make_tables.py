#!/usr/bin/python3
"""Tables 2, 3 and 5 (and the noisy-box table) from the runs of scripts/make_tables.sh.

  make_tables.py --runs DIR --out DIR --seeds 1 2 3 --sequences NAME... [--results docs/results.md]

DIR holds NAME__TAG__MODE.json (`mlpslam run --json`) and NAME__TAG__MODE.eval10.json
(`mlpslam eval --rpe-step 10 --json`), TAG = ideal or noisyS. Writes OUT/tables.md and
OUT/tables_NAME.json; with --results, replaces the text between `<!-- tables:begin -->` and
`<!-- tables:end -->` of that file with tables.md (atomically: a temporary file, then a rename).
"""
import argparse
import json
import os
import statistics
import tempfile

MODES = ["none", "oracle", "boxdrop", "boxes", "mlp", "full", "epipolar", "pointslot", "cfp"]
NOISY = ["oracle", "boxdrop", "boxes", "full"]
MODULES = [("extraction", "extraction"), ("stereo_matching", "stereo matching"),
           ("temporal_matching", "frame-to-frame matching"), ("depth_filter", "depth filter"),
           ("coarse_pose", "coarse pose"), ("error_features", "error features"), ("box_context", "box context"),
           ("classifier", "classifier"), ("fine_pose", "fine pose"), ("track_local_map", "local-map tracking"),
           ("filter_overhead", "filter overhead (DFM + errors + context + classifier + fine pose)"),
           ("tracking", "tracking step (all but local BA)"), ("local_ba", "local BA (per frame)"),
           ("total", "total")]
# Measured outside this script (docs/local_map.md and ../shared/peers/README.md): ORB-SLAM2 stereo on
# the shared drive, median ATE over runs, keypoints in the chosen tracklet boxes deleted.
ORB_SLAM2_REFERENCE = [
    ("ORB-SLAM2 stereo, unmodified (5 runs, median and range)", "0.072 (0.063-0.078)"),
    ("ORB-SLAM2, unmodified (10-20 runs)", "0.065"),
    ("ORB-SLAM2, moving objects masked", "0.078"),
    ("ORB-SLAM2, parked cars masked", "0.115"),
    ("ORB-SLAM2, every box masked", "0.136"),
    ("ORB-SLAM2, placebo mask of the same area", "0.062"),
]


def load(runs, name, tag, mode):
    base = os.path.join(runs, "%s__%s__%s" % (name, tag, mode))
    if not os.path.exists(base + ".json"):
        return None
    run = json.load(open(base + ".json"))
    run["eval10"] = json.load(open(base + ".eval10.json"))
    return run


def fmt(v, digits=3):
    return "n/a" if v is None else ("%.*f" % (digits, v))


def bal(c):
    r1 = c["tp"] / (c["tp"] + c["fn"]) if c["tp"] + c["fn"] else 0
    r0 = c["tn"] / (c["tn"] + c["fp"]) if c["tn"] + c["fp"] else 0
    return 50 * (r1 + r0)


def table2(name, runs):
    lines = ["| mode | ATE m | ATE m, GT at image times | RPE m / frame | RPE m / 10 frames | RPE deg / 10 frames | t_err % | r_err deg/100 m "
             "| failed frames | map-tracking failures | keyframes | live candidates: points, acc %, bal. acc %, F1 % |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for m in MODES:
        j = runs.get(("ideal", m))
        if j is None:
            continue
        e = j["eval10"]
        cand = j.get("live_labels", {}).get("candidates", {})
        live = ("%d, %.1f, %.1f, %.1f" % (cand["points"], 100 * cand["accuracy"], bal(cand), 100 * cand["f1"])
                if cand.get("points") and m in ("mlp", "full", "epipolar", "pointslot", "cfp") else "-")
        lm = j.get("local_map", {})
        keyframes = lm.get("keyframes", "-")
        image_time = j.get("ground_truth_at_image_times", {}).get("ate_rmse_m")
        lines.append("| %s | %s | %s | %s | %s | %s | %s | %s | %d | %s | %s | %s |" % (
            m, fmt(j["ate_rmse_m"]), fmt(image_time), fmt(j["rpe_trans_m"], 4), fmt(e["rpe_trans_m"], 4), fmt(e["rpe_rot_deg"], 3),
            fmt(j.get("t_err_pct"), 2), fmt(j.get("r_err_deg_per_100m"), 2), len(j["failures"]),
            len(lm.get("map_failures", [])), keyframes, live))
    if name.startswith("kitti"):
        for label, ate in ORB_SLAM2_REFERENCE:
            lines.append("| *%s* | %s | | | | | | | | | | |" % (label, ate))
    return lines


def noisy_table(runs, seeds):
    lines = ["| mode | ATE m, ideal boxes | ATE m, noisy boxes: median (min-max over %d seeds) | change |" % len(seeds),
             "|---|---|---|---|"]
    for m in NOISY:
        ideal = runs.get(("ideal", m))
        vals = [runs[("noisy%s" % s, m)]["ate_rmse_m"] for s in seeds if ("noisy%s" % s, m) in runs]
        if ideal is None or not vals:
            continue
        med = statistics.median(vals)
        lines.append("| %s | %s | %s (%s-%s) | %+.1f %% |" % (m, fmt(ideal["ate_rmse_m"]), fmt(med), fmt(min(vals)),
                                                           fmt(max(vals)), 100 * (med / ideal["ate_rmse_m"] - 1)))
    return lines


def table3(runs):
    present = [m for m in ("none", "boxdrop", "mlp", "full") if ("ideal", m) in runs]
    lines = ["| module | " + " | ".join("%s: median / p90 ms" % m for m in present) + " |",
             "|---|" + "---|" * len(present)]
    for key, label in MODULES:
        cells = []
        for m in present:
            t = runs[("ideal", m)]["ms"].get(key)
            cells.append("%.2f / %.2f" % (t["median"], t["p90"]) if t else "-")
        lines.append("| %s | %s |" % (label, " | ".join(cells)))
    ba = [(m, runs[("ideal", m)].get("local_map", {}).get("local_ba_ms_per_keyframe")) for m in present]
    if any(v for _, v in ba):
        lines.append("| local BA per keyframe | %s |" % " | ".join(
            "%.2f / %.2f" % (v["median"], v["p90"]) if v else "-" for _, v in ba))
    return lines


def table5(name, runs):
    lines = ["| configuration | ATE m | RPE m / 10 frames | t_err % |", "|---|---|---|---|"]
    for m, label in (("none", "no filter"), ("boxes", "boxes only (tracking + depth filter, no classifier)"),
                     ("mlp", "MLP only (no boxes)"), ("full", "full pipeline")):
        j = runs.get(("ideal", m))
        if j is not None:
            lines.append("| %s | %s | %s | %s |" % (label, fmt(j["ate_rmse_m"]), fmt(j["eval10"]["rpe_trans_m"], 4),
                                                   fmt(j.get("t_err_pct"), 2)))
    return lines


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--runs", required=True)
    ap.add_argument("--out", required=True)
    ap.add_argument("--seeds", nargs="+", required=True)
    ap.add_argument("--sequences", nargs="+", required=True)
    ap.add_argument("--results")
    a = ap.parse_args()
    md = []
    for name in a.sequences:
        tags = ["ideal"] + ["noisy%s" % s for s in a.seeds]
        runs = {(t, m): j for t in tags for m in MODES if (j := load(a.runs, name, t, m)) is not None}
        if not runs:
            raise SystemExit("make_tables.py: no runs of %s in %s" % (name, a.runs))
        json.dump({"%s/%s" % k: v for k, v in runs.items()}, open(os.path.join(a.out, "tables_%s.json" % name), "w"),
                  indent=1, sort_keys=True)
        md += ["### %s" % name, "", "Table 2 (trajectory, ideal boxes):", ""] + table2(name, runs)
        md += ["", "Noisy boxes (detector stand-in, `--detector noisy`, seeds %s):" % ", ".join(a.seeds), ""]
        md += noisy_table(runs, a.seeds)
        md += ["", "Table 5 (ablation):", ""] + table5(name, runs)
        if name.startswith("kitti"):
            md += ["", "Table 3 (per-module time per frame, ms, one core, ideal boxes):", ""] + table3(runs)
        md += ["", "![%s](../figures/trajectories_%s.png)" % (name, name), ""]
    text = "\n".join(md) + "\n"
    with open(os.path.join(a.out, "tables.md"), "w") as f:
        f.write(text)
    if a.results:
        doc = open(a.results).read()
        begin, end = "<!-- tables:begin -->", "<!-- tables:end -->"
        if begin not in doc or end not in doc:
            raise SystemExit("make_tables.py: %s lacks the markers %s ... %s" % (a.results, begin, end))
        head, rest = doc.split(begin, 1)
        _, tail = rest.split(end, 1)
        fd, tmp = tempfile.mkstemp(dir=os.path.dirname(os.path.abspath(a.results)), prefix=".results-")
        with os.fdopen(fd, "w") as f:
            f.write(head + begin + "\n" + text + end + tail)
        os.replace(tmp, a.results)


if __name__ == "__main__":
    main()
