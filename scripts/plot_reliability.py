#!/usr/bin/python3
"""Draws the reliability diagram written by `mlpslam calibrate --report JSON` into a PNG.

    /usr/bin/python3 scripts/plot_reliability.py report.json reliability.png [--title TEXT]

The JSON holds, for the parts "validation" and "test", the calibration "before" (the model as
given) and "after" (with the fitted temperature): per bin of predicted p(dynamic) its count,
mean predicted p and observed dynamic fraction, and the part's ECE, NLL and Brier score. The top
panel draws observed against predicted for each part before and after (the diagonal is perfect
calibration), the bottom one how many points fall in each bin.
"""
import argparse
import json
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

STYLE = {  # (part, when) -> colour, line style, marker
    ("validation", "before"): ("tab:red", ":", "o"),
    ("validation", "after"): ("tab:blue", ":", "o"),
    ("test", "before"): ("tab:red", "-", "s"),
    ("test", "after"): ("tab:blue", "-", "s"),
}


def curve(stats):
    """(mean predicted, observed) of the non-empty bins."""
    pts = [(b["mean_predicted"], b["observed_dynamic"]) for b in stats["bins"] if b["count"] > 0]
    return [p for p, _ in pts], [o for _, o in pts]


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("report_json")
    ap.add_argument("png")
    ap.add_argument("--title", default=None)
    args = ap.parse_args()
    with open(args.report_json) as f:
        report = json.load(f)
    for part in ("validation", "test"):
        for when in ("before", "after"):
            if part not in report or when not in report[part] or "bins" not in report[part][when]:
                sys.exit("error: %s: no %s.%s.bins (not written by mlpslam calibrate --report?)"
                         % (args.report_json, part, when))
    fig, (ax, hist) = plt.subplots(2, 1, figsize=(5.5, 6.6), dpi=120, sharex=True,
                                   gridspec_kw={"height_ratios": [3, 1]})
    ax.plot([0, 1], [0, 1], color="grey", linestyle="--", linewidth=1, label="perfectly calibrated")
    for (part, when), (colour, style, marker) in STYLE.items():
        s = report[part][when]
        x, y = curve(s)
        ax.plot(x, y, color=colour, linestyle=style, marker=marker, markersize=4, linewidth=1.5,
                label="%s, T = %.3f (%d pts): ECE %.3f, NLL %.3f, Brier %.3f"
                % (part, s["temperature"], s["count"], s["ece"], s["nll"], s["brier"]))
    ax.set_ylabel("observed fraction dynamic")
    ax.set_xlim(0, 1)
    ax.set_ylim(0, 1)
    title = args.title or "Reliability of p(dynamic): %s" % report.get("model", "")
    ax.set_title(title, fontsize=9)
    ax.legend(loc="upper left", fontsize=6.5)
    ax.grid(alpha=0.3)
    bins = report["test"]["before"]["bins"]
    width = (bins[0]["upper"] - bins[0]["lower"]) * 0.4
    for k, when in enumerate(("before", "after")):
        b = report["test"][when]["bins"]
        hist.bar([0.5 * (x["lower"] + x["upper"]) + (k - 0.5) * width for x in b], [x["count"] for x in b],
                 width=width, color=STYLE[("test", when)][0], alpha=0.7, label="test, %s" % when)
    hist.set_xlabel("predicted p(dynamic) (bin)")
    hist.set_ylabel("points")
    hist.legend(loc="upper center", fontsize=7)
    hist.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(args.png)
    return 0


if __name__ == "__main__":
    sys.exit(main())
