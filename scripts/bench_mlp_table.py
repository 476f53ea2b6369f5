#!/usr/bin/python3
"""Markdown table of a bench_mlp JSON run (--benchmark_format=json or --benchmark_out):
median ns per batch (CPU time) per shape, backend and batch, AVX-512 speed-up over the Eigen
reference, and % of the measured FMA peak (BM_FmaPeak/avx512 of the same run).

  /usr/bin/python3 scripts/bench_mlp_table.py docs/data/bench_mlp.json
"""
import json
import sys


def main():
    data = json.load(open(sys.argv[1]))
    med = {}
    for b in data["benchmarks"]:
        if b.get("aggregate_name", "median") != "median" and b.get("run_type") == "aggregate":
            continue
        name = b.get("run_name", b["name"]).replace("_median", "")
        med[name] = b
    peak = med.get("BM_FmaPeak/avx512", {}).get("GFLOP/s")
    peak2 = med.get("BM_FmaPeak/avx2", {}).get("GFLOP/s")
    print("Measured FMA peak: AVX-512 %.1f GFLOP/s, AVX2 %.1f GFLOP/s (one core)\n" % (peak or 0, peak2 or 0))
    backends = ["scalar", "eigen", "eigen-avx2", "avx2", "avx512"]
    print("| shape | batch | " + " | ".join(backends) + " | avx512 vs eigen | avx2 vs eigen-avx2 | avx512 GFLOP/s | % of peak |")
    print("|---|---:|" + "---:|" * len(backends) + "---:|---:|---:|---:|")
    for shape in ("3-32-2", "3-64-64-2"):
        for batch in (1, 8, 64, 200, 1000, 2000):
            row = {}
            for be in backends:
                b = med.get("BM_Mlp/%s/%s/%d" % (shape, be, batch))
                row[be] = b
            def ns(be):
                return row[be]["ns_per_batch"] if row[be] else float("nan")
            cells = []
            for be in backends:
                v = ns(be)
                cells.append("%.0f" % v if v >= 100 else "%.1f" % v)
            g = row["avx512"]["GFLOP/s"] if row["avx512"] else float("nan")
            print("| %s | %d | %s | %.1fx | %.1fx | %.1f | %.0f %% |" % (
                shape, batch, " | ".join(cells), ns("eigen") / ns("avx512"), ns("eigen-avx2") / ns("avx2"), g,
                100 * g / peak if peak else float("nan")))


if __name__ == "__main__":
    main()
