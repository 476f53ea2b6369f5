#!/usr/bin/python3
"""PyTorch timings of bench_mlp's networks, for scripts/bench_compare.sh (one round per call).

    /usr/bin/python3 scripts/bench_torch.py --shapes 3-32-2,3-64-64-2 --batches 1,8,200,2000 \
        [--repetitions 3] [--min-time 0.05] [--out round.json]

The same work as bench_mlp's BM_Mlp rows (benchmarks/bench_mlp.cpp): log1p(max(x, 0)) of features
0 and 2 (e_I, e_Re), z-score with mean (3, 0.5, 1.5) and std (2, 0.7, 1.8), Linear-ReLU-...-Linear(2),
argmax to labels, float32, on one thread, inputs drawn like bench_features (lognormal e_I and e_Re,
|normal| e_D), in PyTorch's own layout (batch x features). Variants:

  torch-eager        the nn.Module under torch.inference_mode()
  torch-script       torch.jit.freeze(torch.jit.script(module)) (TorchScript, frozen)
  torch-ofi          torch.jit.optimize_for_inference(torch.jit.script(module))
  torch-mkldnn       the Linear layers through oneDNN (torch.utils.mkldnn.to_mkldnn), the input
                     converted to an mkldnn tensor and the logits back to dense in each call
                     (only where torch.backends.mkldnn.is_available())

Each repetition times a loop of calls lasting at least --min-time seconds of this thread's CPU time
(torch runs on the calling thread with one intra-op thread); the output (JSON, stdout
or --out) holds every repetition's ns per call: {"torch": "1.13...", "rows": [{"name":
"torch-eager/3-64-64-2/200", "ns": [..]}, ...]}. FLOPs per batch follow bench_mlp: 2 * sum of
inputs * outputs over the layers * batch.
"""
import argparse
import copy
import json
import os
import sys
import time

import torch
import torch.utils.mkldnn

MEAN = (3.0, 0.5, 1.5)
STD = (2.0, 0.7, 1.8)


class Net(torch.nn.Module):
    """log1p (features 0 and 2), z-score, dense layers with ReLU between, argmax."""

    def __init__(self, sizes):
        super().__init__()
        layers = []
        for i in range(len(sizes) - 1):
            layers.append(torch.nn.Linear(sizes[i], sizes[i + 1]))
            if i + 2 < len(sizes):
                layers.append(torch.nn.ReLU())
        self.layers = torch.nn.Sequential(*layers)
        self.register_buffer("mean", torch.tensor(MEAN))
        self.register_buffer("inv_std", 1.0 / torch.tensor(STD))
        self.register_buffer("log_mask", torch.tensor([True, False, True]))

    def forward(self, x):
        z = torch.where(self.log_mask, torch.log1p(torch.clamp(x, min=0.0)), x)
        z = (z - self.mean) * self.inv_std
        return torch.argmax(self.layers(z), dim=1)


class MkldnnNet(torch.nn.Module):
    """The same network with its Linear layers converted to oneDNN (MkldnnLinear)."""

    def __init__(self, net):
        super().__init__()
        self.mean, self.inv_std, self.log_mask = net.mean, net.inv_std, net.log_mask
        self.layers = torch.utils.mkldnn.to_mkldnn(copy.deepcopy(net.layers))  # converts in place

    def forward(self, x):
        z = torch.where(self.log_mask, torch.log1p(torch.clamp(x, min=0.0)), x)
        z = ((z - self.mean) * self.inv_std).to_mkldnn()
        return torch.argmax(self.layers(z).to_dense(), dim=1)


def features(batch, gen):
    x = torch.empty(batch, 3)
    x[:, 0] = torch.exp(2.0 * torch.randn(batch, generator=gen) + 3.0)
    x[:, 1] = torch.abs(torch.randn(batch, generator=gen))
    x[:, 2] = torch.exp(2.5 * torch.randn(batch, generator=gen) + 1.0)
    return x


def variants(sizes):
    torch.manual_seed(42)
    net = Net(sizes).eval()
    out = {"torch-eager": net}
    with torch.no_grad():
        out["torch-script"] = torch.jit.freeze(torch.jit.script(Net(sizes).eval()))
        out["torch-ofi"] = torch.jit.optimize_for_inference(torch.jit.script(Net(sizes).eval()))
        if torch.backends.mkldnn.is_available():
            out["torch-mkldnn"] = MkldnnNet(net)
    return out


def time_calls(fn, x, min_time):
    """CPU ns per call (this thread's CPU time, as Google Benchmark's cpu_time) of a loop of calls
    lasting at least min_time seconds of CPU time."""
    iters = 1
    while True:
        t0 = time.thread_time()
        for _ in range(iters):
            fn(x)
        dt = time.thread_time() - t0
        if dt >= min_time:
            return dt / iters * 1e9
        iters = max(iters * 2, int(iters * min_time / max(dt, 1e-9) * 1.2))


def blas_libraries():
    """The BLAS/LAPACK shared libraries this process has loaded (real paths), e.g. Debian's
    libblas.so.3 alternative (ATLAS, OpenBLAS or the reference BLAS)."""
    found = set()
    try:
        with open("/proc/self/maps") as maps:
            for line in maps:
                path = line.split()[-1]
                if "blas" in path.lower() or "lapack" in path.lower():
                    found.add(os.path.realpath(path))
    except OSError:
        pass
    return sorted(found)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--shapes", default="3-32-2,3-64-64-2")
    ap.add_argument("--batches", default="1,8,200,2000")
    ap.add_argument("--repetitions", type=int, default=3)
    ap.add_argument("--min-time", type=float, default=0.05)
    ap.add_argument("--out")
    args = ap.parse_args()
    torch.set_num_threads(1)
    gen = torch.Generator().manual_seed(7)
    rows = []
    for shape in args.shapes.split(","):
        sizes = [int(v) for v in shape.split("-")]
        for name, model in variants(sizes).items():
            for batch in (int(b) for b in args.batches.split(",")):
                x = features(batch, gen)
                with torch.inference_mode():
                    for _ in range(20):  # warm-up: TorchScript profiles and optimises the first calls
                        model(x)
                    ns = [time_calls(model, x, args.min_time) for _ in range(args.repetitions)]
                rows.append({"name": "%s/%s/%d" % (name, shape, batch), "ns": ns})
    doc = {"torch": torch.__version__, "threads": torch.get_num_threads(),
           "mkldnn": torch.backends.mkldnn.is_available(), "blas": blas_libraries(), "rows": rows}
    text = json.dumps(doc, indent=1)
    if args.out:
        with open(args.out, "w") as f:
            f.write(text + "\n")
    else:
        print(text)


if __name__ == "__main__":
    sys.exit(main())
