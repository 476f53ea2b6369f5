#!/usr/bin/env python3
"""Variants of `mlpslam run` beside the suite's own runs, scenario by scenario.

    python3 scripts/variant_table.py --runs DIR [--suite docs/data/suite] [--json OUT] COLUMN ...

COLUMN is MODE (the suite's own run, SUITE/NAME/REPLICATE/MODE.json) or VARIANT=MODE (a run of
scripts/measure_variants.sh, RUNS/NAME/REPLICATE/VARIANT.json, compared with the suite's MODE).
For each scenario and the real drive (over its start frames) prints the median (min-max) ATE of
every column over the replicates that have all of them, and for each variant in how many replicates it is below its suite mode and the
median of the paired ratio variant / mode. The last row pools every simulated run. Example
(point fusion, docs/local_map.md):

    python3 scripts/variant_table.py --runs docs/data/fusion none none_fused=none full full_fused=full
"""
import argparse
import os
import statistics
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from belief_table import load, spread, street_dirs, write_json  # noqa: E402  (one reader of run JSONs)


def ate(path):
    j = load(path)
    return j["ate_rmse_m"] if j is not None and j.get("ate_rmse_m") is not None else None


def paired(ratios):
    """Wins (ratio below 1) out of the pairs, and the median ratio."""
    if not ratios:
        return "-"
    return f"{sum(x < 1 for x in ratios)} of {len(ratios)}, {statistics.median(ratios):.2f}"


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--runs", required=True)
    p.add_argument("--suite", default="docs/data/suite")
    p.add_argument("--json", help="write the medians and paired results as JSON here")
    p.add_argument("columns", nargs="+")
    a = p.parse_args()
    if not os.path.isdir(a.runs):
        sys.exit(f"variant_table.py: no runs in {a.runs} (scripts/measure_variants.sh)")
    columns = []  # (label, variant or None, suite mode)
    for c in a.columns:
        variant, _, mode = c.partition("=")
        columns.append((variant, variant, mode) if mode else (c, None, c))
    variants = [c for c in columns if c[1] is not None]
    names = street_dirs(a.runs)
    names.sort(key=lambda n: (n.startswith("2011"), n))
    head = [c[0] for c in columns] + [f"{v[0]} < {v[2]}, median ratio" for v in variants]
    print("| sequence | runs | " + " | ".join(head) + " |")
    print("|---" * (len(head) + 2) + "|")
    pooled = {c[0]: [] for c in columns}
    pooled_pairs = {v[0]: [] for v in variants}
    summary = {}
    for name in names:
        reps = sorted(os.listdir(os.path.join(a.runs, name)), key=lambda r: int(r) if r.isdigit() else r)
        values = {c[0]: [] for c in columns}
        pairs = {v[0]: [] for v in variants}
        for r in reps:
            got = {}
            for label, variant, mode in columns:
                path = (os.path.join(a.runs, name, r, f"{variant}.json") if variant
                        else os.path.join(a.suite, name, r, f"{mode}.json"))
                got[label] = ate(path)
            if any(v is None for v in got.values()):
                continue  # a replicate counts once every column has its run
            for label in got:
                values[label].append(got[label])
            for label, variant, mode in variants:
                base = got[mode] if mode in got else ate(os.path.join(a.suite, name, r, f"{mode}.json"))
                if base:
                    pairs[label].append(got[label] / base)
        simulated = not name.startswith("2011")
        if simulated:
            for c in pooled:
                pooled[c] += values[c]
            for v in pooled_pairs:
                pooled_pairs[v] += pairs[v]

        summary[name] = {c: (statistics.median(values[c]) if values[c] else None) for c in values}
        summary[name].update({f"{v}_ratio": (statistics.median(pairs[v]) if pairs[v] else None) for v in pairs})
        print(f"| {name} | {len(values[columns[0][0]])} | " + " | ".join(spread(values[c[0]]) for c in columns) + " | " +
              " | ".join(paired(pairs[v[0]]) for v in variants) + " |")
    runs = max((len(v) for v in pooled.values()), default=0)
    print(f"| every simulated run | {runs} | " + " | ".join(spread(pooled[c[0]]) for c in columns) + " | " +
          " | ".join(paired(pooled_pairs[v[0]]) for v in variants) + " |")
    summary["simulated"] = {c: (statistics.median(pooled[c]) if pooled[c] else None) for c in pooled}
    summary["simulated"].update(
        {f"{v}_ratio": (statistics.median(pooled_pairs[v]) if pooled_pairs[v] else None) for v in pooled_pairs})
    if a.json:
        write_json(a.json, summary)


if __name__ == "__main__":
    main()
