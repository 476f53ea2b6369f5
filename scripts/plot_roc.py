#!/usr/bin/python3
"""Draws the ROC curves written by `mlpslam classify-eval --roc CSV` into a PNG.

    /usr/bin/python3 scripts/plot_roc.py roc.csv roc.png [--title TEXT]

The CSV has columns method, threshold, fpr, tpr (one row per point of each method's curve).
Each method's curve is drawn with its area under the curve in the legend.
"""
import argparse
import csv
import sys
from collections import OrderedDict

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("roc_csv")
    ap.add_argument("png")
    ap.add_argument("--title", default="ROC on the test split (dynamic positive)")
    args = ap.parse_args()
    curves = OrderedDict()
    with open(args.roc_csv, newline="") as f:
        reader = csv.DictReader(f)
        for name in ("method", "fpr", "tpr"):
            if name not in (reader.fieldnames or []):
                sys.exit("error: %s: no column '%s'" % (args.roc_csv, name))
        for r in reader:
            curves.setdefault(r["method"], ([], []))
            curves[r["method"]][0].append(float(r["fpr"]))
            curves[r["method"]][1].append(float(r["tpr"]))
    if not curves:
        sys.exit("error: %s: no ROC points" % args.roc_csv)
    fig, ax = plt.subplots(figsize=(5.5, 5.0), dpi=120)
    for name, (fpr, tpr) in curves.items():
        auc = sum((fpr[k] - fpr[k - 1]) * (tpr[k] + tpr[k - 1]) * 0.5 for k in range(1, len(fpr)))
        ax.plot(fpr, tpr, label="%s (AUC %.3f)" % (name, auc), linewidth=1.5)
    ax.plot([0, 1], [0, 1], color="grey", linestyle=":", linewidth=1)
    ax.set_xlabel("false positive rate")
    ax.set_ylabel("true positive rate")
    ax.set_xlim(0, 1)
    ax.set_ylim(0, 1)
    ax.set_title(args.title, fontsize=10)
    ax.legend(loc="lower right", fontsize=8)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(args.png)
    return 0


if __name__ == "__main__":
    sys.exit(main())
