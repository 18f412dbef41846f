"""Centre-of-mass estimates against the true one, per view (issue 10).

Reads the grids written by `partialbigrasp-eval occupancy --out FILE` (FILE:
grid³ f32 logits per view, x fastest; FILE.jsonl: one header per view) and
prints, for each estimate, the horizontal error (median, mean, 90th percentile,
median per category) and how many views fall back to the cloud's mean.

    python3 tools/eval/com_estimates.py val0.bin,val1.bin

Only the horizontal error matters: gravity's torque about a centre does not
depend on its height.
"""
import json
import sys

import numpy as np


def load(files):
    heads, logits = [], []
    for f in files:
        hs = [json.loads(line) for line in open(f + ".jsonl")]
        g = hs[0]["grid"]
        logits.append(np.fromfile(f, dtype="<f4").reshape(len(hs), g ** 3))
        heads += hs
    return heads, np.concatenate(logits)


def sigmoid(x):
    return 1 / (1 + np.exp(-x))


def cloud_mean(h, l, w):
    return np.array(h["cloud_mean"]), True


def cloud_box(h, l, w):
    return 0.5 * (np.array(h["cloud_lo"]) + np.array(h["cloud_hi"])), False


def occupied_mean(t):
    """The engine's `occupancy` estimate at logit threshold t (shipped: 0)."""
    def f(h, l, w):
        m = l > t
        return (w[m].mean(0), False) if m.any() else cloud_mean(h, l, w)
    return f


def soft_mean(floor):
    """Grid points weighted by max(0, σ(logit) − floor)."""
    def f(h, l, w):
        k = np.clip(sigmoid(l) - floor, 0, None)
        return ((w * k[:, None]).sum(0) / k.sum(), False) if k.sum() > 0 else cloud_mean(h, l, w)
    return f


def top_k(k):
    def f(h, l, w):
        return w[np.argsort(-l)[:k]].mean(0), False
    return f


def union_box(t):
    """Bounding-box centre of the cloud and the occupied grid points."""
    def f(h, l, w):
        m = l > t
        lo, hi = np.array(h["cloud_lo"]), np.array(h["cloud_hi"])
        if m.any():
            lo, hi = np.minimum(lo, w[m].min(0)), np.maximum(hi, w[m].max(0))
        return 0.5 * (lo + hi), False
    return f


ESTIMATES = {
    "cloud mean": cloud_mean,
    "cloud bounding-box centre (`box`)": cloud_box,
    "occupied mean, logit > 0 (`occupancy`)": occupied_mean(0.0),
    "occupied mean, logit > −1": occupied_mean(-1.0),
    "occupied mean, logit > −2": occupied_mean(-2.0),
    "σ-weighted mean, floor 0.1": soft_mean(0.1),
    "σ-weighted mean, floor 0.2": soft_mean(0.2),
    "mean of the 200 highest logits": top_k(200),
    "box of cloud ∪ occupied (logit > 0)": union_box(0.0),
    "box of cloud ∪ occupied (logit > −1)": union_box(-1.0),
}


def main():
    heads, logits = load(sys.argv[1].split(","))
    g = heads[0]["grid"]
    c = (np.arange(g) + 0.5) / g - 0.5
    z, y, x = np.meshgrid(c, c, c, indexing="ij")
    grid = np.stack([x.ravel(), y.ravel(), z.ravel()], 1)
    cats = sorted({h["category"] for h in heads})
    err = {k: [] for k in ESTIMATES}
    fall = {k: 0 for k in ESTIMATES}
    for h, l in zip(heads, logits):
        w = np.array(h["centre"]) + h["size"] * grid
        for k, f in ESTIMATES.items():
            e, fb = f(h, l, w)
            err[k].append(np.hypot(e[0] - h["true_com"][0], e[1] - h["true_com"][1]) * 100)
            fall[k] += fb
    cat = np.array([h["category"] for h in heads])
    print(f"{len(heads)} views, grid {g}³; horizontal error in cm")
    print("| estimate | median | mean | p90 | cloud-mean views |" + "".join(f" {c} |" for c in cats))
    print("|---|---:|---:|---:|---:|" + "---:|" * len(cats))
    for k in ESTIMATES:
        r = np.array(err[k])
        per = "".join(f" {np.median(r[cat == c]):.1f} |" for c in cats)
        print(f"| {k} | {np.median(r):.2f} | {r.mean():.2f} | {np.percentile(r, 90):.2f} | {fall[k]} |{per}")


if __name__ == "__main__":
    main()
