#!/usr/bin/env python3
"""This library's tracker against ORB-SLAM2 untouched on the suite's own sequences (issue 22's target).

    python3 scripts/orbslam2_suite_table.py [--orbslam2 docs/data/orbslam2] [--suite-runs docs/data/suite] [--json OUT]

For each scenario, over the seeds where ORB-SLAM2 ran (ORBSLAM2/NAME_sS_fF/unmodified/RUN/run.json,
scripts/orbslam2_suite.sh; a seed with several runs counts with its median): ORB-SLAM2's median
(min-max over seeds), this library's none and full on the same seeds (SUITE/NAME/S/MODE.json), the
ratios of the medians and whether none's is within 1.25 x ORB-SLAM2's. The real drive: ORB-SLAM2's
runs from frame 0 against none and full over the suite's start frames.

Then, where ORB-SLAM2 ran with the oracle (and boxdrop) filters inside it on a scenario's seeds
(`scripts/orbslam2_suite.sh --modes "oracle boxdrop"`), the suite's purposes (SUITE_FILE:
movers-hurt, none >= 1.5 x oracle; boxes-hurt, boxdrop >= 1.3 x oracle) checked on ORB-SLAM2
(unmodified standing for none) beside this library's.
"""
import argparse
import json
import os
import re
import statistics
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from belief_table import load, spread, write_json  # noqa: E402

TARGET = 1.25
PURPOSES = {"movers-hurt": ("unmodified", "none", 1.5), "boxes-hurt": ("boxdrop", "boxdrop", 1.3)}
SEQUENCE = re.compile(r"^(?P<name>[a-z]+)_s(?P<seed>\d+)_f(?P<frames>\d+)$")


def orbslam2_runs(folder, mode="unmodified"):
    """ATE of every MODE run under FOLDER/MODE/RUN/run.json (runs without one left out)."""
    base = os.path.join(folder, mode)
    if not os.path.isdir(base):
        return []
    out = []
    for r in sorted(os.listdir(base)):
        j = load(os.path.join(base, r, "run.json"))
        if j and j.get("ate_rmse_m") is not None:
            out.append(j["ate_rmse_m"])
    return out


def ate(path):
    j = load(path)
    return j["ate_rmse_m"] if j and j.get("ate_rmse_m") is not None else None


def row(name, seeds, orb, none, full, ratio_ok):
    m = lambda v: statistics.median(v) if v else None
    mo, mn, mf = m(orb), m([x for x in none if x is not None]), m([x for x in full if x is not None])
    rn = mn / mo if mo and mn is not None else None
    rf = mf / mo if mo and mf is not None else None
    cells = [name, seeds, spread(orb), spread(none), f"{rn:.2f}" if rn else "-", spread(full), f"{rf:.2f}" if rf else "-",
             ("yes" if rn <= TARGET else "**no**") if ratio_ok and rn else "-"]
    print("| " + " | ".join(str(c) for c in cells) + " |")
    return {"seeds": seeds, "orbslam2": orb, "none": none, "full": full, "none_over_orbslam2": rn, "full_over_orbslam2": rf}


def purpose_table(a, out):
    """The suite's purposes checked on ORB-SLAM2 where its oracle runs exist (see the docstring)."""
    purposes = {}
    if os.path.isfile(a.suite_file):
        with open(a.suite_file) as f:
            for line in f:
                w = line.split("#")[0].split()
                if len(w) >= 5 and w[0] == "scenario" and w[4] in PURPOSES:
                    purposes[w[1]] = (w[4], int(w[3]))
    rows = []
    for name, (purpose, frames) in sorted(purposes.items()):
        orb_mode, ours_mode, ratio = PURPOSES[purpose]
        seeds = []
        for d in sorted(os.listdir(a.orbslam2)):
            g = SEQUENCE.match(d)
            if g and g["name"] == name and int(g["frames"]) == frames:
                seeds.append(int(g["seed"]))
        per = {m: {} for m in (orb_mode, "oracle")}
        for k in seeds:
            for m in per:
                runs = orbslam2_runs(os.path.join(a.orbslam2, f"{name}_s{k}_f{frames}"), m)
                if runs:
                    per[m][k] = statistics.median(runs)
        both = sorted(set(per[orb_mode]) & set(per["oracle"]))
        if not both:
            continue
        hurt = statistics.median([per[orb_mode][k] for k in both])
        oracle = statistics.median([per["oracle"][k] for k in both])
        ours_hurt = [ate(os.path.join(a.suite_runs, name, str(k), ours_mode + ".json")) for k in both]
        ours_oracle = [ate(os.path.join(a.suite_runs, name, str(k), "oracle.json")) for k in both]
        mh = statistics.median([x for x in ours_hurt if x is not None]) if any(x is not None for x in ours_hurt) else None
        mo = statistics.median([x for x in ours_oracle if x is not None]) if any(x is not None for x in ours_oracle) else None
        rows.append([name, purpose, len(both), spread([per[orb_mode][k] for k in both]),
                     spread([per["oracle"][k] for k in both]), hurt / oracle, ratio,
                     mh / mo if mh is not None and mo else None])
        out.setdefault("purposes", {})[name] = {"purpose": purpose, "seeds": both,
                                                "orbslam2": {orb_mode: [per[orb_mode][k] for k in both],
                                                             "oracle": [per["oracle"][k] for k in both]},
                                                "orbslam2_ratio": hurt / oracle, "ours_ratio": rows[-1][-1]}
    if not rows:
        return
    print()
    print("| street | purpose | seeds | ORB-SLAM2 none or boxdrop | ORB-SLAM2 oracle | ratio on ORB-SLAM2 | holds | ratio here |")
    print("|---|---|---|---|---|---|---|---|")
    for name, purpose, n, hurt, oracle, r, need, ours in rows:
        print(f"| {name} | {purpose} (>= {need} x) | {n} | {hurt} | {oracle} | {r:.2f} | {'yes' if r >= need else '**no**'} | "
              + (f"{ours:.2f}" if ours is not None else "-") + " |")


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--orbslam2", default="docs/data/orbslam2")
    ap.add_argument("--suite-runs", default="docs/data/suite")
    ap.add_argument("--suite-file", default="data/suites/default.txt", help="the purposes of the scenarios")
    ap.add_argument("--json", help="write the table's numbers here")
    a = ap.parse_args()
    if not os.path.isdir(a.orbslam2):
        sys.exit(f"orbslam2_suite_table.py: no ORB-SLAM2 runs in {a.orbslam2} (scripts/orbslam2_suite.sh)")
    by_scenario = {}
    for d in sorted(os.listdir(a.orbslam2)):
        g = SEQUENCE.match(d)
        if not g:
            continue
        runs = orbslam2_runs(os.path.join(a.orbslam2, d))
        if runs:
            by_scenario.setdefault(g["name"], {})[int(g["seed"])] = statistics.median(runs)
    if not by_scenario:
        sys.exit(f"orbslam2_suite_table.py: no NAME_sS_fF/unmodified runs in {a.orbslam2}")
    print(f"| street | seeds | ORB-SLAM2 unmodified | none | none / ORB-SLAM2 | full | full / ORB-SLAM2 | none within {TARGET} x |")
    print("|---|---|---|---|---|---|---|---|")
    out = {}
    for name, seeds in sorted(by_scenario.items()):
        s = sorted(seeds)
        none = [ate(os.path.join(a.suite_runs, name, str(k), "none.json")) for k in s]
        full = [ate(os.path.join(a.suite_runs, name, str(k), "full.json")) for k in s]
        out[name] = row(name, len(s), [seeds[k] for k in s], none, full, True)
    drive = "2011_09_26_drive_0001_sync"
    orb = orbslam2_runs(os.path.join(a.orbslam2, drive))
    if orb and os.path.isdir(os.path.join(a.suite_runs, drive)):
        starts = sorted(os.listdir(os.path.join(a.suite_runs, drive)), key=int)
        none = [ate(os.path.join(a.suite_runs, drive, r, "none.json")) for r in starts]
        full = [ate(os.path.join(a.suite_runs, drive, r, "full.json")) for r in starts]
        out[drive] = row(f"the drive ({len(orb)} ORB-SLAM2 runs from frame 0; starts {starts[0]}-{starts[-1]})",
                         len(starts), orb, none, full, True)
    purpose_table(a, out)
    if a.json:
        write_json(a.json, out, indent=2)


if __name__ == "__main__":
    main()
