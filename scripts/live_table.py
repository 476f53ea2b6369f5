#!/usr/bin/env python3
"""The live table of issue 19: `full` per street of the suite, with ideal boxes and with the
detector stand-in's, now and before, beside `none` and `boxdrop`: the median (min-max) ATE over
the seeds or the drive's starts (with noisy boxes the drive pools its starts x detector seeds),
the median live F1 over the observable candidates and the static-point loss, and noisy / ideal
(the median of the paired ratios over the seeds at detector seed 1).

    python3 scripts/live_table.py [--suite docs/data/suite] [--noisy docs/data/live_noisy]
        [--before DIR] [--json OUT]

SUITE/NAME/REP/{none,boxdrop,full}.json are the suite's runs (ideal boxes); NOISY/NAME/REP/
full_noisy.json (detector seed 1) and, on the drive, full_noisy_seed{2,3}.json and
boxdrop_noisy[_seedS].json are scripts/measure_variants.sh runs with `--detector noisy`
(docs/results.md gives the commands); BEFORE, when given, is another suite folder whose full.json
are the runs to compare with (e.g. `git archive 4cf46c3 docs/data/suite | tar -x -C build/s18`).
"""
import argparse
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from belief_table import f1, load, loss, med, spread, street_dirs, write_json  # noqa: E402  (one reader of run JSONs)

DRIVE = "2011_09_26_drive_0001_sync"


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--suite", default="docs/data/suite")
    ap.add_argument("--noisy", default="docs/data/live_noisy")
    ap.add_argument("--before", help="a suite folder whose full.json are the runs before")
    ap.add_argument("--json", help="write the numbers here")
    a = ap.parse_args()
    if not os.path.isdir(a.noisy):
        sys.exit(f"live_table.py: no noisy runs in {a.noisy} (docs/results.md, the live table, gives the commands)")
    names = street_dirs(a.noisy)
    names = [n for n in names if n != DRIVE] + ([DRIVE] if DRIVE in names else [])
    head = ["street", "none", "boxdrop (noisy on the drive)"]
    if a.before:
        head += ["full before", "F1 before", "loss before"]
    head += ["full, ideal", "full, noisy", "noisy / ideal", "live F1: ideal / noisy", "static-point loss: ideal / noisy"]
    print("| " + " | ".join(head) + " |")
    print("|" + "---|" * len(head))
    out = {}
    for n in names:
        reps = sorted((r for r in os.listdir(os.path.join(a.noisy, n)) if r.isdigit()), key=int)
        seeds = ["", "_seed2", "_seed3"] if n == DRIVE else [""]

        def runs(root, variant, all_seeds=False):
            return [load(os.path.join(root, n, r, variant + s + ".json")) for r in reps for s in (seeds if all_seeds else [""])]
        none, ideal = runs(a.suite, "none"), runs(a.suite, "full")
        noisy = runs(a.noisy, "full_noisy", True)
        boxdrop = runs(a.noisy, "boxdrop_noisy", True) if n == DRIVE else runs(a.suite, "boxdrop")
        ate = lambda js: [j["ate_rmse_m"] if j else None for j in js]  # noqa: E731
        seed1 = runs(a.noisy, "full_noisy")
        ratios = [x["ate_rmse_m"] / y["ate_rmse_m"] for x, y in zip(seed1, ideal) if x and y and y["ate_rmse_m"] > 0]
        row = [n if n != DRIVE else "the drive (noisy: starts x 3 detector seeds)", spread(ate(none)), spread(ate(boxdrop))]
        if a.before:
            before = runs(a.before, "full")
            row += [spread(ate(before)), med([f1(j) for j in before if j], True), med([loss(j) for j in before if j], True)]
        row += [spread(ate(ideal)), spread(ate(noisy)), med(ratios) + " x" if ratios else "-",
                med([f1(j) for j in ideal if j], True) + " / " + med([f1(j) for j in noisy if j], True),
                med([loss(j) for j in ideal if j], True) + " / " + med([loss(j) for j in noisy if j], True)]
        print("| " + " | ".join(row) + " |")
        out[n] = {"none": ate(none), "boxdrop": ate(boxdrop), "full_ideal": ate(ideal), "full_noisy": ate(noisy),
                  "noisy_over_ideal": ratios, "f1_ideal": [f1(j) for j in ideal if j], "f1_noisy": [f1(j) for j in noisy if j],
                  "loss_ideal": [loss(j) for j in ideal if j], "loss_noisy": [loss(j) for j in noisy if j]}
    if a.json:
        write_json(a.json, out)


if __name__ == "__main__":
    main()
