#!/usr/bin/env python3
"""The same pairs at their refined and their unrefined poses.

    python3 matched.py 'RUNS/nvloc.s*.jsonl' 'RUNS/nvnone.s*.jsonl' MAX_OUTER MIN_INNER

The two validation-off runs of README.md (refine local, refine none), joined
by the grasps' contact indices. Over every pair the engine validates (no
100-pair cut) that passes the validation (thresholds and no observed point
inside either gripper) at both poses: PC, FC, FC and not PC, and both
fingers touching, at the refined and at the unrefined poses. Then the pairs
that pass at one pose only.
"""
import glob
import json
import sys


def load(pattern):
    recs = []
    for f in sorted(glob.glob(pattern)):
        with open(f) as fh:
            recs += [json.loads(line) for line in fh]
    return {(r["object"], r["view"]): r for r in recs}


def main():
    refined, unrefined = load(sys.argv[1]), load(sys.argv[2])
    mo, mi = float(sys.argv[3]), float(sys.argv[4])

    def ok(p):
        o, c = p["occ"], p["cloud"]
        return o[0] < mo and o[1] > mi and o[2] < mo and o[3] > mi and c[0] == 0 and c[2] == 0

    key = lambda c: (min(c), max(c))
    both, only_u, only_r = [], [], []
    for k, r in refined.items():
        twins = {key(p["contacts"]): p for p in unrefined[k]["pairs"]}
        for p in r["pairs"]:
            t = twins[key(p["contacts"])]
            if ok(p) and ok(t):
                both.append((p, t))
            elif ok(t):
                only_u.append(t)
            elif ok(p):
                only_r.append(p)
    pct = lambda xs, f: 100 * sum(f(x) for x in xs) / max(len(xs), 1)
    good = lambda p: p["fc"] and not p["pc"]
    print(f"thresholds {mo} / {mi}: {len(both)} pairs pass at both poses")
    for name, f in [("PC", lambda p: p["pc"]), ("FC", lambda p: p["fc"]), ("FC and not PC", good), ("both fingers touch", lambda p: p["closed"])]:
        print(f"  {name} %: refined {pct([a for a, _ in both], f):.2f}, unrefined {pct([b for _, b in both], f):.2f}")
    print(f"  passing at the unrefined pose only: {len(only_u)}, PC {pct(only_u, lambda p: p['pc']):.2f} %, FC {pct(only_u, lambda p: p['fc']):.2f} %")
    print(f"  passing at the refined pose only: {len(only_r)}, PC {pct(only_r, lambda p: p['pc']):.2f} %, FC {pct(only_r, lambda p: p['fc']):.2f} %")


if __name__ == "__main__":
    main()
