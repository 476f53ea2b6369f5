#!/usr/bin/env python3
"""Table and figure of scripts/measure_scaling.sh: per-frame time and memory of the local-map VO
against the sequence length and the feature count, from the runs' JSON (`mlpslam run --json`) and
per-frame CSV (`--frames-csv`). Prints the Markdown table; writes the figure (PNG)."""
import argparse
import csv
import json
import statistics
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def load(directory, name):
    with open(f"{directory}/{name}.json") as f:
        summary = json.load(f)
    with open(f"{directory}/{name}.csv") as f:
        frames = list(csv.DictReader(f))
    return summary, frames


def column(frames, key, first=1, last=None):
    return [float(r[key]) for r in frames[first:last]]


def median(values):
    return statistics.median(values) if values else float("nan")


def quantile(values, q):
    if not values:
        return float("nan")
    v = sorted(values)
    return v[min(len(v) - 1, int(q * (len(v) - 1) + 0.5))]


def map_mb(summary):
    """What the map itself held at the end (run --json local_map.memory), MB, or '-'."""
    m = summary.get("local_map", {}).get("memory")
    return f"{m['map_mb']:.0f}" if m else "-"


def main():
    p = argparse.ArgumentParser(description=__doc__)
    p.add_argument("--dir", required=True)
    p.add_argument("--suffix", default="")
    p.add_argument("--figure", required=True)
    p.add_argument("--lengths", nargs="+", type=int, required=True)
    p.add_argument("--features", nargs="+", type=int, required=True)
    a = p.parse_args()
    out = []
    out.append("| run | frames | features | keyframes | map points | peak RSS MB | map MB | latency ms median / p90 | "
               "tracking step ms | local BA ms per keyframe | wall s | ATE m |")
    out.append("|---|---|---|---|---|---|---|---|---|---|---|---|")
    runs = {}
    for kind, values in (("length", a.lengths), ("features", a.features)):
        for v in values:
            name = f"{kind}_{v}{a.suffix}"
            s, frames = load(a.dir, name)
            runs[name] = (s, frames)
            lat = column(frames, "latency_ms")
            lm = s.get("local_map", {})
            out.append(f"| {name} | {s['frames']} | {v if kind == 'features' else 2000} | "
                       f"{lm.get('keyframes', '-')} | {lm.get('map_points', '-')} | {s['peak_rss_mb']:.0f} | "
                       f"{map_mb(s)} | "
                       f"{median(lat):.1f} / {quantile(lat, 0.9):.1f} | {s['ms']['tracking']['median']:.1f} | "
                       f"{lm.get('local_ba_ms_per_keyframe', {}).get('median', float('nan')):.1f} | "
                       f"{s['wall_s']:.0f} | {s.get('ate_rmse_m', float('nan')):.3f} |")
    longest = f"length_{a.lengths[-1]}{a.suffix}"
    s, frames = runs[longest]
    n = len(frames)
    out.append("")
    if n >= 2500:
        early = column(frames, "total_ms", 500, 1500)
        late = column(frames, "total_ms", n - 1000, n)
        out.append(f"Longest run ({n} frames): per-frame time (tracking + inline local BA, `total`) over the last "
                   f"1,000 frames {statistics.mean(late):.1f} ms mean, {median(late):.1f} median, against frames "
                   f"500-1,500 {statistics.mean(early):.1f} mean, {median(early):.1f} median: "
                   f"{statistics.mean(late) / statistics.mean(early):.2f} x (mean), "
                   f"{median(late) / median(early):.2f} x (median).")
    quarters = [frames[int(q * (n - 1))] for q in (0.25, 0.5, 0.75, 1.0)]
    out.append("Keyframes after each quarter of the longest run: " +
               ", ".join(f"{int(r['keyframes'])} (frame {r['frame']})" for r in quarters) +
               "; map points: " + ", ".join(f"{int(r['map_points'])}" for r in quarters) + ".")
    print("\n".join(out))

    fig, ax = plt.subplots(2, 2, figsize=(12, 8))
    idx = [int(r["frame"]) for r in frames[1:]]
    def rolling(values, average, w=50):
        return [average(values[max(0, i - w):i + 1]) for i in range(len(values))]
    ax[0][0].plot(idx, rolling(column(frames, "tracking_ms"), median), label="tracking step (rolling median of 50)")
    ax[0][0].plot(idx, rolling(column(frames, "total_ms"), statistics.mean),
                  label="tracking + inline local BA (rolling mean of 50)")
    ax[0][0].set_xlabel("frame")
    ax[0][0].set_ylabel("ms")
    ax[0][0].set_title(f"per-frame time, {n} frames of the parked street")
    ax[0][0].legend()
    ax[0][1].plot(idx, column(frames, "keyframes"), color="tab:blue")
    ax[0][1].set_xlabel("frame")
    ax[0][1].set_ylabel("keyframes", color="tab:blue")
    twin = ax[0][1].twinx()
    twin.plot(idx, column(frames, "map_points"), color="tab:orange")
    twin.set_ylabel("good map points", color="tab:orange")
    ax[0][1].set_title("map size")
    lengths = [runs[f"length_{v}{a.suffix}"][0] for v in a.lengths]
    ax[1][0].plot(a.lengths, [r["peak_rss_mb"] for r in lengths], "o-", label="peak resident memory")
    if all(r.get("local_map", {}).get("memory") for r in lengths):
        ax[1][0].plot(a.lengths, [r["local_map"]["memory"]["map_mb"] for r in lengths], "s-",
                      label="the map (keyframes and points)")
    ax[1][0].legend()
    ax[1][0].set_xlabel("frames")
    ax[1][0].set_ylabel("MB")
    ax[1][0].set_title("memory against length")
    feats = [runs[f"features_{v}{a.suffix}"][0] for v in a.features]
    ax[1][1].plot(a.features, [r["ms"]["tracking"]["median"] for r in feats], "o-", label="tracking step, median")
    ax[1][1].plot(a.features, [r["local_map"]["local_ba_ms_per_keyframe"]["median"] for r in feats], "s-",
                  label="local BA per keyframe, median")
    ax[1][1].set_xlabel("ORB features per image")
    ax[1][1].set_ylabel("ms")
    ax[1][1].set_title(f"time against features ({feats[0]['frames']} frames)")
    ax[1][1].legend()
    fig.tight_layout()
    fig.savefig(a.figure, dpi=90)
    print(f"\nFigure: {a.figure}", file=sys.stderr)


if __name__ == "__main__":
    main()
