"""Reads the split that `mlpslam classify-eval --split-out split.json` writes, for the Python
reference comparisons (scripts/compare_sklearn_svm.py, scripts/compare_torch_mlp.py).

split.json names the CSV files ("data", "test_data"), the 0-based data rows of the training,
validation and test parts (header and empty lines not counted) and the feature transform
("scaling": per feature "log1p" = log1p(max(v, 0)) or "raw"). Needs numpy only.
"""
import csv
import json
import math
import os

import numpy as np

FEATURES = ("e_I", "e_D", "e_Re")


def read_rows(path):
    """The CSV's data rows as dicts, empty lines skipped (as mlpslam counts rows)."""
    with open(path, newline="") as f:
        reader = csv.DictReader(f)
        rows = [r for r in reader if any(v.strip() for v in r.values() if v is not None)]
    return rows


def features(rows, indices, scaling):
    """(x, y) of rows[indices]: x the transformed FEATURES (float32 values in a float64 array,
    as mlpslam stores them), y 1 for dynamic, 0 for static."""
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


def load_split(split_path):
    """The split file's JSON object."""
    with open(split_path) as f:
        return json.load(f)


def split_rows(split, split_path):
    """(data rows, test rows) of a split loaded from split_path. Relative CSV paths are taken from
    the current folder, else from the split file's folder."""
    def locate(path):
        if os.path.isabs(path) or os.path.exists(path):
            return path
        return os.path.join(os.path.dirname(os.path.abspath(split_path)), path)

    rows = read_rows(locate(split["data"]))
    test_rows = rows if split["test_data"] == split["data"] else read_rows(locate(split["test_data"]))
    return rows, test_rows


def zscore(x_train, *others):
    """z-scores x_train and each of `others` with x_train's mean and population std (1 where the
    std is below 1e-6, i.e. the variance below mlpslam's 1e-12); returns the list of arrays."""
    mean = x_train.mean(axis=0)
    std = x_train.std(axis=0)
    std[std < 1e-6] = 1.0
    return [(x - mean) / std for x in (x_train,) + others]
