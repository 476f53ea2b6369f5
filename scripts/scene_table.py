#!/usr/bin/env python3
"""Which scene properties predict the tracker's error (issue 22, item 4; docs/local_map.md).

    python3 scripts/scene_table.py [--suite-runs docs/data/suite] [--orbslam2 docs/data/orbslam2] [--json OUT]

Reads the `scene` block of every suite run of mode none (`run --json`: close matched points per
frame, their fewest, the share of matches far or without depth, the share on movers; vo/scene.hpp)
with the run's ATE, and ORB-SLAM2's ATE on the same sequence where it ran (its median over runs).
Prints, per scenario, the medians over its seeds (start frames for the drive); then Spearman's
rank correlation, over every run, of each property with none's ATE, with full's, and with
ORB-SLAM2's. Ranks, not values: a run that lost the track by metres counts as the worst, not as a
lever that sets the slope.
"""
import argparse
import json
import os
import statistics
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from belief_table import load, write_json  # noqa: E402
from orbslam2_suite_table import orbslam2_runs  # noqa: E402

PROPERTIES = [("close_points_median", "close points / frame"), ("close_points_min", "fewest close"),
              ("far_share", "far share"), ("mover_share", "mover share")]
DRIVE = "2011_09_26_drive_0001_sync"


def ranks(v):
    order = sorted(range(len(v)), key=lambda i: v[i])
    r = [0.0] * len(v)
    i = 0
    while i < len(order):
        j = i
        while j + 1 < len(order) and v[order[j + 1]] == v[order[i]]:
            j += 1
        for k in range(i, j + 1):
            r[order[k]] = (i + j) / 2 + 1
        i = j + 1
    return r


def spearman(x, y):
    pairs = [(a, b) for a, b in zip(x, y) if a is not None and b is not None]
    if len(pairs) < 3:
        return None, len(pairs)
    rx, ry = ranks([p[0] for p in pairs]), ranks([p[1] for p in pairs])
    mx, my = statistics.mean(rx), statistics.mean(ry)
    sxy = sum((a - mx) * (b - my) for a, b in zip(rx, ry))
    sxx = sum((a - mx) ** 2 for a in rx)
    syy = sum((b - my) ** 2 for b in ry)
    return (sxy / (sxx * syy) ** 0.5 if sxx > 0 and syy > 0 else None), len(pairs)


def fmt(v, pct=False):
    if v is None:
        return "-"
    return f"{100 * v:.0f} %" if pct else (f"{v:.3f}" if v < 10 else f"{v:.0f}")


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--suite-runs", default="docs/data/suite")
    ap.add_argument("--orbslam2", default="docs/data/orbslam2")
    ap.add_argument("--json", help="write every run's row here")
    a = ap.parse_args()
    if not os.path.isdir(a.suite_runs):
        sys.exit(f"scene_table.py: no suite runs in {a.suite_runs} (scripts/bench_suite.sh)")
    rows = []
    for name in sorted(os.listdir(a.suite_runs)):
        folder = os.path.join(a.suite_runs, name)
        if not os.path.isdir(folder):
            continue
        for rep in sorted(os.listdir(folder), key=lambda r: int(r) if r.isdigit() else 0):
            none = load(os.path.join(folder, rep, "none.json"))
            if not none or "scene" not in none:
                continue
            full = load(os.path.join(folder, rep, "full.json"))
            frames = none.get("frames")
            orb = orbslam2_runs(os.path.join(a.orbslam2, f"{name}_s{rep}_f{frames}")) if name != DRIVE else []
            if name == DRIVE and rep == "0":
                orb = orbslam2_runs(os.path.join(a.orbslam2, DRIVE))
            row = {"street": name, "replicate": rep, "none": none.get("ate_rmse_m"),
                   "full": full.get("ate_rmse_m") if full else None,
                   "orbslam2": statistics.median(orb) if orb else None}
            row.update({k: none["scene"].get(k) for k, _ in PROPERTIES})
            rows.append(row)
    if not rows:
        sys.exit(f"scene_table.py: no none.json with a scene block under {a.suite_runs} (re-run the suite)")

    head = ["street", "runs"] + [t for _, t in PROPERTIES] + ["none ATE", "full ATE", "ORB-SLAM2 ATE"]
    print("| " + " | ".join(head) + " |")
    print("|" + "---|" * len(head))
    for name in sorted({r["street"] for r in rows}):
        rs = [r for r in rows if r["street"] == name]
        med = lambda k: statistics.median([r[k] for r in rs if r[k] is not None]) if any(r[k] is not None for r in rs) else None
        cells = [name if name != DRIVE else "the drive", len(rs), fmt(med("close_points_median")), fmt(med("close_points_min")),
                 fmt(med("far_share"), True), fmt(med("mover_share"), True), fmt(med("none")), fmt(med("full")),
                 fmt(med("orbslam2"))]
        print("| " + " | ".join(str(c) for c in cells) + " |")
    print()
    print("| Spearman rank correlation over the runs | " + " | ".join(t for _, t in PROPERTIES) + " |")
    print("|---|" + "---|" * len(PROPERTIES))
    for target, label in [("none", "none's ATE"), ("full", "full's ATE"), ("orbslam2", "ORB-SLAM2's ATE")]:
        cells = []
        for k, _ in PROPERTIES:
            rho, n = spearman([r[k] for r in rows], [r[target] for r in rows])
            cells.append(f"{rho:+.2f} (n {n})" if rho is not None else "-")
        print(f"| {label} | " + " | ".join(cells) + " |")
    if a.json:
        write_json(a.json, rows, indent=2)


if __name__ == "__main__":
    main()
