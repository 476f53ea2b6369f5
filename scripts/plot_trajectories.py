#!/usr/bin/python3
"""Draw trajectories (KITTI pose files, camera-to-world) from above, each aligned to the ground
truth by a rigid (SE(3)) Umeyama fit on the positions, as `mlpslam eval` aligns them, and write a PNG.

  /usr/bin/python3 scripts/plot_trajectories.py --gt GT.txt --out plot.png NAME=EST.txt [NAME=EST.txt ...]
      [--title TEXT]

Left: x (right) against z (forward) of the first camera's frame; right: each estimate's position
error after the alignment, frame by frame.
"""
import argparse
import os
import tempfile

import numpy as np
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402


def read_kitti(path):
    rows = []
    with open(path) as f:
        for n, line in enumerate(f, 1):
            if not line.strip():
                continue
            v = line.split()
            if len(v) != 12:
                raise SystemExit("%s:%d: expected 12 numbers, got %d" % (path, n, len(v)))
            rows.append([float(x) for x in v])
    if not rows:
        raise SystemExit("%s: no poses" % path)
    return np.array(rows).reshape(-1, 3, 4)


def align_se3(source, target):
    """R, t minimising sum |target - (R source + t)|^2 (Umeyama without scale)."""
    ms, mt = source.mean(0), target.mean(0)
    cov = (target - mt).T @ (source - ms) / len(source)
    u, _, vt = np.linalg.svd(cov)
    s = np.eye(3)
    if np.linalg.det(u) * np.linalg.det(vt) < 0:
        s[2, 2] = -1
    r = u @ s @ vt
    return r, mt - r @ ms


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--gt", required=True)
    ap.add_argument("--out", required=True)
    ap.add_argument("--title", default=None)
    ap.add_argument("estimates", nargs="+", help="NAME=PATH")
    a = ap.parse_args()
    gt = read_kitti(a.gt)[:, :, 3]
    fig, (ax, ax_err) = plt.subplots(1, 2, figsize=(13, 6), gridspec_kw={"width_ratios": [1, 1.4]})
    ax.plot(gt[:, 0], gt[:, 2], "k-", lw=2.5, label="ground truth")
    for item in a.estimates:
        if "=" not in item:
            raise SystemExit("estimate %r: expected NAME=PATH" % item)
        name, path = item.split("=", 1)
        est = read_kitti(path)[:, :, 3]
        if len(est) != len(gt):
            raise SystemExit("%s: %d poses, the ground truth has %d" % (path, len(est), len(gt)))
        r, t = align_se3(est, gt)
        e = est @ r.T + t
        ate = float(np.sqrt(np.mean(np.sum((e - gt) ** 2, axis=1))))
        ax.plot(e[:, 0], e[:, 2], "-", lw=1.3, label="%s (ATE %.3f m)" % (name, ate))
        ax_err.plot(np.linalg.norm(e - gt, axis=1), "-", lw=1.3, label=name)
    ax.set_xlabel("x [m]")
    ax.set_ylabel("z [m]")
    ax.set_aspect("equal", adjustable="datalim")
    ax.grid(True, alpha=0.3)
    ax.legend(loc="best", fontsize=8)
    ax_err.set_xlabel("frame")
    ax_err.set_ylabel("position error after SE(3) alignment [m]")
    ax_err.grid(True, alpha=0.3)
    ax_err.legend(loc="best", fontsize=8)
    if a.title:
        fig.suptitle(a.title)
    fig.tight_layout()
    folder = os.path.dirname(os.path.abspath(a.out))
    fd, tmp = tempfile.mkstemp(suffix=".png", dir=folder)
    os.close(fd)
    try:
        fig.savefig(tmp, dpi=110)
        os.replace(tmp, a.out)
    finally:
        if os.path.exists(tmp):
            os.unlink(tmp)
    print(a.out)


if __name__ == "__main__":
    main()
