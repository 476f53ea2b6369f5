#!/usr/bin/python3
"""Draw the training curves CSV written by `mlpslam train` (epoch,lr,train_loss,val_loss,val_accuracy)
as a PNG: losses on the left axis, validation accuracy on the right (the paper's Figure 3).

  /usr/bin/python3 scripts/plot_training.py model.txt.curves.csv curves.png [--title TEXT]
"""
import argparse
import csv

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("curves")
    ap.add_argument("png")
    ap.add_argument("--title", default=None)
    a = ap.parse_args()
    cols = {k: [] for k in ("epoch", "lr", "train_loss", "val_loss", "val_accuracy")}
    with open(a.curves) as f:
        reader = csv.DictReader(f)
        missing = set(cols) - set(reader.fieldnames or [])
        if missing:
            raise SystemExit("%s: missing columns %s" % (a.curves, ", ".join(sorted(missing))))
        for row in reader:
            for k in cols:
                cols[k].append(float(row[k]))
    if not cols["epoch"]:
        raise SystemExit("%s: no epochs" % a.curves)
    fig, ax = plt.subplots(figsize=(7, 4.2), dpi=120)
    ax.plot(cols["epoch"], cols["train_loss"], label="train loss", color="tab:blue")
    ax.plot(cols["epoch"], cols["val_loss"], label="validation loss", color="tab:orange")
    ax.set_xlabel("epoch")
    ax.set_ylabel("cross-entropy")
    ax2 = ax.twinx()
    ax2.plot(cols["epoch"], [100 * v for v in cols["val_accuracy"]], label="validation accuracy", color="tab:green")
    ax2.set_ylabel("validation accuracy (%)")
    best = min(range(len(cols["val_loss"])), key=lambda i: cols["val_loss"][i])
    ax.axvline(cols["epoch"][best], color="grey", linestyle=":", linewidth=1)
    lines = ax.get_lines()[:2] + ax2.get_lines()
    ax.legend(lines, [l.get_label() for l in lines], loc="center right")
    ax.set_title(a.title or "MLP training (best validation loss at epoch %d)" % int(cols["epoch"][best]))
    fig.tight_layout()
    fig.savefig(a.png)
    print("wrote", a.png)


if __name__ == "__main__":
    main()
