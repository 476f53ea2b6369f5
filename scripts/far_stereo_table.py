#!/usr/bin/env python3
"""Far keypoints mono, checked per run (the default) and stereo, over the suite (docs/local_map.md).

    python3 scripts/far_stereo_table.py [--runs docs/data/far_stereo] [--suite docs/data/suite] [--json OUT]

For each scenario of the suite and the real drive (over its start frames) prints the median
(min-max) ATE of `none` and `full` with far keypoints mono all run (RUNS/NAME/REPLICATE/MODE_mono.json,
scripts/measure_far_stereo.sh), checked per run (the suite's own runs, SUITE/NAME/REPLICATE/MODE.json)
and stereo all run (MODE_stereo.json), the median far-disparity bias the check measured, and in how
many runs it trusted the far stereo observations. The last row pools every simulated run.
"""
import argparse
import json
import os
import statistics
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from belief_table import load, spread, street_dirs, write_json  # noqa: E402  (one reader of run JSONs)


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--runs", default="docs/data/far_stereo")
    p.add_argument("--suite", default="docs/data/suite")
    p.add_argument("--json", help="write the medians as JSON here")
    a = p.parse_args()
    if not os.path.isdir(a.runs):
        sys.exit(f"far_stereo_table.py: no runs in {a.runs} (scripts/measure_far_stereo.sh)")
    names = street_dirs(a.runs)
    names.sort(key=lambda n: (n.startswith("2011"), n))
    columns = [(m, v) for m in ("none", "full") for v in ("mono", "auto", "stereo")]
    pooled = {c: [] for c in columns}
    summary = {}
    print("| sequence | runs | " + " | ".join(f"{m} {v}" for m, v in columns) + " | bias px (auto) | trusted |")
    print("|---" * (len(columns) + 4) + "|")
    for name in names:
        reps = sorted(os.listdir(os.path.join(a.runs, name)), key=lambda r: int(r) if r.isdigit() else r)
        ate = {c: [] for c in columns}
        bias, trusted, checked = [], 0, 0
        for r in reps:
            for m, v in columns:
                path = (os.path.join(a.suite, name, r, f"{m}.json") if v == "auto"
                        else os.path.join(a.runs, name, r, f"{m}_{v}.json"))
                j = load(path)
                if j is None or "ate_rmse_m" not in j:
                    continue
                ate[(m, v)].append(j["ate_rmse_m"])
                if v == "auto" and m == "none":
                    far = j.get("local_map", {}).get("far_stereo", {})
                    if far.get("median_bias_px") is not None:
                        bias.append(far["median_bias_px"])
                    checked += 1
                    trusted += far.get("frames_trusted", 0) > 0
        if not name.startswith("2011"):
            for c in columns:
                pooled[c] += ate[c]
        summary[name] = {f"{m}_{v}": (statistics.median(ate[(m, v)]) if ate[(m, v)] else None) for m, v in columns}
        b = f"{statistics.median(bias):+.3f}" if bias else "-"
        print(f"| {name} | {len(reps)} | " + " | ".join(spread(ate[c]) for c in columns) + f" | {b} | {trusted} of {checked} |")
    print("| every simulated run | " + str(len(pooled[("none", "mono")])) + " | " +
          " | ".join(spread(pooled[c]) for c in columns) + " | | |")
    summary["simulated"] = {f"{m}_{v}": (statistics.median(pooled[(m, v)]) if pooled[(m, v)] else None) for m, v in columns}
    if a.json:
        write_json(a.json, summary)


if __name__ == "__main__":
    main()
