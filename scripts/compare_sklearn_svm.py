#!/usr/bin/python3
"""Checks mlpslam's SVM against scikit-learn's SVC on the same split, features, C and gamma.

    mlpslam classify-eval --data CSV --methods svm --split-out split.json [filters...]
    /usr/bin/python3 scripts/compare_sklearn_svm.py split.json [--json]

split.json (written by classify-eval --split-out) names the CSV files, the 0-based data rows of
the training, validation and test parts, the feature transform (per feature: log1p or raw) and
the SVM's fitted C and gamma and its test accuracy. This script reads the same rows, applies the
same transform and z-score (training mean and population std, as sklearn's StandardScaler),
trains sklearn.svm.SVC(kernel="rbf", C, gamma) on the training rows and reports its test
accuracy beside mlpslam's. Needs Debian's python3-sklearn (run with /usr/bin/python3).
"""
import argparse
import csv
import json
import math
import os
import sys

import numpy as np
from sklearn.svm import SVC

FEATURES = ("e_I", "e_D", "e_Re")


def read_rows(path):
    with open(path, newline="") as f:
        reader = csv.DictReader(f)
        rows = [r for r in reader if any(v.strip() for v in r.values() if v is not None)]
    return rows


def features(rows, indices, scaling):
    x = np.empty((len(indices), len(FEATURES)), dtype=np.float64)
    y = np.empty(len(indices), dtype=np.int64)
    for k, i in enumerate(indices):
        r = rows[i]
        for d, name in enumerate(FEATURES):
            v = float(r[name])
            if scaling[d] == "log1p":
                v = math.log1p(max(v, 0.0))
            x[k, d] = np.float32(v)
        c = r["class"].strip().lower()
        y[k] = 1 if c in ("1", "dynamic") else 0
    return x, y


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("split", help="JSON written by mlpslam classify-eval --split-out")
    ap.add_argument("--json", action="store_true", help="print one JSON object")
    args = ap.parse_args()
    with open(args.split) as f:
        split = json.load(f)
    if "svm" not in split:
        sys.exit("error: %s has no 'svm' entry: run classify-eval with the svm method" % args.split)
    def locate(path):  # relative paths: from the current folder, else from the split file's
        if os.path.isabs(path) or os.path.exists(path):
            return path
        return os.path.join(os.path.dirname(os.path.abspath(args.split)), path)

    rows = read_rows(locate(split["data"]))
    test_rows = rows if split["test_data"] == split["data"] else read_rows(locate(split["test_data"]))
    scaling = split["scaling"]
    x_train, y_train = features(rows, split["train"], scaling)
    x_test, y_test = features(test_rows, split["test"], scaling)
    mean = x_train.mean(axis=0)
    std = x_train.std(axis=0)
    std[std < 1e-6] = 1.0
    z_train = (x_train - mean) / std
    z_test = (x_test - mean) / std
    c = float(split["svm"]["C"])
    gamma = float(split["svm"]["gamma"])
    svc = SVC(kernel="rbf", C=c, gamma=gamma, tol=1e-3, cache_size=200)
    svc.fit(z_train, y_train)
    sk_acc = float((svc.predict(z_test) == y_test).mean())
    ours = float(split["svm"]["test_accuracy"])
    result = {
        "C": c,
        "gamma": gamma,
        "train": len(split["train"]),
        "test": len(split["test"]),
        "sklearn_test_accuracy": sk_acc,
        "mlpslam_test_accuracy": ours,
        "difference_points": 100.0 * (ours - sk_acc),
        "sklearn_support_vectors": int(svc.n_support_.sum()),
        "mlpslam_support_vectors": split["svm"].get("support_vectors"),
    }
    if args.json:
        print(json.dumps(result))
    else:
        print("C %g, gamma %g, train %d, test %d" % (c, gamma, result["train"], result["test"]))
        print("sklearn SVC test accuracy: %.2f %%" % (100 * sk_acc))
        print("mlpslam Svm test accuracy: %.2f %%" % (100 * ours))
        print("difference: %+.2f points; support vectors sklearn %d, mlpslam %s"
              % (result["difference_points"], result["sklearn_support_vectors"], result["mlpslam_support_vectors"]))
    return 0 if abs(result["difference_points"]) <= 1.0 else 1


if __name__ == "__main__":
    sys.exit(main())
