#!/usr/bin/env python3
"""The decision threshold of the default model chosen for the pose (scripts/choose_threshold.sh).

    python3 scripts/threshold_table.py [--runs build/threshold/runs]
        [--suite build/suite/threshold_training] [--json OUT]

RUNS/NAME/SEED/tT.json are `full` with the model at threshold T on the training streets; the
suite's own `none` runs (SUITE/NAME/SEED/none.json) are the reference. For each T: the median over
every street and seed of the paired ratio ATE(full at T) / ATE(none), the same per scenario, the
runs on which T is lower than T = 0.5, the median live F1 over observable candidates and the
static-point loss. The choice is the T with the lowest median ratio (ties: the one nearer 0.5).
"""
import argparse
import os
import statistics
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from belief_table import f1, load, loss, write_json  # noqa: E402  (one reader of run JSONs)


def median(values):
    v = [x for x in values if x is not None]
    return statistics.median(v) if v else None


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--runs", default="build/threshold/runs")
    ap.add_argument("--suite", default="build/suite/threshold_training")
    ap.add_argument("--json", help="write the table and the choice here")
    a = ap.parse_args()
    if not os.path.isdir(a.runs):
        sys.exit(f"threshold_table.py: no runs in {a.runs} (scripts/choose_threshold.sh)")
    names = sorted(n for n in os.listdir(a.runs) if os.path.isdir(os.path.join(a.runs, n)))
    runs = []  # (name, seed)
    for n in names:
        runs += [(n, s) for s in sorted(os.listdir(os.path.join(a.runs, n)), key=int)]
    variants = sorted({f[:-5] for n, s in runs for f in os.listdir(os.path.join(a.runs, n, s))
                       if f.startswith("t") and f.endswith(".json")}, key=lambda v: float(v[1:]))
    if "t0.5" not in variants:
        sys.exit("threshold_table.py: no t0.5 runs to pair against")
    none = {r: load(os.path.join(a.suite, r[0], r[1], "none.json")) for r in runs}
    table = {}
    for v in variants:
        js = {r: load(os.path.join(a.runs, r[0], r[1], v + ".json")) for r in runs}
        ratio = {r: js[r]["ate_rmse_m"] / none[r]["ate_rmse_m"] for r in runs if js[r] and none[r] and none[r]["ate_rmse_m"] > 0}
        table[v] = {"threshold": float(v[1:]), "runs": len(ratio),
                    "ratio_to_none": {f"{n}/{s}": x for (n, s), x in ratio.items()},
                    "median_ratio": median(list(ratio.values())),
                    "per_scenario": {n: median([x for (m, _), x in ratio.items() if m == n]) for n in names},
                    "ate_rmse_m": {f"{n}/{s}": js[(n, s)]["ate_rmse_m"] for (n, s) in runs if js[(n, s)]},
                    "f1": median([f1(j) for j in js.values() if j]),
                    "static_point_loss": median([loss(j) for j in js.values() if j])}
    base = table["t0.5"]["ate_rmse_m"]
    for v in variants:
        mine = table[v]["ate_rmse_m"]
        table[v]["lower_than_t0.5"] = sum(mine[k] < base[k] for k in mine if k in base)
    choice = min(variants, key=lambda v: (table[v]["median_ratio"], abs(table[v]["threshold"] - 0.5)))
    head = ["threshold", "runs", "median ATE / none", "lower than t = 0.5"] + names + ["live F1", "static-point loss"]
    print("| " + " | ".join(head) + " |")
    print("|" + "---|" * len(head))
    for v in variants:
        t = table[v]
        row = [f"{t['threshold']:.2f}" + (" (chosen)" if v == choice else ""), str(t["runs"]), f"{t['median_ratio']:.3f}",
               f"{t['lower_than_t0.5']} of {t['runs']}"]
        row += [f"{t['per_scenario'][n]:.3f}" if t["per_scenario"][n] is not None else "-" for n in names]
        row += [f"{100 * t['f1']:.1f} %" if t["f1"] is not None else "-",
                f"{100 * t['static_point_loss']:.1f} %" if t["static_point_loss"] is not None else "-"]
        print("| " + " | ".join(row) + " |")
    print(f"\nchosen threshold: {table[choice]['threshold']}")
    if a.json:
        write_json(a.json, {"choice": table[choice]["threshold"], "thresholds": table})


if __name__ == "__main__":
    main()
