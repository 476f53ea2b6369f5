#!/usr/bin/python3
"""Write an mlpslam MLP weights file (format 'mlpslam-mlp 1', see include/mlpslam/mlp/io.hpp)
from a PyTorch nn.Sequential of Linear and ReLU layers.

Run with Debian's interpreter, which has python3-torch:

  /usr/bin/python3 scripts/export_torch.py convert --model net.pt --out model.txt \
      --scaling log1p,raw,log1p --mean 3.1,0.5,1.4 --std 1.2,0.6,1.9 --trained-on "my data"
      (net.pt holds a whole nn.Sequential saved with torch.save)

  /usr/bin/python3 scripts/export_torch.py golden tests/data
      writes the golden test files mlp_golden_model.txt (a seeded random 3-16-16-2 model and
      normaliser) and mlp_golden_io.csv (inputs, PyTorch's logits and softmax probability of
      class 1), which tests/test_mlp_golden.cpp compares with the C++ inference.

The model applied to a raw feature vector v is: z = (scale(v) - mean) / std, scale = log1p(max(v, 0))
or identity per feature, then the Sequential on z; argmax of the two logits is the label.
"""
import argparse
import sys

import torch
from torch import nn


def fmt(x):
    """Shortest decimal that reads back to the same float32."""
    f = float(x)
    for digits in range(6, 10):
        s = "%.*g" % (digits, f)
        if torch.tensor(float(s), dtype=torch.float32).item() == torch.tensor(f, dtype=torch.float32).item():
            return s
    return repr(f)


def linear_layers(model):
    layers = []
    mods = list(model)
    for i, m in enumerate(mods):
        if isinstance(m, nn.Linear):
            layers.append(m)
            nxt = mods[i + 1] if i + 1 < len(mods) else None
            last = all(not isinstance(x, nn.Linear) for x in mods[i + 1:])
            if not last and not isinstance(nxt, nn.ReLU):
                sys.exit("export_torch: every Linear but the last must be followed by ReLU")
            if last and nxt is not None:
                sys.exit("export_torch: nothing may follow the last Linear (the logits)")
        elif not isinstance(m, nn.ReLU):
            sys.exit("export_torch: only Linear and ReLU layers are supported, got %s" % type(m).__name__)
    if not layers or layers[-1].out_features != 2:
        sys.exit("export_torch: the last Linear must have 2 outputs (static, dynamic)")
    return layers


def write_model(model, path, scaling, mean, std, trained_on):
    layers = linear_layers(model)
    d = layers[0].in_features
    if not (len(scaling) == len(mean) == len(std) == d):
        sys.exit("export_torch: scaling, mean and std need %d values each" % d)
    lines = ["mlpslam-mlp 1", "dims %d" % d, "scaling " + " ".join(scaling),
             "mean " + " ".join(fmt(v) for v in mean), "std " + " ".join(fmt(v) for v in std),
             "trained_on " + trained_on.replace("\n", " "), "layers %d" % len(layers)]
    for lin in layers:
        w = lin.weight.detach().to(torch.float32)
        b = lin.bias.detach().to(torch.float32)
        lines.append("layer %d %d" % (lin.in_features, lin.out_features))
        for row in w:
            lines.append(" ".join(fmt(v) for v in row.tolist()))
        lines.append("bias " + " ".join(fmt(v) for v in b.tolist()))
    lines.append("end")
    with open(path, "w") as f:
        f.write("\n".join(lines) + "\n")


def forward(model, x, scaling, mean, std):
    """The full mlpslam transform in PyTorch, float32."""
    cols = []
    for d, s in enumerate(scaling):
        v = x[:, d]
        if s == "log1p":
            v = torch.log1p(torch.clamp(v, min=0.0))
        cols.append((v - mean[d]) / std[d])
    z = torch.stack(cols, dim=1)
    return model(z)


def golden(out_dir):
    torch.manual_seed(20240607)
    model = nn.Sequential(nn.Linear(3, 16), nn.ReLU(), nn.Linear(16, 16), nn.ReLU(), nn.Linear(16, 2))
    scaling = ["log1p", "raw", "log1p"]
    mean = [float(torch.tensor(v, dtype=torch.float32)) for v in (3.25, 0.6, 1.7)]
    std = [float(torch.tensor(v, dtype=torch.float32)) for v in (1.4, 0.75, 2.1)]
    write_model(model, out_dir + "/mlp_golden_model.txt", scaling, mean, std,
                "golden test model: torch.manual_seed(20240607), random weights, scripts/export_torch.py golden")
    g = torch.Generator().manual_seed(7)
    n = 61
    x = torch.empty(n, 3, dtype=torch.float32)
    x[:, 0] = torch.exp(torch.randn(n, generator=g) * 1.5 + 3.0)
    x[:, 1] = torch.randn(n, generator=g).abs() * 2.0
    x[:, 2] = torch.exp(torch.randn(n, generator=g) * 2.5 + 1.0)
    x[0] = torch.tensor([0.0, 0.0, 0.0])
    x[1] = torch.tensor([-5.0, -1.0, -2.0])
    x[2] = torch.tensor([65025.0, 30.0, 1e5])
    # Round the inputs to what fmt() writes, so C++ and PyTorch see the same floats.
    x = torch.tensor([[float(fmt(v)) for v in row] for row in x.tolist()], dtype=torch.float32)
    with torch.no_grad():
        logits = forward(model, x, scaling, mean, std)
        p = torch.softmax(logits, dim=1)[:, 1]
    with open(out_dir + "/mlp_golden_io.csv", "w") as f:
        f.write("x0,x1,x2,logit0,logit1,p_dynamic\n")
        for i in range(n):
            f.write(",".join([fmt(v) for v in x[i].tolist()] +
                             [repr(float(logits[i, 0])), repr(float(logits[i, 1])), repr(float(p[i]))]) + "\n")
    print("wrote %s/mlp_golden_model.txt and %s/mlp_golden_io.csv (torch %s)" % (out_dir, out_dir, torch.__version__))


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = ap.add_subparsers(dest="cmd", required=True)
    c = sub.add_parser("convert", help="export a saved nn.Sequential")
    c.add_argument("--model", required=True, help="torch.save()d nn.Sequential")
    c.add_argument("--out", required=True)
    c.add_argument("--scaling", required=True, help="comma-separated raw|log1p per feature")
    c.add_argument("--mean", required=True, help="comma-separated, of the scaled training features")
    c.add_argument("--std", required=True, help="comma-separated, of the scaled training features")
    c.add_argument("--trained-on", default="exported from PyTorch")
    gp = sub.add_parser("golden", help="write the golden test files")
    gp.add_argument("out_dir")
    a = ap.parse_args()
    if a.cmd == "golden":
        golden(a.out_dir)
        return
    model = torch.load(a.model)
    if not isinstance(model, nn.Sequential):
        sys.exit("export_torch: %s does not hold an nn.Sequential" % a.model)
    write_model(model, a.out, a.scaling.split(","), [float(v) for v in a.mean.split(",")],
                [float(v) for v in a.std.split(",")], a.trained_on)


if __name__ == "__main__":
    main()
