#!/usr/bin/env python3
"""The belief stage against the suite's own runs (docs/belief.md).

    python3 scripts/belief_table.py [--runs docs/data/belief] [--suite docs/data/suite] [--json OUT]

For each scenario of the suite (and the real drive over its start frames) prints the median
(min-max) ATE of the suite's none, oracle, boxdrop and full and of every belief variant found in
RUNS/NAME/REPLICATE/VARIANT.json (scripts/measure_belief.sh), how many replicates the variant
beats full on, and the median live F1 over observable candidates and static-point loss (the share
of static in-box points refused) of full and of each variant. "full" is what the suite last ran:
since session 19 the belief is on in it at its defaults, so a variant is compared with the shipped
pipeline, not with the single-frame one (docs/data/belief/ was made when full had no belief; the
single-frame pipeline is scripts/measure_belief.sh's single_frame variant, `run --no-belief`).
"""
import argparse
import json
import os
import statistics
import sys

SUITE_MODES = ["none", "oracle", "boxdrop", "full"]


def load(path):
    try:
        with open(path) as f:
            return json.load(f)
    except (OSError, json.JSONDecodeError):
        return None


def street_dirs(root):
    """The street folders (a scenario, or the drive) of a runs folder, sorted by name."""
    return sorted(n for n in os.listdir(root) if os.path.isdir(os.path.join(root, n)))


def write_json(path, obj, indent=1):
    """Writes obj to path through a temporary file renamed over it (a reader never sees half)."""
    tmp = path + ".tmp"
    with open(tmp, "w") as f:
        json.dump(obj, f, indent=indent)
    os.replace(tmp, path)


def loss(j):
    b = j.get("live_labels", {}).get("in_box")
    if not b:
        return None
    statics = b["fp"] + b["tn"]
    return b["fp"] / statics if statics else 0.0


def f1(j):
    o = j.get("live_labels", {}).get("observable")
    return o["f1"] if o else None


def spread(values):
    v = [x for x in values if x is not None]
    if not v:
        return "-"
    return f"{statistics.median(v):.3f} ({min(v):.3f}-{max(v):.3f})"


def med(values, pct=False):
    v = [x for x in values if x is not None]
    if not v:
        return "-"
    m = statistics.median(v)
    return f"{100 * m:.1f} %" if pct else f"{m:.3f}"


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--runs", default="docs/data/belief")
    ap.add_argument("--suite", default="docs/data/suite")
    ap.add_argument("--json", help="write the table's numbers here")
    ap.add_argument("--variants", help="comma-separated: only these variants (default: every one found)")
    a = ap.parse_args()
    if not os.path.isdir(a.runs):
        sys.exit(f"belief_table.py: no runs in {a.runs} (scripts/measure_belief.sh)")
    names = street_dirs(a.runs)
    variants = sorted({os.path.splitext(f)[0] for n in names for r in os.listdir(os.path.join(a.runs, n))
                       for f in os.listdir(os.path.join(a.runs, n, r)) if f.endswith(".json")})
    if a.variants:
        variants = [v for v in a.variants.split(",") if v in variants]
    head = ["street"] + SUITE_MODES + variants + [f"{v} < full" for v in variants]
    head += ["full F1"] + [f"{v} F1" for v in variants] + ["full loss"] + [f"{v} loss" for v in variants]
    print("| " + " | ".join(head) + " |")
    print("|" + "---|" * len(head))
    out = {}
    for n in names:
        reps = sorted(os.listdir(os.path.join(a.runs, n)), key=int)
        suite = {m: [load(os.path.join(a.suite, n, r, m + ".json")) for r in reps] for m in SUITE_MODES}
        mine = {v: [load(os.path.join(a.runs, n, r, v + ".json")) for r in reps] for v in variants}
        ate = lambda js: [j["ate_rmse_m"] if j else None for j in js]
        row = [n] + [spread(ate(suite[m])) for m in SUITE_MODES] + [spread(ate(mine[v])) for v in variants]
        full = ate(suite["full"])
        for v in variants:
            pairs = [(x, y) for x, y in zip(ate(mine[v]), full) if x is not None and y is not None]
            row.append(f"{sum(x < y for x, y in pairs)} of {len(pairs)}")
        row += [med([f1(j) if j else None for j in suite["full"]], True)]
        row += [med([f1(j) if j else None for j in mine[v]], True) for v in variants]
        row += [med([loss(j) if j else None for j in suite["full"]], True)]
        row += [med([loss(j) if j else None for j in mine[v]], True) for v in variants]
        print("| " + " | ".join(row) + " |")
        out[n] = {"replicates": reps,
                  "ate": {**{m: ate(suite[m]) for m in SUITE_MODES}, **{v: ate(mine[v]) for v in variants}},
                  "f1": {**{"full": [f1(j) if j else None for j in suite["full"]]},
                         **{v: [f1(j) if j else None for j in mine[v]] for v in variants}},
                  "static_point_loss": {**{"full": [loss(j) if j else None for j in suite["full"]]},
                                        **{v: [loss(j) if j else None for j in mine[v]] for v in variants}}}
    if a.json:
        write_json(a.json, out)


if __name__ == "__main__":
    main()
