#!/usr/bin/env python3
"""Markdown tables of the simulated-data runs of scripts/make_sim_tables.sh (reads DIR/sim_*.json)."""
import json
import os
import sys

d = sys.argv[1]


def load(name):
    return json.load(open(os.path.join(d, name + ".json")))


def methods(name):
    j = load(name)
    return {m["name"]: m for m in j["methods"]}, j["split"]


def pm(m, key):
    s = m.get(key + "_std")
    return "%.1f ± %.1f" % (100 * m[key], 100 * s) if s is not None else "%.1f" % (100 * m[key])


def split_text(s):
    return "train %d, validation %d, test %d" % (s["train"], s["validation"], s["test"])


paper = {"mlp": "87.71 / 87.64", "svm": "84.19 / 84.58", "pointslot": "81.36 / 81.43", "cfp": "73.61 / 71.1",
         "epipolar": "60.1 / 61.32"}
order = ["mlp", "mlp+", "svm", "pointslot", "cfp", "epipolar"]

# the data
print("**The simulated data** (`mlpslam label --kitti-odom`, 3000 ORB features, gap 1; observable = dynamic,"
      " motion_px >= 1 and not ambiguous):\n")
print("| sequence | scenario, seed, frames | labelled rows | static | dynamic | observable dynamic | ambiguous |")
print("|---|---|---|---|---|---|---|")
seqs = {}
for line in open(os.path.join(os.path.dirname(__file__), "sim_datasets.sh")):
    parts = line.strip().strip('"').split()
    if len(parts) == 4 and parts[0].startswith(("train_", "test_")):
        seqs[parts[0]] = parts[1:]
for name, (scenario, seed, frames) in seqs.items():
    j = load("sim_label_" + name)
    print("| %s | %s, %s, %s | %d | %d | %d | %d | %d |" % (name, scenario, seed, frames, j["rows"], j["static"],
                                                           j["dynamic"], j["dynamic_observable"], j["ambiguous"]))

# Table 1 on simulated data
t1, s1 = methods("sim_table1")
print("\n**Table 1 on simulated streets**: fitted on the four training sequences, tested on the four test"
      " sequences (all of their filtered rows, balanced; %s).\n" % split_text(s1))
print("| method | accuracy % | F1 % | precision % | recall % | µs / 1k points | paper acc. / F1 |")
print("|---|---|---|---|---|---|---|")
for n in order:
    if n in t1:
        m = t1[n]
        print("| %s | %s | %s | %s | %s | %.0f | %s |" % (n, pm(m, "accuracy"), pm(m, "f1"), pm(m, "precision"),
                                                        pm(m, "recall"), m.get("us_per_1k", 0), paper.get(n, "–")))

# sim-to-real
rr, srr = methods("sim_real_k1")
sr, ssr = methods("sim_to_real")
xr, sxr = methods("sim_simreal_to_real")
print("\n**Sim-to-real**: every column is scored on the real drive's test split (seed by seed the same %d rows"
      " as Table 1 on the real drive); real-trained: its training split (%d); sim-trained: the simulated training"
      " sequences only (%d); sim + real: both, each split on its own (%d). Accuracy / F1 %%.\n"
      % (srr["test"], srr["train"], ssr["train"], sxr["train"]))
print("| method | real-trained | sim-trained | sim + real |")
print("|---|---|---|---|")
for n in order:
    if n in rr:
        print("| %s | %s / %s | %s / %s | %s / %s |" % (n, pm(rr[n], "accuracy"), pm(rr[n], "f1"), pm(sr[n], "accuracy"),
                                                      pm(sr[n], "f1"), pm(xr[n], "accuracy"), pm(xr[n], "f1")))

# real-to-sim
rs, srs = methods("sim_real_to_sim")
print("\n**Real-to-sim**: scored on the simulated test sequences (%d rows, balanced); real-trained: the real"
      " drive's training split; sim-trained: Table 1 on simulated streets above. Accuracy / F1 %%.\n" % srs["test"])
print("| method | real-trained | sim-trained |")
print("|---|---|---|")
for n in order:
    if n in rs:
        print("| %s | %s / %s | %s / %s |" % (n, pm(rs[n], "accuracy"), pm(rs[n], "f1"), pm(t1[n], "accuracy"),
                                            pm(t1[n], "f1")))

# the ablation
cols = [("real", "sim_real_k1", "real → real"), ("sim", "sim_table1", "sim → sim"),
        ("sim_to_real", "sim_to_real", "sim → real"), ("real_to_sim", "sim_real_to_sim", "real → sim"),
        ("simreal_to_real", "sim_simreal_to_real", "sim + real → real"),
        ("simreal_to_sim", "sim_simreal_to_sim", "sim + real → sim")]
rows = [("errors only (mlp)", None, "mlp"), ("+ depth_m", "depth_m", "mlp+"), ("+ group_size (box size)", "group_size", "mlp+"),
        ("+ depth_m, group_size", "depth_m+group_size", "mlp+"),
        ("+ depth_z, depth_robust_z, box_u, box_v", None, "mlp+"), ("all six", "all_six", "mlp+")]
print("\n**Which inputs carry over** (mlp+, five seeds, accuracy / F1 %; the first and fifth rows are the"
      " mlp and mlp+ rows of the runs above):\n")
print("| inputs after (e_I, e_D, e_Re) | " + " | ".join(c[2] for c in cols) + " |")
print("|---|" + "---|" * len(cols))
for label, tag, method in rows:
    cells = []
    for suffix, base, _ in cols:
        name = base if tag is None else "sim_ablation_%s_%s" % (tag, suffix)
        m = methods(name)[0][method]
        cells.append("%s / %s" % (pm(m, "accuracy"), pm(m, "f1")))
    print("| %s | %s |" % (label, " | ".join(cells)))
