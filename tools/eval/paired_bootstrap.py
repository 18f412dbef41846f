#!/usr/bin/env python3
"""Paired bootstrap over objects of the difference between two evaluation rows.

    python3 tools/eval/paired_bootstrap.py A_GLOB B_GLOB [--revalidate-a OUTER INNER] [--revalidate-b OUTER INNER] [--n 2000]

A_GLOB and B_GLOB are JSONL runs of `partialbigrasp-eval run` (gzipped or not,
sliced files merged). Only the views present in both are compared. The views
of one object are not independent (the same shape, four cameras), so the
resampling unit is the object: each of the n draws picks as many objects as
there are, with replacement, takes all their views in both rows, and
recomputes the row numbers on that draw. Printed: pooled PC %, pooled FC %
and scene success % of each row, their difference A - B with a 95 %
percentile interval, and the share of draws in which A's PC is below B's.

`--revalidate-b OUTER INNER` re-applies the engine's validation to B, which
must then be a validation-off run with every pair the engine validates
written out (tools/eval/calibrate.sh explains how to make one): a pair is kept
when both grasps have max outer occupancy < OUTER, max inner > INNER and no
observed point inside, and each view keeps its best 100. This is how
docs/eval/runs/2026-12-22-validate_both_val96/ compares with refine none on val.
`--revalidate-a` does the same to A; with `1.01 -1` on both, two validation-off
runs of two models are compared at the sweep's "validation off" row (the cloud
check only, each view's best 100).
"""
import argparse
import glob
import gzip
import json
import random


def load(pattern, revalidate=None):
    recs = []
    files = sorted(glob.glob(pattern))
    if not files:
        raise SystemExit(f"no file matches {pattern}")
    for f in files:
        op = gzip.open if f.endswith(".gz") else open
        with op(f, "rt") as fh:
            recs += [json.loads(line) for line in fh if line.strip()]
    if revalidate:
        outer, inner = revalidate
        for r in recs:
            keep = []
            for p in r["pairs"]:
                o, c = p.get("occ"), p.get("cloud")
                if o is None or c is None:
                    raise SystemExit(f"{r['object']} view {r['view']}: pairs carry no occ / cloud values to revalidate")
                if o[0] < outer and o[1] > inner and o[2] < outer and o[3] > inner and c[0] == 0 and c[2] == 0:
                    keep.append(p)
            r["pairs"] = keep[:100]
    return {(r["object"], r["view"]): r for r in recs}


def row_numbers(recs, keys):
    pairs = [p for k in keys for p in recs[k]["pairs"]]
    n = max(len(pairs), 1)
    pc = 100 * sum(p["pc"] for p in pairs) / n
    fc = 100 * sum(p["fc"] for p in pairs) / n
    share = 0.0
    for k in keys:
        ps = recs[k]["pairs"]
        if ps:
            share += sum(p["fc"] and not p["pc"] for p in ps) / len(ps)
    return pc, fc, 100 * share / len(keys)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("a")
    ap.add_argument("b")
    ap.add_argument("--revalidate-a", nargs=2, type=float, metavar=("OUTER", "INNER"))
    ap.add_argument("--revalidate-b", nargs=2, type=float, metavar=("OUTER", "INNER"))
    ap.add_argument("--n", type=int, default=2000)
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args()
    A, B = load(args.a, args.revalidate_a), load(args.b, args.revalidate_b)
    keys = sorted(set(A) & set(B))
    if not keys:
        raise SystemExit("the two runs share no view")
    objs = sorted({k[0] for k in keys})
    by_obj = {o: [k for k in keys if k[0] == o] for o in objs}
    a0, b0 = row_numbers(A, keys), row_numbers(B, keys)
    rnd = random.Random(args.seed)
    diffs = [[], [], []]
    below = 0
    for _ in range(args.n):
        draw = [k for o in (rnd.choice(objs) for _ in objs) for k in by_obj[o]]
        a, b = row_numbers(A, draw), row_numbers(B, draw)
        for j in range(3):
            diffs[j].append(a[j] - b[j])
        below += a[0] < b[0]
    print(f"{len(keys)} views of {len(objs)} objects, {args.n} object draws (seed {args.seed})")
    print("| measure | A | B | A - B | 95 % interval |")
    print("|---|---:|---:|---:|---|")
    for j, name in enumerate(["PC %", "FC %", "scene success %"]):
        d = sorted(diffs[j])
        lo, hi = d[int(0.025 * len(d))], d[min(int(0.975 * len(d)), len(d) - 1)]
        print(f"| {name} | {a0[j]:.2f} | {b0[j]:.2f} | {a0[j] - b0[j]:+.2f} | [{lo:+.2f}, {hi:+.2f}] |")
    print(f"share of draws with A's PC below B's: {below / args.n:.3f}")


if __name__ == "__main__":
    main()
