#!/usr/bin/python3
"""Checks mlpslam's MLP against the same network trained in PyTorch on the same split.

    mlpslam classify-eval --data CSV --methods mlp --seed S --split-out split.json --json > ours.json [filters...]
    /usr/bin/python3 scripts/compare_torch_mlp.py split.json [--mlpslam-json ours.json] [--json]
    /usr/bin/python3 scripts/compare_torch_mlp.py s0.json s1.json ... --mlpslam-json o0.json --mlpslam-json o1.json ...

split.json (written by classify-eval --split-out) names the CSV files, the 0-based data rows of the
training, validation and test parts and the feature transform (per feature: log1p or raw). This
script reads the same rows, applies the same transform and z-score (training mean and population
std) and trains, for each torch seed, the network mlpslam's trainer (include/mlpslam/mlp/trainer.hpp)
trains: Linear-ReLU-...-Linear(2) in float32, He normal N(0, 2/in) weights for the ReLU layers,
Xavier normal N(0, 2/(in+out)) for the output layer, zero biases; Adam (betas 0.9/0.999, eps 1e-8),
mean cross-entropy per mini-batch, the training order reshuffled every epoch, the last batch of an
epoch smaller, MultiStepLR stepped once per epoch; after every epoch the validation loss, keeping
the weights of the epoch with the lowest one (strictly lower, finite weights). Prediction: dynamic
when logit 1 > logit 0 (a tie is static), dynamic the positive class of F1.

The random streams differ from mlpslam's, so compare distributions (several torch seeds, several
splits), not single runs; or give --mlpslam-rng, which initialises and shuffles with a port of
mlpslam::Rng (seed = split seed + 1, as classify-eval) so that torch starts from mlpslam's weights
and sees its mini-batches, and only float rounding differs. With --mlpslam-json (classify-eval's --json output for the same seed;
one per split, in the same order) it prints mlpslam's mlp test accuracy and F1 beside torch's mean;
with several splits it also prints a Markdown table and the mean difference. Exit status 1 when
a --mlpslam-json is given and |mean difference| > 1 point. Needs Debian's python3-torch (run with
/usr/bin/python3).
"""
import argparse
import copy
import json
import math
import sys

import numpy as np
import torch
import torch.nn.functional as F

from split_io import features, load_split, split_rows, zscore

M64 = (1 << 64) - 1


class MlpslamRng:
    """Port of mlpslam::Rng (include/mlpslam/random.hpp): xoshiro256** seeded through SplitMix64,
    Box-Muller normal(), Fisher-Yates shuffle with Lemire's unbiased uniform_index()."""

    def __init__(self, seed):
        x = seed & M64
        self.s = []
        for _ in range(4):
            x = (x + 0x9E3779B97F4A7C15) & M64
            z = x
            z = ((z ^ (z >> 30)) * 0xBF58476D1CE4E5B9) & M64
            z = ((z ^ (z >> 27)) * 0x94D049BB133111EB) & M64
            self.s.append(z ^ (z >> 31))

    @staticmethod
    def _rotl(x, k):
        return ((x << k) | (x >> (64 - k))) & M64

    def next(self):
        s = self.s
        result = (self._rotl((s[1] * 5) & M64, 7) * 9) & M64
        t = (s[1] << 17) & M64
        s[2] ^= s[0]
        s[3] ^= s[1]
        s[1] ^= s[2]
        s[0] ^= s[3]
        s[2] ^= t
        s[3] = self._rotl(s[3], 45)
        return result

    def uniform_index(self, n):
        threshold = ((1 << 64) - n) % n
        while True:
            p = self.next() * n
            if (p & M64) >= threshold:
                return p >> 64

    def uniform(self):
        return (self.next() >> 11) * 2.0 ** -53

    def normal(self):
        u1 = self.uniform()
        while u1 <= 0.0:
            u1 = self.uniform()
        u2 = self.uniform()
        return math.sqrt(-2.0 * math.log(u1)) * math.cos(2.0 * math.pi * u2)

    def shuffle(self, values):
        for i in range(len(values), 1, -1):
            j = self.uniform_index(i)
            values[i - 1], values[j] = values[j], values[i - 1]


# mlpslam's TrainerConfig presets (include/mlpslam/mlp/trainer.hpp)
PRESETS = {
    "default": {"lr": 1e-3, "batch": 128, "epochs": 80, "milestones": [50, 70], "gamma": 0.1},
    "paper": {"lr": 0.1, "batch": 8, "epochs": 150, "milestones": [50, 100], "gamma": 0.1},
}


def make_net(sizes, rng=None):
    layers = []
    for l in range(len(sizes) - 1):
        lin = torch.nn.Linear(sizes[l], sizes[l + 1])
        last = l + 2 == len(sizes)
        std = math.sqrt(2.0 / (sizes[l] + sizes[l + 1])) if last else math.sqrt(2.0 / sizes[l])
        with torch.no_grad():
            if rng is None:
                lin.weight.normal_(0.0, std)
            else:  # mlpslam's draw order: row-major (output j, input k), float(std * normal())
                w = [[std * rng.normal() for _ in range(sizes[l])] for _ in range(sizes[l + 1])]
                lin.weight.copy_(torch.tensor(w, dtype=torch.float64).float())
            lin.bias.zero_()
        layers.append(lin)
        if not last:
            layers.append(torch.nn.ReLU())
    return torch.nn.Sequential(*layers)


def metrics(logits, y):
    pred = (logits[:, 1] > logits[:, 0]).long()
    tp = int(((pred == 1) & (y == 1)).sum())
    fp = int(((pred == 1) & (y == 0)).sum())
    fn = int(((pred == 0) & (y == 1)).sum())
    n = len(y)
    acc = float((pred == y).sum()) / n if n else 0.0
    den = 2 * tp + fp + fn
    return acc, (2.0 * tp / den if den else 0.0)


def train(z_train, y_train, z_val, y_val, hidden, preset, seed, mlpslam_rng=False):
    """mlpslam_rng: initialise and shuffle with a port of mlpslam::Rng(seed), as train_mlp does
    (cumulative in-place shuffles of one order), instead of torch's generators."""
    torch.manual_seed(seed)
    gen = torch.Generator().manual_seed(seed + 1000003)  # shuffling stream
    rng = MlpslamRng(seed) if mlpslam_rng else None
    net = make_net([z_train.shape[1]] + hidden + [2], rng)
    order_list = list(range(z_train.shape[0]))
    opt = torch.optim.Adam(net.parameters(), lr=preset["lr"], betas=(0.9, 0.999), eps=1e-8)
    sched = torch.optim.lr_scheduler.MultiStepLR(opt, milestones=preset["milestones"], gamma=preset["gamma"])
    n = z_train.shape[0]
    best, best_epoch, best_state = math.inf, 0, None
    for epoch in range(preset["epochs"]):
        net.train()
        if rng is None:
            order = torch.randperm(n, generator=gen)
        else:
            rng.shuffle(order_list)
            order = torch.tensor(order_list)
        loss_sum = 0.0
        for start in range(0, n, preset["batch"]):
            idx = order[start:start + preset["batch"]]
            loss = F.cross_entropy(net(z_train[idx]), y_train[idx])  # mean over the batch
            opt.zero_grad()
            loss.backward()
            opt.step()
            loss_sum += float(loss) * len(idx)
        sched.step()
        with torch.no_grad():
            val_loss = float(F.cross_entropy(net(z_val), y_val, reduction="sum")) / len(y_val)
        finite = math.isfinite(loss_sum) and all(bool(torch.isfinite(p).all()) for p in net.parameters())
        if finite and math.isfinite(val_loss) and val_loss < best:
            best, best_epoch, best_state = val_loss, epoch + 1, copy.deepcopy(net.state_dict())
    if best_state is None:
        raise RuntimeError("training diverged (non-finite weights or loss in every epoch)")
    net.load_state_dict(best_state)
    return net, best_epoch, best


def mlpslam_mlp(path):
    with open(path) as f:
        out = json.load(f)
    for m in out["methods"]:
        if m["name"] == "mlp":
            return m, out.get("split", {})
    sys.exit("error: %s has no 'mlp' method: run classify-eval with --methods mlp --json" % path)


def compare(split_path, ours_path, args, hidden, preset):
    split = load_split(split_path)
    rows, test_rows = split_rows(split, split_path)
    scaling = split["scaling"]
    x_train, y_train = features(rows, split["train"], scaling)
    x_val, y_val = features(rows, split["validation"], scaling)
    x_test, y_test = features(test_rows, split["test"], scaling)
    z_train, z_val, z_test = (torch.tensor(z, dtype=torch.float32) for z in zscore(x_train, x_val, x_test))
    y_train, y_val, y_test = (torch.tensor(y) for y in (y_train, y_val, y_test))
    runs = []
    # --mlpslam-rng: one run with mlpslam's own streams (classify-eval's trainer seed = split seed + 1)
    seeds = [int(split["seed"]) + 1] if args.mlpslam_rng else args.torch_seeds
    for s in seeds:
        net, best_epoch, best_val = train(z_train, y_train, z_val, y_val, hidden, preset, s, args.mlpslam_rng)
        with torch.no_grad():
            acc, f1 = metrics(net(z_test), y_test)
        runs.append({"torch_seed": s, "test_accuracy": acc, "test_f1": f1, "best_epoch": best_epoch,
                     "best_val_loss": best_val})
    result = {
        "split": split_path,
        "split_seed": split.get("seed"),
        "preset": args.preset,
        "hidden": hidden,
        "train": len(split["train"]),
        "validation": len(split["validation"]),
        "test": len(split["test"]),
        "rng": "mlpslam" if args.mlpslam_rng else "torch",
        "torch_runs": runs,
        "torch_test_accuracy": float(np.mean([r["test_accuracy"] for r in runs])),
        "torch_test_accuracy_std": float(np.std([r["test_accuracy"] for r in runs], ddof=1)) if len(runs) > 1 else 0.0,
        "torch_test_f1": float(np.mean([r["test_f1"] for r in runs])),
    }
    if ours_path:
        m, sizes = mlpslam_mlp(ours_path)
        for part in ("train", "validation", "test"):
            if part in sizes and sizes[part] != result[part]:
                sys.exit("error: %s has %s %d rows, %s %d: not the same split" % (ours_path, part, sizes[part],
                                                                                   split_path, result[part]))
        p = m.get("params", {})
        if p.get("preset", args.preset) != args.preset or p.get("shape", [3] + hidden + [2])[1:-1] != hidden:
            sys.exit("error: %s trained preset %s shape %s, this run preset %s hidden %s"
                     % (ours_path, p.get("preset"), p.get("shape"), args.preset, hidden))
        result["mlpslam_test_accuracy"] = float(m["accuracy"])
        result["mlpslam_test_f1"] = float(m["f1"])
        result["mlpslam_best_epoch"] = p.get("best_epoch")
        result["difference_points"] = 100.0 * (result["mlpslam_test_accuracy"] - result["torch_test_accuracy"])
        result["f1_difference_points"] = 100.0 * (result["mlpslam_test_f1"] - result["torch_test_f1"])
    return result


def print_one(r):
    print("split %s (seed %s): train %d, validation %d, test %d; preset %s, hidden %s"
          % (r["split"], r["split_seed"], r["train"], r["validation"], r["test"], r["preset"], r["hidden"]))
    for run in r["torch_runs"]:
        print("  " + ("mlpslam Rng seed" if r["rng"] == "mlpslam" else "torch seed") + " %d: test accuracy %.2f %%, F1 %.2f %%, best epoch %d (val loss %.4f)"
              % (run["torch_seed"], 100 * run["test_accuracy"], 100 * run["test_f1"], run["best_epoch"],
                 run["best_val_loss"]))
    print("  torch mean:   test accuracy %.2f %% (std %.2f), F1 %.2f %%"
          % (100 * r["torch_test_accuracy"], 100 * r["torch_test_accuracy_std"], 100 * r["torch_test_f1"]))
    if "mlpslam_test_accuracy" in r:
        print("  mlpslam mlp:  test accuracy %.2f %%, F1 %.2f %%, best epoch %s"
              % (100 * r["mlpslam_test_accuracy"], 100 * r["mlpslam_test_f1"], r["mlpslam_best_epoch"]))
        print("  difference (mlpslam - torch): %+.2f points accuracy, %+.2f points F1"
              % (r["difference_points"], r["f1_difference_points"]))


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("split", nargs="+", help="JSON written by mlpslam classify-eval --split-out (one or more)")
    ap.add_argument("--mlpslam-json", action="append", default=[], metavar="FILE",
                    help="classify-eval --json output for the same seed (one per split, same order)")
    ap.add_argument("--preset", choices=sorted(PRESETS), default="default", help="mlpslam's trainer preset")
    ap.add_argument("--hidden", default="64,64", help="hidden widths, e.g. 64,64")
    ap.add_argument("--torch-seeds", default="0,1,2", help="comma-separated torch seeds (default 0,1,2)")
    ap.add_argument("--mlpslam-rng", action="store_true",
                    help="one run per split with a port of mlpslam's Rng (seed = split seed + 1) for the "
                         "initialisation and shuffling: same start and batches as classify-eval's mlp")
    ap.add_argument("--threads", type=int, default=1, help="torch intra-op threads (default 1)")
    ap.add_argument("--json", action="store_true", help="print one JSON object")
    args = ap.parse_args()
    if args.mlpslam_json and len(args.mlpslam_json) != len(args.split):
        sys.exit("error: %d splits but %d --mlpslam-json files" % (len(args.split), len(args.mlpslam_json)))
    args.torch_seeds = [int(s) for s in args.torch_seeds.split(",") if s.strip()]
    if not args.torch_seeds:
        sys.exit("error: no torch seeds")
    hidden = [int(h) for h in args.hidden.split(",") if h.strip()]
    torch.set_num_threads(args.threads)
    preset = PRESETS[args.preset]

    results = []
    for k, path in enumerate(args.split):
        results.append(compare(path, args.mlpslam_json[k] if args.mlpslam_json else None, args, hidden, preset))
        if not args.json:
            print_one(results[-1])
    with_ours = bool(args.mlpslam_json)
    summary = {"results": results}
    if with_ours:
        summary["mean_difference_points"] = float(np.mean([r["difference_points"] for r in results]))
        summary["mean_f1_difference_points"] = float(np.mean([r["f1_difference_points"] for r in results]))
    if args.json:
        print(json.dumps(summary if len(results) > 1 else results[0]))
    elif len(results) > 1:
        print()
        what = "mlpslam Rng" if args.mlpslam_rng else "mean of %d" % len(args.torch_seeds)
        if with_ours:
            print("| Split seed | mlpslam mlp acc %% | torch acc %% (%s) | Difference (points) | mlpslam F1 %% | torch F1 %% |"
                  % what)
            print("|---|---|---|---|---|---|")
            for r in results:
                print("| %s | %.2f | %.2f | %+.2f | %.2f | %.2f |"
                      % (r["split_seed"], 100 * r["mlpslam_test_accuracy"], 100 * r["torch_test_accuracy"],
                         r["difference_points"], 100 * r["mlpslam_test_f1"], 100 * r["torch_test_f1"]))
            print("| mean | %.2f | %.2f | %+.2f | %.2f | %.2f |"
                  % (100 * np.mean([r["mlpslam_test_accuracy"] for r in results]),
                     100 * np.mean([r["torch_test_accuracy"] for r in results]), summary["mean_difference_points"],
                     100 * np.mean([r["mlpslam_test_f1"] for r in results]),
                     100 * np.mean([r["torch_test_f1"] for r in results])))
        else:
            print("| Split seed | torch acc %% (%s) | torch F1 %% |" % what)
            print("|---|---|---|")
            for r in results:
                print("| %s | %.2f | %.2f |" % (r["split_seed"], 100 * r["torch_test_accuracy"], 100 * r["torch_test_f1"]))
    if with_ours:
        mean_diff = summary["mean_difference_points"] if len(results) > 1 else results[0]["difference_points"]
        return 0 if abs(mean_diff) <= 1.0 else 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
