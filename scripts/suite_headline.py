#!/usr/bin/env python3
"""The evidence suite's headline table for docs/results.md, from the suite's summary JSON.

    python3 scripts/suite_headline.py [--summary docs/data/suite/summary.json]

`mlpslam suite report --json` (scripts/bench_suite.sh) writes the summary: every mode's ATE per
replicate, its median and range, and the live scores. This prints one Markdown row per scenario
and for the drive: the median (min-max) ATE of none, oracle, boxdrop and full, on how many
replicates full is below none and below boxdrop (the report's pairing by seed or start frame),
full's median live F1 over the observable candidates and its median static-point loss (issue 19's
two live scores), and the checks that passed. Nothing is computed that the report does not have;
the full report with every mode is docs/results_suite.md.
"""
import argparse
import json
import sys


def cell(mode):
    return f"{mode['median']:.3f} ({mode['min']:.3f}-{mode['max']:.3f})"


def below(entry, other):
    """The report's paired comparison of full against `other` (seeds or start frames)."""
    for p in entry["paired"]:
        if p["mode"] == "full" and p["other"] == other:
            return f"{p['wins']} of {p['paired']}"
    return "-"


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--summary", default="docs/data/suite/summary.json")
    args = ap.parse_args()
    try:
        with open(args.summary) as f:
            summary = json.load(f)
    except (OSError, json.JSONDecodeError) as e:
        sys.exit(f"suite_headline.py: cannot read {args.summary}: {e}")
    checks = {}
    for c in summary["checks"]:
        checks.setdefault(c["entry"], []).append(c)
    print("| scenario | purpose | none | oracle | boxdrop | full | full < none | full < boxdrop | "
          "full live F1 (observable) | full static-point loss | checks passed |")
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    totals = {}
    for entry in summary["entries"]:
        modes = {m["mode"]: m for m in entry["modes"]}
        missing = [m for m in ("none", "oracle", "boxdrop", "full") if m not in modes]
        if missing:
            sys.exit(f"suite_headline.py: {entry['name']} has no runs of {', '.join(missing)} in {args.summary}")
        full = modes["full"]
        f1 = "-" if full.get("observable_f1_median") is None else f"{100 * full['observable_f1_median']:.1f} %"
        loss = "-" if full.get("static_point_loss_median") is None else f"{100 * full['static_point_loss_median']:.1f} %"
        mine = checks.get(entry["name"], [])
        for c in mine:
            t = totals.setdefault(c["kind"], [0, 0])
            t[0] += c["passed"]
            t[1] += 1
        passed = f"{sum(c['passed'] for c in mine)} of {len(mine)}"
        name = entry["name"] if entry["kind"] == "scenario" else f"real drive {entry['name']}, starts"
        print(f"| {name} | {entry.get('purpose', '-')} | {cell(modes['none'])} | {cell(modes['oracle'])} | "
              f"{cell(modes['boxdrop'])} | {cell(full)} | {below(entry, 'none')} | "
              f"{below(entry, 'boxdrop')} | {f1} | {loss} | {passed} |")
    print()
    print("Checks: " + "; ".join(f"{kind} {p} of {n}" for kind, (p, n) in totals.items()))


if __name__ == "__main__":
    main()
