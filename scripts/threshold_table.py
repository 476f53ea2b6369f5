#!/usr/bin/env python3
"""A threshold of `full` chosen for the pose on the training streets: the default model's decision
threshold (scripts/choose_threshold.sh) or the belief's (scripts/choose_threshold.sh --belief).

    python3 scripts/threshold_table.py [--runs build/threshold/runs]
        [--suite build/suite/threshold_training] [--prefix t] [--pair-with t0.5]
        [--admissible-from T] [--json OUT]

RUNS/NAME/SEED/PREFIXT.json are `full` at threshold T on the training streets (PREFIX t: the
model's decision threshold; b: the belief's), RUNS/NAME/SEED/PAIR.json the run every variant is
paired against (a threshold variant, or another run such as `off`, the belief switched off, which
then competes as a row of its own); the suite's own `none` runs (SUITE/NAME/SEED/none.json) are
the reference. For each variant: the median over every street and seed of the paired ratio
ATE(variant) / ATE(none), the same per scenario, the runs on which it is lower than PAIR, the
median live F1 over observable candidates and the static-point loss.

The choice, in two steps (session 19: the lowest median alone had picked the seeds' noise; the
neighbouring thresholds' medians differed by 0.001-0.11 while the runs told none of them apart
from the lowest):
  1. pose: the variant with the lowest median ratio is the best; a variant is worse than it when
     a one-sided paired sign test over the runs says so (p < ALPHA, 0.05: the best lower on at
     least 19 of 27 runs without ties). The others are tied with it on the pose.
  2. labels, as a detector's operating point is set: a budget of static points lost (issue 19's
     bar, LOSS_BUDGET: a median static-point loss of at most 3 %), and within it the most movers
     caught. Among the tied variants within the budget, the highest median live F1; when none is
     within it, the lowest static-point loss. Further ties: the lower median ratio, then the one
     nearer PAIR's threshold (PAIR itself first).
Step 1 is a weak filter: with 27 runs a variant is out only when the best is lower on 19 or more,
the test counts runs and not by how much, and the best is picked on the same runs it is then
tested against (uncorrected). It says that no tied setting is clearly worse, not that they are
equal. Every variant needs every run: a missing or unreadable run JSON (a crash, a run not done)
stops the table with its path, so no variant is scored on the runs that happened to survive.
"""
import argparse
import math
import os
import statistics
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from belief_table import f1, load, loss, street_dirs, write_json  # noqa: E402  (one reader of run JSONs)


def median(values):
    v = [x for x in values if x is not None]
    return statistics.median(v) if v else None


ALPHA = 0.05
LOSS_BUDGET = 0.03


def sign_test(wins, losses):
    """One-sided paired sign test: P(at least `wins` of wins + losses untied pairs | p = 1/2)."""
    n = wins + losses
    return sum(math.comb(n, i) for i in range(wins, n + 1)) / 2 ** n if n else 1.0


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--runs", default="build/threshold/runs")
    ap.add_argument("--suite", default="build/suite/threshold_training")
    ap.add_argument("--prefix", default="t", help="variant names: PREFIX then the threshold (a comma list: several families)")
    ap.add_argument("--pair-with", default="t0.5", help="the variant (or other run) every variant is paired against")
    ap.add_argument("--admissible-from", type=float, default=None,
                    help="variants of a lower threshold are shown but take no part in the choice (the belief: "
                         "below 0 a point seen once no longer gets its single-frame decision)")
    ap.add_argument("--json", help="write the table and the choice here")
    a = ap.parse_args()
    prefixes = a.prefix.split(",")

    def threshold_of(v):
        for pre in prefixes:
            if v.startswith(pre):
                try:
                    return float(v[len(pre):])
                except ValueError:
                    pass
        return None

    if not os.path.isdir(a.runs):
        sys.exit(f"threshold_table.py: no runs in {a.runs} (scripts/choose_threshold.sh)")
    names = street_dirs(a.runs)
    runs = []  # (name, seed)
    for n in names:
        runs += [(n, s) for s in sorted(os.listdir(os.path.join(a.runs, n)), key=int)]
    variants = sorted({f[:-5] for n, s in runs for f in os.listdir(os.path.join(a.runs, n, s))
                       if f.endswith(".json") and threshold_of(f[:-5]) is not None},
                      key=lambda v: (prefixes.index(next(p for p in prefixes if v.startswith(p))), threshold_of(v)))
    pair = a.pair_with
    if not all(os.path.isfile(os.path.join(a.runs, n, s, pair + ".json")) for n, s in runs):
        sys.exit(f"threshold_table.py: not every street has {pair}.json in {a.runs} to pair against")
    if pair not in variants:
        variants.insert(0, pair)
    def ate_of(path):
        j = load(path)
        x = j.get("ate_rmse_m") if isinstance(j, dict) else None
        if not isinstance(x, (int, float)) or not math.isfinite(x) or x <= 0:
            sys.exit(f"threshold_table.py: {path}: missing, unreadable or without a finite positive ate_rmse_m "
                     "(every variant needs every run: run scripts/choose_threshold.sh again)")
        return j

    none = {r: ate_of(os.path.join(a.suite, r[0], r[1], "none.json")) for r in runs}
    table = {}
    for v in variants:
        js = {r: ate_of(os.path.join(a.runs, r[0], r[1], v + ".json")) for r in runs}
        ratio = {r: js[r]["ate_rmse_m"] / none[r]["ate_rmse_m"] for r in runs}
        table[v] = {"threshold": threshold_of(v), "runs": len(ratio),
                    "ratio_to_none": {f"{n}/{s}": x for (n, s), x in ratio.items()},
                    "median_ratio": median(list(ratio.values())),
                    "per_scenario": {n: median([x for (m, _), x in ratio.items() if m == n]) for n in names},
                    "ate_rmse_m": {f"{n}/{s}": js[(n, s)]["ate_rmse_m"] for (n, s) in runs if js[(n, s)]},
                    "f1": median([f1(j) for j in js.values() if j]),
                    "static_point_loss": median([loss(j) for j in js.values() if j])}
    base = table[pair]["ate_rmse_m"]
    for v in variants:
        mine = table[v]["ate_rmse_m"]
        table[v]["lower_than_" + pair] = sum(mine[k] < base[k] for k in mine if k in base)
    pair_t = threshold_of(pair) or 0.0

    def distance(v):  # ties: PAIR first, then the threshold nearest PAIR's (0 when PAIR has none)
        return 0.0 if v == pair else 1.0 + abs(table[v]["threshold"] - pair_t)
    def admissible(v):
        t = table[v]["threshold"]
        return a.admissible_from is None or t is None or t >= a.admissible_from
    candidates = [v for v in variants if admissible(v)]
    if not candidates:
        sys.exit(f"threshold_table.py: no variant at a threshold of at least {a.admissible_from} in {a.runs}")
    best = min(candidates, key=lambda v: (table[v]["median_ratio"], distance(v)))
    bate = table[best]["ate_rmse_m"]
    for v in variants:  # step 1: is v's pose worse than the best's, by the runs?
        mine = table[v]["ate_rmse_m"]
        keys = [k for k in mine if k in bate]
        wins, losses = sum(bate[k] < mine[k] for k in keys), sum(bate[k] > mine[k] for k in keys)
        table[v]["best_lower"] = wins
        table[v]["best_higher"] = losses
        table[v]["sign_test_p"] = 1.0 if v == best else sign_test(wins, losses)
        table[v]["worse_than_best"] = table[v]["sign_test_p"] < ALPHA
    tied = [v for v in candidates if not table[v]["worse_than_best"]]

    def loss_of(v):
        x = table[v]["static_point_loss"]
        return x if x is not None else float("inf")
    within = [v for v in tied if loss_of(v) <= LOSS_BUDGET]
    if within:  # step 2: the most movers caught within the budget
        choice = min(within, key=lambda v: (-(table[v]["f1"] or 0.0), table[v]["median_ratio"], distance(v)))
    else:
        choice = min(tied, key=lambda v: (loss_of(v), table[v]["median_ratio"], distance(v)))
    head = (["threshold", "runs", "median ATE / none", f"lower than {pair}", f"best ({best}) lower / higher, p"]
            + names + ["live F1", "static-point loss"])
    print("| " + " | ".join(head) + " |")
    print("|" + "---|" * len(head))
    for v in variants:
        t = table[v]
        name = (v[:-len(f"{t['threshold']:g}")] if len(prefixes) > 1 else "") + f"{t['threshold']:.2f}" if t["threshold"] is not None else v
        row = [name + (" (chosen)" if v == choice else ""), str(t["runs"]), f"{t['median_ratio']:.3f}",
               f"{t['lower_than_' + pair]} of {t['runs']}",
               "-" if v == best else f"{t['best_lower']} / {t['best_higher']}, {t['sign_test_p']:.3f}"
               + (" (worse)" if t["worse_than_best"] else "") + ("" if admissible(v) else " (not admissible)")]
        row += [f"{t['per_scenario'][n]:.3f}" if t["per_scenario"][n] is not None else "-" for n in names]
        row += [f"{100 * t['f1']:.1f} %" if t["f1"] is not None else "-",
                f"{100 * t['static_point_loss']:.1f} %" if t["static_point_loss"] is not None else "-"]
        print("| " + " | ".join(row) + " |")
    print(f"\nbest pose: {best}; tied with it (sign test p >= {ALPHA}): {', '.join(tied)}; within the "
          f"static-point loss budget ({100 * LOSS_BUDGET:.0f} %): {', '.join(within) or 'none'}; chosen: {choice}")
    if a.json:
        write_json(a.json, {"choice": table[choice]["threshold"], "chosen_variant": choice, "paired_with": pair,
                            "best_pose": best, "tied_with_best": tied, "alpha": ALPHA,
                            "loss_budget": LOSS_BUDGET, "within_budget": within, "admissible_from": a.admissible_from,
                            "rule": "among the variants a one-sided paired sign test cannot tell from the lowest median "
                                    "ATE / none, the highest median live F1 of those whose median static-point loss "
                                    "is within the budget (none within it: the lowest loss)",
                            "thresholds": table})


if __name__ == "__main__":
    main()
