#!/usr/bin/env python3
"""The default model against the detector stand-in's boxes (docs/detection.md "A model trained
on detected boxes"). First, per street of the suite, the median (min-max) ATE of `full` with ideal
boxes (the suite's run, docs/data/suite/), of the shipped model with noisy boxes (THRESHOLD_RUNS)
and of every variant of scripts/measure_detector_model.sh, beside the suite's `none`, the drive's noisy variants over its starts x detector seeds. Then every
variant on the real drive alone, its detector seeds pooled (VARIANT.json is seed 1, VARIANT_seedS.json seed S), beside the suite's ideal-box
runs (docs/data/suite/), median (min-max) ATE over start frames x seeds, the median live F1 over
observable candidates and the static-point loss.

    python3 scripts/detector_model_table.py [--runs docs/data/detector_model] [--suite docs/data/suite] [--json OUT]
"""
import argparse
import os
import re
import statistics
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from belief_table import f1, load, loss, street_dirs, write_json  # noqa: E402  (one reader of run JSONs)

DRIVE = "2011_09_26_drive_0001_sync"


def summary(values, pct=False):
    v = [x for x in values if x is not None]
    if not v:
        return "-"
    s = 100 if pct else 1
    return f"{s * statistics.median(v):.3f} ({s * min(v):.3f}-{s * max(v):.3f})" if not pct else f"{s * statistics.median(v):.1f} %"


SUITE_COLUMNS = [("full, ideal boxes: shipped", "suite", "full"), ("before", "runs", "full_before"),
                 ("full, noisy boxes: shipped", "threshold", "full_t0.6_noisy"),
                 ("retrained at t = 0.5", "runs", "full_noisy"), ("before", "runs", "full_before_noisy"),
                 ("boxdrop, noisy", "runs", "boxdrop_noisy"), ("none", "suite", "none")]


def ate(path):
    j = load(path)
    return j["ate_rmse_m"] if j else None


def suite_table(a):
    print("| street | " + " | ".join(c[0] for c in SUITE_COLUMNS) + " |")
    print("|---|" + "---|" * len(SUITE_COLUMNS))
    names = street_dirs(a.runs)
    for n in [n for n in names if n != DRIVE] + [DRIVE]:
        reps = sorted(os.listdir(os.path.join(a.runs, n)), key=int)
        row = [n if n != DRIVE else "the drive (noisy: 5 starts x 3 detector seeds)"]
        for _, where, variant in SUITE_COLUMNS:
            base = {"suite": a.suite, "runs": a.runs, "threshold": a.threshold_runs}[where]
            seeds = ["", "_seed2", "_seed3"] if n == DRIVE and "noisy" in variant else [""]
            row.append(summary([ate(os.path.join(base, n, r, variant + s + ".json")) for r in reps for s in seeds]))
        print("| " + " | ".join(row) + " |")
    print()


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--runs", default="docs/data/detector_model")
    ap.add_argument("--suite", default="docs/data/suite")
    ap.add_argument("--threshold-runs", default="docs/data/threshold/test",
                    help="the shipped model's noisy runs (full_t0.6_noisy, docs/mlp.md's operating point)")
    ap.add_argument("--json", help="write the numbers here")
    a = ap.parse_args()
    root = os.path.join(a.runs, DRIVE)
    if not os.path.isdir(root):
        sys.exit(f"detector_model_table.py: no drive runs in {root} (scripts/measure_detector_model.sh)")
    suite_table(a)
    runs = {}  # variant -> list of JSONs
    for first in sorted(os.listdir(root), key=int):
        for name in sorted(os.listdir(os.path.join(root, first))):
            if not name.endswith(".json"):
                continue
            variant = re.sub(r"_seed\d+$", "", name[:-5])
            runs.setdefault(variant, []).append(load(os.path.join(root, first, name)))
        for mode in ["none", "boxdrop", "full"]:
            runs.setdefault(f"{mode} (ideal, the suite)", []).append(load(os.path.join(a.suite, DRIVE, first, mode + ".json")))
    print("| variant | runs | ATE m | live F1 | static-point loss |")
    print("|---|---|---|---|---|")
    out = {}
    for v in sorted(runs):
        js = [j for j in runs[v] if j]
        ate = [j["ate_rmse_m"] for j in js]
        print(f"| {v} | {len(js)} | {summary(ate)} | {summary([f1(j) for j in js], True)} | {summary([loss(j) for j in js], True)} |")
        out[v] = {"ate_rmse_m": ate, "f1": [f1(j) for j in js], "static_point_loss": [loss(j) for j in js]}
    if a.json:
        write_json(a.json, out)


if __name__ == "__main__":
    main()
