#!/usr/bin/env python3
"""The table of scripts/bench_compare.sh: bench_mlp rounds (Google Benchmark JSON, every repetition)
and, optionally, scripts/bench_torch.py rounds, merged into one Markdown table.

    python3 scripts/bench_compare_table.py cpp_1.json cpp_2.json ... [--torch torch_1.json ...]

Every figure is the best (minimum) CPU time per batch over all repetitions of all rounds given
(Google Benchmark's cpu_time; bench_torch.py's thread CPU time): on a machine shared with other
work, CPU time leaves out the time the process waits for a core, which wall time does not;
the fraction of peak is that best time's GFLOP/s over the best repetition of BM_FmaPeak (the
widest ISA present) from the same files: best-of-N against best-of-N. FLOPs per batch:
2 * sum over layers of inputs * outputs * batch (bench_mlp's convention; the normaliser, log1p,
ReLU and argmax are not counted). Standard library only.
"""
import argparse
import json
import sys

PAPER_US = 180.0  # MLP-SLAM's reported MLP inference time, 0.18 ms (TensorRT)
TO_NS = {"ns": 1.0, "us": 1e3, "ms": 1e6, "s": 1e9}
ORDER = ["avx512", "avx2", "eigen-native", "eigen-avx2", "eigen", "scalar",
         "torch-eager", "torch-script", "torch-ofi", "torch-mkldnn"]
LABEL = {
    "avx512": "mlpslam AVX-512", "avx2": "mlpslam AVX2", "scalar": "mlpslam scalar",
    "eigen": "Eigen (portable flags)", "eigen-avx2": "Eigen -mavx2 -mfma", "eigen-native": "Eigen -march=native",
    "torch-eager": "PyTorch eager", "torch-script": "TorchScript frozen",
    "torch-ofi": "optimize_for_inference", "torch-mkldnn": "PyTorch oneDNN",
}


def flops_per_batch(shape, batch):
    sizes = [int(v) for v in shape.split("-")]
    return 2.0 * sum(a * b for a, b in zip(sizes, sizes[1:])) * batch


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("cpp", nargs="+", help="bench_mlp --benchmark_format=json outputs")
    ap.add_argument("--torch", nargs="*", default=[], help="bench_torch.py outputs")
    args = ap.parse_args()

    best = {}    # (impl, shape, batch) -> ns
    counts = {}  # same key -> number of repetitions seen
    peak = {}    # isa -> (best ns, flops per iteration)
    context = {}
    for path in args.cpp:
        doc = json.load(open(path))
        context = doc.get("context", context)
        for b in doc["benchmarks"]:
            if b.get("run_type") == "aggregate" or b.get("error_occurred"):
                continue
            ns = b["cpu_time"] * TO_NS[b.get("time_unit", "ns")]
            parts = b["run_name"].split("/")
            if parts[0] == "BM_FmaPeak":
                # GFLOP/s (a rate over CPU time) x CPU time = FLOPs per iteration.
                flops = b["GFLOP/s"] * b["cpu_time"] * TO_NS[b.get("time_unit", "ns")]
                if parts[1] not in peak or ns < peak[parts[1]][0]:
                    peak[parts[1]] = (ns, flops)
            elif parts[0] == "BM_Mlp":
                key = (parts[2], parts[1], int(parts[3]))
                best[key] = min(best.get(key, float("inf")), ns)
                counts[key] = counts.get(key, 0) + 1
    torch_version = None
    for path in args.torch:
        doc = json.load(open(path))
        torch_version = "%s, %s thread(s), mkldnn %s, BLAS %s" % (
            doc["torch"], doc["threads"], doc["mkldnn"], ", ".join(doc.get("blas", [])) or "not seen")
        for r in doc["rows"]:
            impl, shape, batch = r["name"].split("/")
            key = (impl, shape, int(batch))
            best[key] = min([best.get(key, float("inf"))] + r["ns"])
            counts[key] = counts.get(key, 0) + len(r["ns"])

    isa = "avx512" if "avx512" in peak else ("avx2" if "avx2" in peak else None)
    peak_gflops = peak[isa][1] / peak[isa][0] if isa else float("nan")
    print("FMA peak (BM_FmaPeak/%s, best of %d rounds' repetitions): %.1f GFLOP/s on one core%s" % (
        isa, len(args.cpp), peak_gflops,
        "; AVX2 %.1f GFLOP/s" % (peak["avx2"][1] / peak["avx2"][0]) if "avx2" in peak and isa == "avx512" else ""))
    if torch_version:
        print("PyTorch %s" % torch_version)
    else:
        print("PyTorch: not measured (torch not found, or MLPSLAM_WITH_PYTHON_REFERENCES is not 1)")
    print()
    print("| shape | batch | implementation | µs per batch | GFLOP/s | % of peak | time ÷ mlpslam AVX-512 | 0.18 ms ÷ time |")
    print("|---|---:|---|---:|---:|---:|---:|---:|")
    shapes = sorted({k[1] for k in best}, key=lambda s: flops_per_batch(s, 1))
    for shape in shapes:
        for batch in sorted({k[2] for k in best if k[1] == shape}):
            ours = best.get(("avx512", shape, batch)) or best.get(("avx2", shape, batch))
            for impl in ORDER:
                ns = best.get((impl, shape, batch))
                if ns is None:
                    continue
                gflops = flops_per_batch(shape, batch) / ns
                us = ns / 1e3
                print("| %s | %d | %s | %s | %.1f | %.0f %% | %s | %s |" % (
                    shape, batch, LABEL.get(impl, impl), ("%.3f" % us) if us < 10 else ("%.1f" % us), gflops,
                    100 * gflops / peak_gflops, "%.2fx" % (ns / ours) if ours else "-", ("%.0fx" if PAPER_US * 1e3 / ns >= 10 else "%.2fx") % (PAPER_US * 1e3 / ns)))
    n = sorted(set(counts.values()))
    print()
    print("Best of %s repetitions per row (over %d bench_mlp rounds%s)." % (
        "/".join(str(v) for v in n), len(args.cpp), " and %d PyTorch rounds, interleaved" % len(args.torch) if args.torch else ""))

    # The two targets, from the same numbers.
    def target(shape, batch):
        ns = best.get(("avx512", shape, batch))
        return (ns, flops_per_batch(shape, batch) / ns / peak_gflops) if ns else (None, None)
    ns, frac = target("3-64-64-2", 200)
    if ns:
        print("Target 1, 3-64-64-2 at batch 200 on AVX-512 >= 85 %% of the FMA peak: %.1f %% (%.2f µs; floor at this peak %.2f µs): %s" % (
            100 * frac, ns / 1e3, flops_per_batch("3-64-64-2", 200) / peak_gflops / 1e3, "met" if frac >= 0.85 else "missed"))
    ns, frac = target("3-32-2", 200)
    if ns:
        print("Target 2, 3-32-2 at batch 200 on AVX-512 <= 0.45 µs: %.3f µs (%.1f %% of peak): %s" % (
            ns / 1e3, 100 * frac, "met" if ns <= 450 else "missed"))
    return 0


if __name__ == "__main__":
    sys.exit(main())
