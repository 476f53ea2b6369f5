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
import json
import sys

from sklearn.svm import SVC

from split_io import features, load_split, split_rows, zscore


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("split", help="JSON written by mlpslam classify-eval --split-out")
    ap.add_argument("--json", action="store_true", help="print one JSON object")
    args = ap.parse_args()
    split = load_split(args.split)
    if "svm" not in split:
        sys.exit("error: %s has no 'svm' entry: run classify-eval with the svm method" % args.split)
    rows, test_rows = split_rows(split, args.split)
    scaling = split["scaling"]
    x_train, y_train = features(rows, split["train"], scaling)
    x_test, y_test = features(test_rows, split["test"], scaling)
    z_train, z_test = zscore(x_train, x_test)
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
