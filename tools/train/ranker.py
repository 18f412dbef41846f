#!/usr/bin/env python3
"""Train the learned pair ranker (`pairing = learned`, issue 10 item 3).

Reads pair dumps written by `partialbigrasp-eval ceiling --dump FILE` (every
pair of the engine's own predicted candidates, refine none, labelled by
DG16M's force test on the true object), computes the ranker's 25 features
exactly as `src/kernels/pair_rank.rs` and `shaders/pair_rank.wgsl` do, trains a
25 → H → H → 1 ReLU MLP with weighted BCE (by default each view's positives and
negatives weigh the same in total, so it learns to rank within a scene) on both orders of every pair
(Adam, numpy only), keeps the epoch with the best mean per-view FC share of
the top 100 on the val dump, and writes `ranker.safetensors` (one tensor,
`ranker.weights`, flat as `PairRankParams::weights_len`) plus a JSON report.

    python3 tools/train/ranker.py --train A.bin,B.bin --val V.bin --out weights/default

Only numpy is needed. Deterministic for a given --seed.
"""
import argparse
import json
import os
import struct
import sys
import time

import numpy as np

DEPTH = 0.13  # gripper depth (SPEC §5); the dump stores poses
RECORD = 33  # floats per dumped pair read here; dumps name theirs ("floats", tools/eval/src/cmd/ceiling.rs DUMP_FLOATS; 33 before the cloud counts)
D = 25


CLOUD = 37  # floats per pair once the dump carries both grasps' cloud counts (columns 33..36: A hits, A between, B hits, B between)


def load(path, subset="all"):
    """A dump's pairs (the first RECORD floats of each), its header lines, each pair's view index and centre estimate.

    subset "cloud_ok" keeps only the pairs whose two grasps have no observed point
    inside their gripper boxes: the pairs that the shipped `max_cloud_hits = 0`
    check lets through, i.e. the ones the ranker actually orders in the pipeline.
    """
    heads = [json.loads(l) for l in open(path + ".jsonl")]
    floats = {h.get("floats", 33) for h in heads}
    if len(floats) != 1 or min(floats) < RECORD:
        sys.exit(f"{path}: header lines name {sorted(floats)} floats per pair; one count of at least {RECORD} is needed")
    width = floats.pop()
    if subset == "cloud_ok" and width < CLOUD:
        sys.exit(f"{path}: the cloud_ok subset needs the cloud counts ({CLOUD} floats per pair); this dump has {width}")
    a = np.fromfile(path, dtype="<f4").reshape(-1, width)
    n = sum(h["pairs"] for h in heads)
    if n > len(a):
        sys.exit(f"{path}: header lines name {n} pairs, the file holds {len(a)}")
    a = a[:n]
    vid = np.repeat(np.arange(len(heads)), [h["pairs"] for h in heads])
    com = np.array([h["com"] if h["com"] is not None else [0.0, 0.0] for h in heads], dtype=np.float32)
    if subset == "cloud_ok":
        keep = (a[:, 33] == 0) & (a[:, 35] == 0)
        a, vid = a[keep], vid[keep]
    return np.ascontiguousarray(a[:, :RECORD]), heads, vid, com[vid]


def load_many(paths, subset="all"):
    parts = [load(p, subset) for p in paths.split(",")]
    off = np.cumsum([0] + [len(p[1]) for p in parts])
    return (
        np.concatenate([p[0] for p in parts]),
        sum([p[1] for p in parts], []),
        np.concatenate([p[2] + o for p, o in zip(parts, off)]),
        np.concatenate([p[3] for p in parts]),
    )


def grasp(a, e):
    o = 12 * e
    R = a[:, o : o + 9].reshape(-1, 3, 3)
    t = a[:, o + 9 : o + 12]
    return t + DEPTH * R[:, :, 1], R[:, :, 0], R[:, :, 1]


def features(a, com_xy, order):
    """The ranker's inputs for the ordered pair (first, second) = (A, B) if order 0 else (B, A)."""
    (cA, bA, aA), (cB, bB, aB) = grasp(a, order), grasp(a, 1 - order)
    wA, wB = a[:, 24 + order], a[:, 25 - order]
    gA, gB = a[:, 26 + order], a[:, 27 - order]
    s = a[:, 28]
    d = cB - cA
    h = np.sqrt(d[:, 0] ** 2 + d[:, 1] ** 2)
    ok = h > 1e-9
    hx = np.where(ok, h, 1.0)
    x = np.stack([np.where(ok, d[:, 0] / hx, 1.0), np.where(ok, d[:, 1] / hx, 0.0), np.zeros_like(h)], 1)
    y = np.stack([-x[:, 1], x[:, 0], np.zeros_like(h)], 1)

    def fr(v):
        return np.stack([(x * v).sum(1), (y * v).sum(1), v[:, 2]], 1)

    def canon(v):
        f = fr(v)
        return np.where(f[:, :1] < 0, -f, f)

    com = np.stack([com_xy[:, 0], com_xy[:, 1], 0.5 * (cA[:, 2] + cB[:, 2])], 1)
    out = [fr(cA - com), fr(cB - com), canon(bA), canon(bB), fr(aA), fr(aB)]
    out.append(np.stack([wA, wB, gA, gB, s, np.log(np.maximum(s + 1e-3, 1e-6)), np.linalg.norm(d, axis=1)], 1))
    return np.concatenate(out, 1).astype(np.float32)


def p_at(score, y, vid, top=100):
    res = []
    for v in np.unique(vid):
        m = vid == v
        idx = np.argsort(-score[m], kind="stable")[:top]
        res.append(y[m][idx].mean())
    return float(np.mean(res))


def ap(score, y, vid):
    res = []
    for v in np.unique(vid):
        m = vid == v
        yy = y[m][np.argsort(-score[m], kind="stable")]
        if yy.sum() == 0:
            continue
        hits = np.cumsum(yy)
        res.append(float((hits[yy > 0] / (np.nonzero(yy)[0] + 1)).mean()))
    return float(np.mean(res))


class Mlp:
    def __init__(self, h, rng):
        def init(o, i):
            return (rng.standard_normal((o, i)) * np.sqrt(2.0 / i)).astype(np.float32)

        self.p = [init(h, D), np.zeros(h, np.float32), init(h, h), np.zeros(h, np.float32), init(1, h) * 0.5, np.zeros(1, np.float32)]
        self.m = [np.zeros_like(x) for x in self.p]
        self.v = [np.zeros_like(x) for x in self.p]
        self.t = 0

    def forward(self, x):
        W1, b1, W2, b2, W3, b3 = self.p
        z1 = x @ W1.T + b1
        h1 = np.maximum(z1, 0)
        z2 = h1 @ W2.T + b2
        h2 = np.maximum(z2, 0)
        return (h2 @ W3.T + b3)[:, 0], (x, z1, h1, z2, h2)

    def step(self, x, y, w, lr, wd=1e-5):
        W1, b1, W2, b2, W3, b3 = self.p
        out, (x, z1, h1, z2, h2) = self.forward(x)
        p = 1 / (1 + np.exp(-out))
        g = (w * (p - y) / w.sum())[:, None].astype(np.float32)
        gW3 = g.T @ h2
        gb3 = g.sum(0)
        d2 = (g @ W3) * (z2 > 0)
        gW2 = d2.T @ h1
        gb2 = d2.sum(0)
        d1 = (d2 @ W2) * (z1 > 0)
        gW1 = d1.T @ x
        gb1 = d1.sum(0)
        grads = [gW1 + wd * W1, gb1, gW2 + wd * W2, gb2, gW3 + wd * W3, gb3]
        self.t += 1
        for i, gi in enumerate(grads):
            self.m[i] = 0.9 * self.m[i] + 0.1 * gi
            self.v[i] = 0.999 * self.v[i] + 0.001 * gi * gi
            mh = self.m[i] / (1 - 0.9**self.t)
            vh = self.v[i] / (1 - 0.999**self.t)
            self.p[i] -= lr * mh / (np.sqrt(vh) + 1e-8)
        y_ = np.clip(p, 1e-7, 1 - 1e-7)
        return float(-(w * (y * np.log(y_) + (1 - y) * np.log(1 - y_))).sum() / w.sum())

    @classmethod
    def from_flat(cls, flat, hidden):
        """(network, mean, std) from the layout that flat() writes; for scoring only (no optimiser state)."""
        mean, std, W1, b1, W2, b2, w3, b3 = unflat(flat, hidden)
        m = cls.__new__(cls)
        m.p = [W1, b1, W2, b2, w3[None, :], np.array([b3], np.float32)]
        return m, mean, std

    def flat(self, mean, std):
        W1, b1, W2, b2, W3, b3 = self.p
        return np.concatenate([mean, std, W1.ravel(), b1, W2.ravel(), b2, W3.ravel(), b3]).astype(np.float32)


def score_pairs(mlp, a, com, mean, std):
    s = 0
    for order in (0, 1):
        z, _ = mlp.forward((features(a, com, order) - mean) / std)
        s = s + 0.5 / (1 + np.exp(-z))
    return s


def unflat(flat, hidden):
    """(mean, std, W1, b1, W2, b2, w3, b3) from the flat layout that Mlp.flat writes."""
    mean, std = flat[:D], flat[D : 2 * D]
    o = 2 * D
    W1 = flat[o : o + hidden * D].reshape(hidden, D); o += hidden * D
    b1 = flat[o : o + hidden]; o += hidden
    W2 = flat[o : o + hidden * hidden].reshape(hidden, hidden); o += hidden * hidden
    b2 = flat[o : o + hidden]; o += hidden
    w3 = flat[o : o + hidden]; b3 = flat[o + hidden]
    if o + hidden + 1 != len(flat):
        sys.exit(f"a ranker with hidden {hidden} has {o + hidden + 1} weights, this one {len(flat)}")
    return mean, std, W1, b1, W2, b2, w3, b3


def read_ranker(path):
    """(flat weights, hidden) of a ranker.safetensors written by write_safetensors."""
    with open(path, "rb") as f:
        n = struct.unpack("<Q", f.read(8))[0]
        header = json.loads(f.read(n))
        body = f.read()
    t = header["ranker.weights"]
    lo, hi = t["data_offsets"]
    return np.frombuffer(body[lo:hi], dtype="<f4").copy(), int(header["__metadata__"]["hidden"])


def score_flat(flat, hidden, a, com):
    """score_pairs for a stored ranker."""
    mlp, mean, std = Mlp.from_flat(flat, hidden)
    return score_pairs(mlp, a, com, mean, std)


def write_fixture(path, flat, hidden, va, vac, rng, n=24):
    """n val pairs (some force-closed) with numpy's features for both orders and its score."""
    pos = np.nonzero(va[:, 29] > 0)[0]
    neg = np.nonzero(va[:, 29] == 0)[0]
    idx = np.concatenate([rng.choice(pos, n // 3, replace=False), rng.choice(neg, n - n // 3, replace=False)])
    a, com = va[idx], vac[idx]
    mean, std, W1, b1, W2, b2, w3, b3 = unflat(flat, hidden)

    def logit(x):
        h1 = np.maximum(W1 @ ((x - mean) / std) + b1, 0)
        return float(w3 @ np.maximum(W2 @ h1 + b2, 0) + b3)

    f0, f1 = features(a, com, 0), features(a, com, 1)
    pairs = []
    for i in range(len(idx)):
        l0, l1 = logit(f0[i].astype(np.float64)), logit(f1[i].astype(np.float64))
        score = 0.5 / (1 + np.exp(-l0)) + 0.5 / (1 + np.exp(-l1))
        pairs.append({"record": a[i].tolist(), "com": com[i].tolist(), "features_ab": f0[i].tolist(), "features_ba": f1[i].tolist(),
                      "logit_ab": l0, "logit_ba": l1, "score": float(score)})
    with open(path, "w") as f:
        json.dump({"what": "tools/train/ranker.py --fixture: numpy features and scores of dumped val pairs", "depth": DEPTH,
                   "hidden": hidden, "weights": flat.tolist(), "pairs": pairs}, f)


def write_safetensors(path, tensors, meta):
    header = {"__metadata__": meta}
    blobs, off = [], 0
    for name, arr in tensors.items():
        b = np.ascontiguousarray(arr, dtype="<f4").tobytes()
        header[name] = {"dtype": "F32", "shape": list(arr.shape), "data_offsets": [off, off + len(b)]}
        blobs.append(b)
        off += len(b)
    h = json.dumps(header, separators=(",", ":")).encode()
    h += b" " * ((8 - len(h) % 8) % 8)
    with open(path, "wb") as f:
        f.write(struct.pack("<Q", len(h)))
        f.write(h)
        for b in blobs:
            f.write(b)


def main():
    ap_ = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap_.add_argument("--train", required=True, help="comma-separated dump files of the train split")
    ap_.add_argument("--val", required=True, help="comma-separated dump files of the val split (early stopping)")
    ap_.add_argument("--baseline", help="a model directory whose ranker.safetensors is scored on the same val pairs, for the report (e.g. the ranker being replaced)")
    ap_.add_argument("--out", required=True, help="model directory: writes ranker.safetensors, ranker.json")
    ap_.add_argument("--hidden", type=int, default=32)
    ap_.add_argument("--epochs", type=int, default=12)
    ap_.add_argument("--patience", type=int, default=3)
    ap_.add_argument("--lr", type=float, default=1e-3)
    ap_.add_argument("--schedule", choices=["constant", "cosine"], default="constant",
                     help="learning rate per epoch: constant, or cosine from --lr to 0 over --epochs")
    ap_.add_argument("--batch", type=int, default=1024)
    ap_.add_argument("--neg-keep", type=float, default=0.3, help="share of negative pairs kept per epoch (all positives)")
    ap_.add_argument("--target", choices=["fc", "fc_free"], default="fc")
    ap_.add_argument("--weighting", choices=["view", "class"], default="view",
                     help="view: each view's positives and negatives weigh 1 each in total (ranking within a scene); class: balance the classes over all pairs")
    ap_.add_argument("--fixture", help="also write this JSON: a few val pairs with their numpy features and scores under the kept weights (tests/engine's independent check of the Rust twin)")
    ap_.add_argument("--select", choices=["p100", "ap", "p100_free"], default="p100",
                     help="the val metric that keeps an epoch and stops training: top-100 FC share, per-view AP (FC), or top-100 share of FC and collision-free pairs")
    ap_.add_argument("--train-subset", choices=["all", "cloud_ok"], default="all",
                     help="cloud_ok: train only on pairs whose grasps hit no observed point (what the shipped max_cloud_hits = 0 lets through); needs 37-float dumps")
    ap_.add_argument("--val-subset", choices=["all", "cloud_ok"], default="all",
                     help="the same for the val pairs that choose the epoch (cloud_ok: the pairs the ranker orders in the shipped pipeline)")
    ap_.add_argument("--seed", type=int, default=0)
    args = ap_.parse_args()
    # the output directories exist before training, not after it
    os.makedirs(args.out, exist_ok=True)
    if args.fixture:
        os.makedirs(os.path.dirname(os.path.abspath(args.fixture)), exist_ok=True)
    if not 1 <= args.hidden <= 64:
        sys.exit("--hidden must be in 1..=64 (the shader's MAX_HIDDEN)")
    t0 = time.time()
    rng = np.random.default_rng(args.seed)
    tr, trh, trv, trc = load_many(args.train, args.train_subset)
    va, vah, vav, vac = load_many(args.val, args.val_subset)
    col = 29 if args.target == "fc" else 30
    ytr = tr[:, col]
    yva, yvf = va[:, 29], va[:, 30]
    X = np.concatenate([features(tr, trc, 0), features(tr, trc, 1)])
    Y = np.concatenate([ytr, ytr]).astype(np.float32)
    mean = X.mean(0)
    std = X.std(0) + 1e-3
    Xn = (X - mean) / std
    pos, neg = np.nonzero(Y > 0)[0], np.nonzero(Y == 0)[0]
    V = np.concatenate([trv, trv])
    npos = np.bincount(V, weights=Y, minlength=len(trh))
    nneg = np.bincount(V, minlength=len(trh)) - npos
    # per-view weights (used with --weighting view): a view's positives sum to 1, its negatives to 1
    wview = np.where(Y > 0, 1.0 / np.maximum(npos[V], 1), 1.0 / np.maximum(nneg[V] * args.neg_keep, 1)).astype(np.float32)
    wview *= len(wview) / wview.sum()
    report = {
        "train_views": len(trh), "train_pairs": int(len(tr)), "train_pos_rate": float(ytr.mean()),
        "val_views": len(vah), "val_pairs": int(len(va)), "train_subset": args.train_subset, "val_subset": args.val_subset, "target": args.target, "hidden": args.hidden, "weighting": args.weighting, "lr": args.lr, "schedule": args.schedule, "neg_keep": args.neg_keep,
        "val_physics": {"p100_fc": p_at(va[:, 28], yva, vav), "p100_fc_free": p_at(va[:, 28], yvf, vav), "ap_fc": ap(va[:, 28], yva, vav)},
        "val_best_possible_p100_fc": p_at(yva + 1e-6 * va[:, 28], yva, vav),
        "val_best_possible_p100_fc_free": p_at(yvf + 1e-6 * va[:, 28], yvf, vav),
        "epochs": [],
    }
    if args.baseline:
        bflat, bhidden = read_ranker(f"{args.baseline}/ranker.safetensors")
        s = score_flat(bflat, bhidden, va, vac)
        report["val_baseline"] = {"model": args.baseline, "hidden": bhidden, "p100_fc": p_at(s, yva, vav), "p100_fc_free": p_at(s, yvf, vav), "ap_fc": ap(s, yva, vav)}
        print(f"baseline {args.baseline}: {json.dumps(report['val_baseline'])}", flush=True)
    print(f"train {len(trh)} views / {len(tr)} pairs (FC {ytr.mean():.4f}); val {len(vah)} views; physics p@100 {report['val_physics']['p100_fc']:.4f}", flush=True)
    mlp = Mlp(args.hidden, rng)
    best, best_ep, flat = -1.0, -1, None
    for ep in range(1, args.epochs + 1):
        idx = np.concatenate([pos, neg[rng.random(len(neg)) < args.neg_keep]])
        rng.shuffle(idx)
        npos = len(pos)
        wpos = (len(idx) - npos) / max(npos, 1)  # balance the classes
        losses = []
        lr = args.lr if args.schedule == "constant" else args.lr * 0.5 * (1 + np.cos(np.pi * (ep - 1) / args.epochs))
        for i in range(0, len(idx), args.batch):
            j = idx[i : i + args.batch]
            w = wview[j] if args.weighting == "view" else np.where(Y[j] > 0, wpos, 1.0).astype(np.float32)
            losses.append(mlp.step(Xn[j], Y[j], w, lr))
        s = score_pairs(mlp, va, vac, mean, std)
        e = {"epoch": ep, "loss": float(np.mean(losses)), "p100_fc": p_at(s, yva, vav), "p100_fc_free": p_at(s, yvf, vav), "ap_fc": ap(s, yva, vav)}
        report["epochs"].append(e)
        print(json.dumps(e), f"({time.time() - t0:.0f} s)", flush=True)
        key = {"p100": e["p100_fc"], "ap": e["ap_fc"], "p100_free": e["p100_fc_free"]}[args.select]
        if key > best:
            best, best_ep, flat = key, ep, mlp.flat(mean, std)
        elif ep - best_ep >= args.patience:
            break
    if args.fixture:
        write_fixture(args.fixture, flat, args.hidden, va, vac, rng)
    report["kept_epoch"] = best_ep
    report["seconds"] = time.time() - t0
    kept = report["epochs"][best_ep - 1]
    report["select"] = args.select
    meta = {"hidden": str(args.hidden), "features": str(D), "kept_epoch": str(best_ep), "val_p100_fc": f"{kept['p100_fc']:.4f}", "val_ap_fc": f"{kept['ap_fc']:.4f}"}
    write_safetensors(f"{args.out}/ranker.safetensors", {"ranker.weights": flat}, meta)
    with open(f"{args.out}/ranker.json", "w") as f:
        json.dump(report, f, indent=1)
    print(f"kept epoch {best_ep} by {args.select}: val p@100 FC {kept['p100_fc']:.4f}, AP {kept['ap_fc']:.4f} (physics {report['val_physics']['p100_fc']:.4f}); wrote {args.out}/ranker.safetensors")


if __name__ == "__main__":
    main()
